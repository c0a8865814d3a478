"""Run registered nodes: `python -m cassl.run_node NAME [--ros-args ...]`, one node per process.

Every node class takes `**kwargs` and forwards them to rclpy's Node, so the same class runs in its own
process (here) or beside others in one executor (`cassl launch --single-process`). Exit codes: 0 after a
clean stop (SIGINT/SIGTERM, or the node raised NodeFinished(0)), 2 for bad configuration, 1 for a crash.
The process leaves with os._exit after flushing, because some native libraries (OMPL 1.7) abort while
their objects are destroyed at interpreter exit.
"""

from __future__ import annotations

import os
import signal
import sys
import traceback
from collections.abc import Sequence

from cassl.errors import ConfigError, NodeFinished


def spin_nodes(specs: Sequence[tuple[str, str, list[str]]]) -> int:
    """Create the nodes (registry name, label, ROS arguments) in one context and spin until shutdown."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from cassl.node_registry import load_node_class

    # SIGINT and SIGTERM interrupt spinning here, so nodes are destroyed (bags closed, logs sent)
    # while the context is still valid.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    label = "?"
    code = 0
    try:
        executor = MultiThreadedExecutor()
        for name, label, ros_args in specs:
            node = load_node_class(name)(cli_args=ros_args, use_global_arguments=False)
            nodes.append(node)
            executor.add_node(node)
        label = specs[0][1] if len(specs) == 1 else "graph"
        while True:  # wake up regularly, so that SIGINT/SIGTERM are handled even with no timer running
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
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


def _interrupt(signum: int, frame) -> None:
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
