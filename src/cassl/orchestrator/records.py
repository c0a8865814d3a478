"""Pieces of a GraspTrial record: the object crop, poses, controls, and the placeholders of a trial that
stopped before its controls or its image were known."""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose
from sensor_msgs.msg import Image, RegionOfInterest

from cassl.image_conversion import from_image_msg, to_image_msg
from cassl_learner import samplers
from cassl_learner.controls import CONTROLS
from cassl_msgs.msg import GraspControls

# Controls recorded for a trial that ended before any were chosen: each range's low end, rule FIXED.
UNCHOSEN = samplers.fixed(np.array([c.low for c in CONTROLS]))


def crop_roi(bbox: RegionOfInterest, width: int, height: int) -> tuple[int, int, int, int]:
    """The bbox grown by half its larger side (+1 px) on every side, clipped to the image: every patch the
    policy can centre inside the bbox (side = the larger bbox side) lies in the crop."""
    margin = max(bbox.width, bbox.height) // 2 + 1
    x0, y0 = max(0, bbox.x_offset - margin), max(0, bbox.y_offset - margin)
    x1 = min(width, bbox.x_offset + bbox.width + margin)
    y1 = min(height, bbox.y_offset + bbox.height + margin)
    return x0, y0, x1 - x0, y1 - y0


def object_crop(rgb: Image, bbox: RegionOfInterest | None) -> tuple[Image, RegionOfInterest]:
    """The rgb8 crop around the bbox (the whole image without one) and where it lies."""
    pixels = from_image_msg(rgb, "rgb8")
    h, w = pixels.shape[:2]
    x, y, cw, ch = crop_roi(bbox, w, h) if bbox is not None else (0, 0, w, h)
    crop = to_image_msg(pixels[y:y + ch, x:x + cw], "rgb8", rgb.header.frame_id, rgb.header.stamp)
    return crop, RegionOfInterest(x_offset=x, y_offset=y, width=cw, height=ch)


def blank_crop() -> Image:
    """A 1x1 black rgb8 image: the crop of a trial that never got a camera image."""
    return to_image_msg(np.zeros((1, 1, 3), np.uint8), "rgb8")


def pose(position, quaternion) -> Pose:
    out = Pose()
    out.position.x, out.position.y, out.position.z = (float(v) for v in position)
    out.orientation.x, out.orientation.y, out.orientation.z, out.orientation.w = (float(v) for v in quaternion)
    return out


def yaw_pose(x: float, y: float, yaw: float) -> Pose:
    """A pose on the table at (x, y) turned by yaw about z (the sim rests the object on the table)."""
    return pose((x, y, 0.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))


def controls_msg(choice: samplers.Choice) -> GraspControls:
    v = choice.values
    return GraspControls(theta=float(v[0]), alpha=float(v[1]), beta=float(v[2]), height=float(v[3]),
                         mode=int(round(v[4])), force=float(v[5]), bins=[int(b) for b in choice.bins])
