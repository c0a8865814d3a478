"""Watch a running graph's trials: one line per GraspTrial on /cassl/trials, as the orchestrator publishes them.

`cassl watch --domain-id N` joins the graph of that ROS_DOMAIN_ID (the first line of `cassl run` names it) on
this machine and prints, per trial: its id, session, phase and stage, robot, object, outcome, the six controls
and its time. `--count K` leaves after K trials (exit 0); Ctrl-C leaves at once (exit 0).
"""

from __future__ import annotations

import argparse
import math
import os

from cassl.cli import domain_id, env_domain_id, integer
from cassl.report.summary import outcome_name, phase_name
from cassl_base.codes import TRIALS_TOPIC


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--domain-id", type=domain_id,
                        help="the graph's ROS_DOMAIN_ID, 0..232 (default: $ROS_DOMAIN_ID, else 0)")
    parser.add_argument("--count", type=integer(0, what="a number of trials, 0 (no limit) or more"), default=0,
                        help="leave after this many trials (0: watch until Ctrl-C)")


def trial_line(msg) -> str:
    """One GraspTrial as a line: id, session, phase and stage, robot, object, outcome, controls, time."""
    c = msg.controls
    controls = (f"theta {math.degrees(c.theta):.0f} deg, alpha {math.degrees(c.alpha):.0f}, "
                f"beta {math.degrees(c.beta):.0f}, h {c.height:.2f}, mode {c.mode}, force {c.force:.0f} N")
    where = f" on {msg.robot}" if msg.robot else ""
    detail = f" ({msg.failure_detail})" if msg.failure_detail and not msg.success else ""
    return (f"trial {msg.trial_id} [{msg.session}, {phase_name(msg.phase)}, stage {msg.stage}]{where}: "
            f"{msg.object_id} {outcome_name(msg.outcome)}{detail}; {controls}; {msg.total_time:.2f} s")


def run(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from cassl_msgs.msg import GraspTrial

    domain = args.domain_id if args.domain_id is not None else env_domain_id()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # as the graph's default
    rclpy.init(domain_id=domain)
    node = rclpy.create_node("cassl_watch")
    seen = 0

    def show(msg: GraspTrial) -> None:
        nonlocal seen
        seen += 1
        print(trial_line(msg), flush=True)

    node.create_subscription(GraspTrial, TRIALS_TOPIC, show,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    print(f"watching {TRIALS_TOPIC} on ROS_DOMAIN_ID {domain} (Ctrl-C to leave)", flush=True)
    try:
        while rclpy.ok() and not (args.count and seen >= args.count):
            rclpy.spin_once(node, timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
