"""The orchestrator's ROS-free pieces: the crop around a detection and the progress lines."""

import pytest

pytest.importorskip("rclpy")

from sensor_msgs.msg import RegionOfInterest  # noqa: E402

from cassl.orchestrator.progress import ProgressLines  # noqa: E402
from cassl.orchestrator.records import crop_roi  # noqa: E402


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
