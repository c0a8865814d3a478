"""Exceptions with a meaning for the CLI and the node runner."""


EXIT_DISK_FULL = 4  # a node's exit code when it could not write to disk (full, or an I/O error)


class ConfigError(Exception):
    """A graph file, parameter, topic type or other user input is invalid: one line, exit code 2."""


class NodeFinished(Exception):
    """Raised from a node's callback when its job is done: the node's process exits with `code`.

    (SystemExit would not do: rclpy's executor swallows BaseExceptions raised in worker threads.)
    """

    def __init__(self, code: int = 0) -> None:
        super().__init__(f"node finished with code {code}")
        self.code = code
