"""A trial's view messages (cassl.orchestrator.view) from a record and its result, without a graph."""

import cv2
import numpy as np
from sensor_msgs.msg import RegionOfInterest
from visualization_msgs.msg import Marker

from cassl.orchestrator.trial import Seen, TrialResult
from cassl.orchestrator.view import depth_millimetres, grasp_markers, image_markers, jpeg_image
from cassl_base.grasp_pose import PRE_GRASP_DISTANCE, grasp_pose
from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_msgs.msg import DetectedObject, DetectedObjects, GraspTrial


def _seen() -> Seen:
    rgb = np.zeros((48, 64, 3), np.uint8)
    rgb[10:20, 30:40] = (200, 50, 20)
    msg = to_image_msg(rgb, "rgb8", "head_camera_rgb_optical_frame")
    msg.header.stamp.sec = 7
    depth = np.full((48, 64), 1.2345, np.float32)
    depth[0, 0] = np.nan
    target = DetectedObject(mask_area=100, bbox=RegionOfInterest(x_offset=30, y_offset=10, width=10, height=10))
    return Seen(DetectedObjects(objects=[target]), msg, depth)


def test_the_frame_its_box_and_patch_and_its_depth_keep_the_frames_stamp():
    seen = _seen()
    trial = GraspTrial(trial_id=3, patch_x=35, patch_y=14, detection=seen.target)
    image = jpeg_image(seen.rgb)
    decoded = cv2.cvtColor(cv2.imdecode(np.frombuffer(bytes(image.data), np.uint8), cv2.IMREAD_COLOR),
                           cv2.COLOR_BGR2RGB)
    assert image.header.stamp.sec == 7 and image.format == "jpeg"
    assert np.abs(decoded.astype(int) - from_image_msg(seen.rgb)).mean() < 4  # lossy, but the same picture
    assert np.abs(decoded[15, 35].astype(int) - (200, 50, 20)).max() < 20
    marks = image_markers(trial, seen)
    points = [(p.x, p.y) for p in marks.points]
    assert marks.header.stamp.sec == 7 and len(points) == len(marks.outline_colors) == 12
    assert points[:2] == [(30, 10), (40, 10)] and (29, 14) in points and (35, 20) in points  # box, then the cross
    assert len(image_markers(GraspTrial(detection=seen.target), seen).points) == 8  # no patch chosen: the box
    depth = depth_millimetres(seen)
    assert depth.encoding == "16UC1" and depth.header.stamp.sec == 7


def test_the_grasp_shows_its_approach_and_closing_line_and_every_trial_its_label():
    trial = GraspTrial(trial_id=12, success=True, outcome=GraspTrial.OUTCOME_SUCCESS)
    position, quaternion = grasp_pose(0.6, 0.1, 0.85, 0.75, 0.5, 0.0, 0.0, 0.3)
    arrow, line, label = grasp_markers(trial, (position, np.array(quaternion))).markers
    start, end = np.array([[p.x, p.y, p.z] for p in arrow.points])
    assert arrow.type == Marker.ARROW and np.allclose(end, position)
    assert np.allclose(end - start, [0, 0, -PRE_GRASP_DISTANCE])  # straight down from the pre-grasp
    assert line.type == Marker.LINE_LIST and label.text == "trial 12: success"
    assert {m.header.frame_id for m in (arrow, line, label)} == {"base_link"}
    *deleted, only = grasp_markers(GraspTrial(trial_id=13, outcome=GraspTrial.OUTCOME_NO_DETECTION), None).markers
    assert [(m.id, m.action) for m in deleted] == [(0, Marker.DELETE), (1, Marker.DELETE)]
    assert only.type == Marker.TEXT_VIEW_FACING and only.text.startswith("trial 13: ")
    assert TrialResult().grasp_pose is None
