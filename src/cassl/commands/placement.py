"""Answer the placement step at the console: `cassl placement [--namespace /robot_0]`.

On a real robot, run this in a terminal beside the table while the experiment runs: each trial's
request (clear the table, or put the planned object on it, at the planned pose or anywhere in the workspace)
is printed; press Enter when done, type the id of the object you put if it is another (the trial then ends
with an error naming both), or `skip`. The object ids are config/objects.yaml's. Runs in the caller's ROS
environment (ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE); Ctrl-C stops it.
"""

from __future__ import annotations

import argparse
import signal

from cassl.experiment.objects import SPLITS, object_splits
from cassl_base.errors import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--namespace", default="", help="the robot's namespace (default: the root, one robot)")


def run(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from cassl.placement.node import PlacementPromptNode

    if args.namespace and not args.namespace.startswith("/"):
        raise ConfigError(f"--namespace must start with '/', got {args.namespace!r}")
    splits = object_splits()
    catalogue = {object_id for split in SPLITS for object_id in splits[split]}
    # Ctrl-C is a KeyboardInterrupt here, even when started in the background: rclpy's own handler shuts the
    # context down under a spinning executor, which can then fail ("the given context is not valid")
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = PlacementPromptNode(catalogue.__contains__, namespace=args.namespace or "/")
    try:
        while True:  # wake up regularly, so that a Ctrl-C between requests is raised
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
