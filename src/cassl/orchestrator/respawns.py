"""The launcher's log of respawned nodes (RUN_DIR/respawns.log, one line a crash: time, node, exit code), read
by the orchestrator: a trial during which the log grew is not recorded but run again once the graph is back."""

from __future__ import annotations

from pathlib import Path


class RespawnLog:
    def __init__(self, path: Path) -> None:
        self.path = path

    def lines(self) -> list[str]:
        try:
            return self.path.read_text().splitlines()
        except FileNotFoundError:
            return []

    def count(self) -> int:
        """Crashes of respawned nodes so far."""
        return len(self.lines())

    def since(self, count: int) -> list[str]:
        """The nodes that crashed after the first `count` lines."""
        return [line.split()[1] for line in self.lines()[count:] if len(line.split()) >= 2]
