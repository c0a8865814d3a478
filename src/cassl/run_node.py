"""Run registered nodes: `python -m cassl.run_node NAME [--ros-args ...]`, one node per process.

Every node class takes `**kwargs` and forwards them to rclpy's Node, so the same class runs in its own
process (here) or beside others in one executor (`cassl launch --single-process`). Exit codes: 0 after a
clean stop (SIGINT/SIGTERM, or the node raised NodeFinished(0)), 2 for bad configuration, 1 for a crash.
A signal while a node is being constructed takes effect once its constructor returns, so the node is
destroyed like the others (a recorder's bag is closed); a second signal then interrupts the constructor,
and the process exits 1 naming the node, whatever it had opened left unclosed.
The process leaves with os._exit after flushing, because some native libraries (OMPL 1.7) abort while
their objects are destroyed at interpreter exit.
"""

from __future__ import annotations

import os
import signal
import sys
import traceback
from collections.abc import Sequence

from cassl_base.errors import ConfigError, NodeFinished


def spin_nodes(specs: Sequence[tuple[str, str, list[str]]]) -> int:
    """Create the nodes (registry name, label, ROS arguments) in one context and spin until shutdown."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from cassl.node_registry import load_node_class

    # SIGINT and SIGTERM interrupt spinning here, so nodes are destroyed (bags closed, logs sent)
    # while the context is still valid.
    stop = _StopSignals()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    label = "?"
    code = 0
    try:
        classes = [load_node_class(name) for name, _, _ in specs]
        # one thread for a node alone whose callbacks never wait on one another: a far cheaper wake-up
        single = len(classes) == 1 and getattr(classes[0], "single_threaded", False)
        executor = SingleThreadedExecutor() if single else MultiThreadedExecutor()
        for node_class, (_, label, ros_args) in zip(classes, specs):
            stop.starting = True
            nodes.append(node_class(cli_args=ros_args, use_global_arguments=False))  # listed before a signal acts
            stop.starting = False
            executor.add_node(nodes[-1])
            if stop.pending:
                raise KeyboardInterrupt
        label = specs[0][1] if len(specs) == 1 else "graph"
        while True:  # wake up regularly, so that SIGINT/SIGTERM are handled even with no timer running
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        if stop.starting:  # a second signal inside the constructor: its node cannot be destroyed
            print(f"error: {label}: interrupted while starting, what it had opened is not closed", file=sys.stderr)
            code = 1
    except NodeFinished as exc:
        code = exc.code
    except ConfigError as exc:
        print(f"error: {label}: {exc}", file=sys.stderr)
        code = 2
    except Exception:  # a crash: report it with its traceback, then stop the others cleanly
        traceback.print_exc()
        print(f"error: node '{label}' crashed", file=sys.stderr)
        code = 1
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return code


class _StopSignals:
    """SIGINT/SIGTERM handler raising KeyboardInterrupt; while a node is starting, the first signal is only noted
    (`pending`, acted on once the node exists) and a second one raises inside its constructor."""

    def __init__(self) -> None:
        self.starting = False
        self.pending = False

    def __call__(self, signum: int, frame) -> None:
        if self.starting and not self.pending:
            self.pending = True
        else:
            raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of one node process."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0].startswith("-"):
        print("usage: python -m cassl.run_node NAME [--ros-args ...]", file=sys.stderr)
        code = 2
    else:
        name, ros_args = args[0], args[1:]
        code = spin_nodes([(name, name, ros_args)])
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    main()
