"""The orchestrator's ROS-free pieces: the crop around a detection, the progress lines, the robot pool and
the robot graph."""

import pytest

pytest.importorskip("rclpy")

import threading  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from sensor_msgs.msg import RegionOfInterest  # noqa: E402

from cassl.experiment.plan import PlannedTrial  # noqa: E402
from cassl.experiment.steps import Sampling  # noqa: E402
from cassl.launch.graph import load_graph  # noqa: E402
from cassl.launch.robots import robot_namespaces, with_robots  # noqa: E402
from cassl.orchestrator.progress import ProgressLines  # noqa: E402
from cassl.orchestrator.records import crop_roi  # noqa: E402
from cassl.orchestrator.robots import RobotPool  # noqa: E402

GRAPH = Path(__file__).resolve().parents[2] / "config" / "graphs" / "cassl.yaml"


def test_crop_holds_every_patch_the_policy_can_centre_in_the_bbox():
    bbox = RegionOfInterest(x_offset=100, y_offset=200, width=40, height=20)
    x, y, w, h = crop_roi(bbox, 640, 480)
    side = 40  # patch side = the larger bbox side
    assert x <= 100 - side // 2 and y <= 200 - side // 2
    assert x + w >= 140 + side // 2 and y + h >= 220 + side // 2
    assert crop_roi(RegionOfInterest(x_offset=0, y_offset=470, width=30, height=10), 640, 480) == (0, 454, 46, 26)


def test_progress_lines_count_only_trials_run_now():
    lines, done = [], {0: None, 1: None}  # two trials resumed from the bags
    progress = ProgressLines(lines.append, done, 10)
    progress("sensitivity", 2, 4, 1)
    assert lines[-1] == "sensitivity: 2/4 trials, success 50% (2/10 in all)"
    done[2] = None
    progress("sensitivity", 3, 4, 2)
    assert lines[-1].startswith("sensitivity: 3/4 trials, success 67%, ") and "ETA step" in lines[-1]
    assert lines[-1].endswith("(3/10 in all)")
    progress("training M0 on 3 trials", 0, 1, 0)
    assert lines[-1] == "training M0 on 3 trials: started"


class FakeRobot:
    """Runs a trial by sleeping (robot 0 twice as slow as the others); records who ran what, at once."""

    def __init__(self, name: str, delay: float, fail_on: int | None = None) -> None:
        self.robot, self.delay, self.fail_on, self.ran = name, delay, fail_on, []
        self.busy = threading.Lock()

    def run_trial(self, trial: PlannedTrial, sampling: Sampling):
        assert self.busy.acquire(blocking=False), "a robot got a second trial while running one"
        try:
            if trial.trial_id == self.fail_on:
                raise RuntimeError("a bug")
            time.sleep(self.delay)
            self.ran.append(trial.trial_id)
            return trial.trial_id, self.robot, sampling.mode
        finally:
            self.busy.release()


def _trials(n: int) -> list[PlannedTrial]:
    return [PlannedTrial(trial_id=i, phase=0, stage=0, design_row=i, seed=i, object_id="o") for i in range(n)]


def test_pool_runs_every_trial_once_on_whichever_robot_is_free():
    robots = [FakeRobot("/robot_0", 0.04), FakeRobot("/robot_1", 0.02), FakeRobot("/robot_2", 0.02)]
    out = list(RobotPool(robots).run_trials(_trials(30), lambda t: Sampling("quasi_random")))
    assert sorted(trial_id for trial_id, _, _ in out) == list(range(30))
    assert all(mode == "quasi_random" for _, _, mode in out)
    assert all(r.ran for r in robots) and len(robots[0].ran) < len(robots[1].ran)  # the slow one ran fewer
    for r in robots:
        assert r.ran == sorted(r.ran)  # each robot takes the plan in order


def test_pool_stops_on_a_bug_and_a_single_robot_runs_in_plan_order():
    robots = [FakeRobot("/robot_0", 0.01, fail_on=5), FakeRobot("/robot_1", 0.01, fail_on=5)]
    with pytest.raises(RuntimeError, match="a bug"):
        list(RobotPool(robots).run_trials(_trials(20), lambda t: Sampling("greedy")))
    assert len(robots[0].ran) + len(robots[1].ran) < 20
    one = FakeRobot("", 0.0)
    assert [t for t, _, _ in RobotPool([one]).run_trials(_trials(8), lambda t: Sampling("greedy"))] == list(range(8))
    assert list(RobotPool([one]).run_trials([], lambda t: Sampling("greedy"))) == []


def test_robot_graph_repeats_the_robot_nodes_under_their_namespaces():
    graph = load_graph(GRAPH)
    assert with_robots(graph, 1) is graph and robot_namespaces(1) == [""]
    two = with_robots(graph, 2)
    placed = {(n.name, n.namespace) for n in two.nodes}
    for node in ("sim_world", "perception", "planner"):
        assert {(f"{node}_0", "/robot_0"), (f"{node}_1", "/robot_1")} <= placed
    assert {("recorder", ""), ("policy_server", ""), ("orchestrator", "")} <= placed
    recorder = next(n for n in two.nodes if n.node == "recorder")
    topics = recorder.parameters["topics"]
    assert "/cassl/trials" in topics and "/robot_1/perception/objects" in topics
    assert "/perception/objects" not in topics and len(topics) == len(recorder.parameters["types"])
    with pytest.raises(ValueError):
        robot_namespaces(0)


def test_the_first_detections_after_a_time_are_the_earliest_frame_not_the_latest():
    from sensor_msgs.msg import Image
    from std_msgs.msg import Header

    from cassl.orchestrator.sensors import Sensors
    from cassl_base.ros_time import time_msg
    from cassl_msgs.msg import DetectedObject, DetectedObjects

    sensors = Sensors()
    for t in (0.5, 1.0, 1.5):  # the worker looks only after all three came (a loaded machine)
        header = Header(stamp=time_msg(t))
        sensors.on_rgb(Image(header=header))
        sensors.on_depth(Image(header=header), {"source_timestamp": time.time_ns()})
        sensors.on_detections(DetectedObjects(header=header, objects=[DetectedObject(id=int(2 * t))]))
    detections, rgb, _ = sensors.detection_after(0.9, 0.1)
    assert detections.objects[0].id == 2 and rgb.header.stamp == time_msg(1.0)
    assert sensors.detection_after(1.5, 0.05) is None


def test_sensors_drop_what_came_before_a_restarted_sims_clock():
    """After forget() the old sim's last messages can still arrive: once the new sim's (stamped from 0 again)
    come, the old ones are dropped, so no trial plans from the old arm state or waits on the old clock."""
    from sensor_msgs.msg import Image, JointState
    from std_msgs.msg import Header

    from cassl.orchestrator.sensors import Sensors
    from cassl_base.ros_time import time_msg

    sensors = Sensors()
    sensors.forget()
    old, new = {"source_timestamp": 1}, {"source_timestamp": 2}
    sensors.on_joints(JointState(header=Header(stamp=time_msg(60.0)), position=[1.0]), old)  # the old sim's, late
    sensors.on_rgb(Image(header=Header(stamp=time_msg(60.0))))
    assert sensors.clock == 60.0
    sensors.on_joints(JointState(header=Header(stamp=time_msg(2.0)), position=[0.0]), new)  # the new sim's
    assert sensors.clock == 2.0 and list(sensors.joints.position) == [0.0] and not sensors.rgb
    assert sensors.joints_after(1.0, 0.05).position[0] == 0.0
    sensors.on_rgb(Image(header=Header(stamp=time_msg(1.9))))  # a frame a little older than the clock is kept
    assert list(sensors.rgb) == [1.9]


def test_what_a_close_did_is_read_from_messages_published_after_its_result():
    """Under load, joint states, hand statuses and depth frames sent during a close can still be arriving
    after its result came, stamped later than the clock the orchestrator had then: they do not count, the
    first published after the result does (the CI failure where a lift started from a mid-squeeze arm)."""
    from sensor_msgs.msg import Image, JointState
    from std_msgs.msg import Header

    from cassl.orchestrator.sensors import Sensors
    from cassl_base.ros_time import time_msg
    from robotiq_3f_interfaces.msg import Status

    sensors, result_came = Sensors(), 1_000_000
    clock_then = sensors.clock
    during, after = {"source_timestamp": result_came - 10}, {"source_timestamp": result_came + 10}
    sensors.on_joints(JointState(header=Header(stamp=time_msg(5.0)), position=[0.1]), during)  # the backlog
    sensors.on_hand_status(Status(finger_a_position=100), during)
    sensors.on_depth(Image(header=Header(stamp=time_msg(5.0)), height=1), during)
    assert sensors.joints_after(clock_then, 0.01).position[0] == 0.1  # what a stamp after the clock would take
    assert sensors.joints_published_after(result_came, 0.01) is None
    assert sensors.hand_status_published_after(result_came, 0.01) is None
    assert sensors.depth_published_after(result_came, 0.01) is None
    sensors.on_joints(JointState(header=Header(stamp=time_msg(5.1)), position=[0.2]), after)
    sensors.on_hand_status(Status(finger_a_position=200), after)
    sensors.on_depth(Image(header=Header(stamp=time_msg(5.1)), height=2), after)
    assert sensors.joints_published_after(result_came, 0.01).position[0] == 0.2
    assert sensors.hand_status_published_after(result_came, 0.01).finger_a_position == 200
    assert sensors.depth_published_after(result_came, 0.01).height == 2
