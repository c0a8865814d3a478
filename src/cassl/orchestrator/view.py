"""What a viewer (Foxglove, RViz) shows of each trial, published beside its GraspTrial: the decision's camera
frame (JPEG), its detection box and chosen patch drawn over it, and the grasp in 3-D. The profile's `view`
says how much: rgb (default), rgbd (also the depth image, 16UC1 millimetres) or none.

- VIEW_IMAGE: sensor_msgs/CompressedImage, the RGB frame perception's detection came from (its stamp and
  camera frame);
- VIEW_IMAGE_MARKERS: visualization_msgs/ImageMarker (LINE_LIST) on that frame, same stamp: the detection box
  (green) and a cross at the chosen patch's centre (yellow);
- VIEW_DEPTH (rgbd): sensor_msgs/Image, the registered depth of that frame in millimetres (0: no reading);
- VIEW_MARKERS: visualization_msgs/MarkerArray in base_link: the approach from the pre-grasp to the grasp pose
  (an arrow, green for a success, red otherwise), the closing line through the grasp point, and a label
  (trial id and outcome). Markers keep their ids, so each trial replaces the last one's (a trial without a
  grasp pose deletes the arrow and the line).
A trial that ended before perception saw the object shows only its label.
"""

from __future__ import annotations

import cv2
import numpy as np
from geometry_msgs.msg import Point
from rclpy.node import Node
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import ImageMarker, Marker, MarkerArray

from cassl.experiment.profile import VIEWS
from cassl.orchestrator.trial import Seen, TrialResult
from cassl.report.summary import outcome_name
from cassl_base.description import BASE_FRAME
from cassl_base.grasp_pose import PRE_GRASP_DISTANCE, approach_axis
from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_base.transforms import quaternion_matrix
from cassl_base.workcell import TABLE_HEIGHT
from cassl_msgs.msg import GraspTrial

VIEW_IMAGE = "/cassl/view/image"
VIEW_IMAGE_MARKERS = "/cassl/view/image_markers"
VIEW_DEPTH = "/cassl/view/depth"
VIEW_MARKERS = "/cassl/view/markers"
JPEG_QUALITY = 90
CROSS = 6  # px: half the arms of the patch-centre cross
CLOSING_HALF = 0.05  # m: half the closing line's length
GREEN, RED, YELLOW, WHITE = (0.1, 0.9, 0.2, 1.0), (0.95, 0.2, 0.15, 1.0), (1.0, 0.85, 0.1, 1.0), (1.0, 1.0, 1.0, 1.0)


def _color(rgba) -> ColorRGBA:
    return ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _point(x: float, y: float, z: float = 0.0) -> Point:
    return Point(x=float(x), y=float(y), z=float(z))


def jpeg_image(rgb: Image) -> CompressedImage:
    """The rgb8 frame as JPEG, with its header."""
    ok, data = cv2.imencode(".jpg", cv2.cvtColor(from_image_msg(rgb, "rgb8"), cv2.COLOR_RGB2BGR),
                            [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    if not ok:
        raise ValueError("the frame could not be encoded as JPEG")
    return CompressedImage(header=rgb.header, format="jpeg", data=data.tobytes())


def depth_millimetres(seen: Seen) -> Image:
    """The frame's depth (metres, NaN: none) as 16UC1 millimetres (0: none), with the RGB frame's header."""
    mm = np.nan_to_num(np.clip(seen.depth * 1000.0, 0, 65535), nan=0.0).round().astype(np.uint16)
    return to_image_msg(mm, "16UC1", seen.rgb.header.frame_id, seen.rgb.header.stamp)


def image_markers(trial: GraspTrial, seen: Seen) -> ImageMarker:
    """The detection box and (once chosen) a cross at the patch centre, as one LINE_LIST on the frame."""
    box = trial.detection.bbox
    x0, y0, x1, y1 = box.x_offset, box.y_offset, box.x_offset + box.width, box.y_offset + box.height
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    points = [p for k in range(4) for p in (corners[k], corners[(k + 1) % 4])]
    colors = [GREEN] * len(points)
    if trial.patch_x or trial.patch_y:
        px, py = trial.patch_x, trial.patch_y
        points += [(px - CROSS, py), (px + CROSS, py), (px, py - CROSS), (px, py + CROSS)]
        colors += [YELLOW] * 4
    return ImageMarker(header=seen.rgb.header, ns="cassl", id=0, type=ImageMarker.LINE_LIST,
                       action=ImageMarker.ADD, scale=2.0, outline_color=_color(GREEN),
                       points=[_point(x, y) for x, y in points], outline_colors=[_color(c) for c in colors])


def grasp_markers(trial: GraspTrial, grasp_pose: tuple[np.ndarray, np.ndarray] | None) -> MarkerArray:
    """The grasp's approach arrow and closing line (when its pose, position and (x, y, z, w), was computed) and
    the trial's label above it (or above the placed object)."""
    stamp, markers = trial.header.stamp, []

    def marker(marker_id: int, kind: int, rgba, **fields) -> Marker:
        m = Marker(ns="cassl_trial", id=marker_id, type=kind, action=Marker.ADD, color=_color(rgba), **fields)
        m.header.frame_id, m.header.stamp = BASE_FRAME, stamp
        m.pose.orientation.w = 1.0
        return m

    if grasp_pose is None:  # no grasp: take the last trial's arrow and line away
        markers += [Marker(ns="cassl_trial", id=i, action=Marker.DELETE) for i in (0, 1)]
        o = trial.object_pose.position
        label_at = np.array([o.x, o.y, TABLE_HEIGHT])
    else:
        goal, quaternion = np.asarray(grasp_pose[0], dtype=float), np.asarray(grasp_pose[1], dtype=float)
        pre = goal - approach_axis(quaternion) * PRE_GRASP_DISTANCE
        closing = quaternion_matrix(quaternion)[:, 1] * CLOSING_HALF
        arrow = marker(0, Marker.ARROW, GREEN if trial.success else RED, points=[_point(*pre), _point(*goal)])
        arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.008, 0.016, 0.025
        line = marker(1, Marker.LINE_LIST, YELLOW, points=[_point(*(goal - closing)), _point(*(goal + closing))])
        line.scale.x = 0.004
        markers += [arrow, line]
        label_at = goal
    label = marker(2, Marker.TEXT_VIEW_FACING, WHITE, text=f"trial {trial.trial_id}: {outcome_name(trial.outcome)}")
    label.pose.position = _point(*(label_at + [0.0, 0.0, 0.15]))
    label.scale.z = 0.04
    return MarkerArray(markers=markers + [label])


class TrialView:
    """The view's publishers on the orchestrator node; `show(trial, result)` publishes one trial's view."""

    def __init__(self, node: Node, view: str) -> None:
        if view not in VIEWS:
            raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        self.image = node.create_publisher(CompressedImage, VIEW_IMAGE, 10)
        self.image_markers = node.create_publisher(ImageMarker, VIEW_IMAGE_MARKERS, 10)
        self.depth_pub = node.create_publisher(Image, VIEW_DEPTH, 10) if view == "rgbd" else None
        self.markers = node.create_publisher(MarkerArray, VIEW_MARKERS, 10)

    def show(self, trial: GraspTrial, result: TrialResult) -> None:
        """Publish the view of a trial from its record and its result."""
        if result.seen is not None:
            self.image.publish(jpeg_image(result.seen.rgb))
            self.image_markers.publish(image_markers(trial, result.seen))
            if self.depth_pub is not None:
                self.depth_pub.publish(depth_millimetres(result.seen))
        self.markers.publish(grasp_markers(trial, result.grasp_pose))
