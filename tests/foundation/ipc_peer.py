"""A peer process for the interface test: it echoes cassl_msgs over a topic, a service and an action.

- subscribes /ipc/controls (GraspControls) and publishes each as a GraspTrial on /ipc/trials;
- serves /ipc/policy (GetGraspPolicy): answers with the request's bbox centre as the patch;
- serves the /ipc/arm action (ExecuteTrajectory): two feedback messages, then a result.

It prints READY once all of them exist: `start_peer` waits for that line, so a test never signals a peer that
is still importing rclpy (a SIGINT then can leave it hanging or exit it with an error). A SIGINT is Python's
KeyboardInterrupt, not rclpy's handler (as cassl.run_node): that one shuts the context down under a spinning
MultiThreadedExecutor, which can then fail with "the given context is not valid" and exit 1.
"""

import signal
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from rclpy.action import ActionServer
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from cassl.launch.launcher import die_with_parent
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import GraspControls, GraspTrial
from cassl_msgs.srv import GetGraspPolicy

READY = "ipc_peer ready"


def start_peer(env: dict[str, str], log_path: Path, timeout: float = 30.0) -> subprocess.Popen:
    """Start a peer in its own session, its output in log_path; return once it has printed READY."""
    with log_path.open("w") as log:
        process = subprocess.Popen([sys.executable, __file__], env=env, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True, preexec_fn=die_with_parent)
    deadline = time.monotonic() + timeout
    while READY not in log_path.read_text():
        if process.poll() is not None or time.monotonic() > deadline:
            process.kill()
            raise AssertionError(f"the IPC peer did not come up (exit {process.poll()}): {log_path.read_text()}")
        time.sleep(0.05)
    return process


def main() -> None:
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even when started in the background (SIG_IGN)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("ipc_peer")
    trials = node.create_publisher(GraspTrial, "/ipc/trials", 10)

    def on_controls(msg: GraspControls) -> None:
        trials.publish(GraspTrial(trial_id=int(msg.bins[0]), controls=msg, success=msg.force > 30.0))

    def on_policy(request, response):
        box = request.object.bbox
        response.success = True
        response.patch_x, response.patch_y = box.x_offset + box.width // 2, box.y_offset + box.height // 2
        response.controls.mode = GraspControls.MODE_WIDE
        return response

    def on_arm(goal_handle):
        for progress in (0.5, 1.0):
            goal_handle.publish_feedback(ExecuteTrajectory.Feedback(progress=progress))
            time.sleep(0.05)
        goal_handle.succeed()
        goal = goal_handle.request
        return ExecuteTrajectory.Result(contact=goal.stop_on_contact, touched=["table"] if goal.stop_on_contact else [],
                                        message=f"{len(goal.trajectory.points)} points")

    node.create_subscription(GraspControls, "/ipc/controls", on_controls, 10)
    node.create_service(GetGraspPolicy, "/ipc/policy", on_policy)
    ActionServer(node, ExecuteTrajectory, "/ipc/arm", on_arm, callback_group=ReentrantCallbackGroup())
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    print(READY, flush=True)
    try:
        while True:  # wake up regularly, so that the KeyboardInterrupt of a SIGINT is raised
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
