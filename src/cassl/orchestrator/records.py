"""A trial's GraspTrial record and its pieces: the object crop, poses, controls, and the placeholders of a
trial that stopped before its controls or its image were known."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from geometry_msgs.msg import Pose
from sensor_msgs.msg import Image, RegionOfInterest

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_base.ros_time import time_msg
from cassl_base.workcell import WORKSPACE, canonical_yaw
from cassl_learner import samplers
from cassl_learner.controls import CONTROLS, message_fields
from cassl_msgs.msg import GraspControls, GraspTrial

if TYPE_CHECKING:
    from cassl.orchestrator.trial import TrialResult

# Controls recorded for a trial that ended before any were chosen: each range's low end, rule FIXED.
UNCHOSEN = samplers.fixed(np.array([c.low for c in CONTROLS]))
BASE_FRAME = "base_link"
PLACE_CENTRE = (sum(WORKSPACE[0]) / 2, sum(WORKSPACE[1]) / 2)  # canonical placements, base_link [m]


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


def placement_pose(placement: str) -> Pose | None:
    """Where a plan entry's placement puts the object: a canonical orientation at the workspace centre, or
    None for "random" (where the trial's seed says)."""
    return None if placement == "random" else yaw_pose(*PLACE_CENTRE, canonical_yaw(placement))


def controls_msg(choice: samplers.Choice) -> GraspControls:
    return GraspControls(**message_fields(choice.values), bins=[int(b) for b in choice.bins])


def trial_message(trial: PlannedTrial, sampling: Sampling, result: TrialResult, session: str, robot: str,
                  stamp: float) -> GraspTrial:
    """The GraspTrial of a trial's result: what it saw and chose as far as it came (before its controls were
    chosen: the design row's or UNCHOSEN; before an image: blank_crop), its outcome and times."""
    msg = GraspTrial(session=session, trial_id=trial.trial_id, phase=trial.phase, stage=trial.stage,
                     design_row=trial.design_row, seed=trial.seed, object_id=trial.object_id,
                     dimension=sampling.stage_dimension if sampling.mode == "cassl_stage" else "", robot=robot,
                     object_pose=result.object_pose, success=result.success, outcome=result.outcome,
                     failure_detail=result.detail, total_time=result.total_time)
    msg.header.frame_id, msg.header.stamp = BASE_FRAME, time_msg(stamp)
    decision = result.decision
    if decision is None:
        choice = samplers.quasi_random(sampling.values) if sampling.mode == "quasi_random" else UNCHOSEN
    else:
        choice = decision.choice
        msg.patch_x, msg.patch_y = decision.patch
        msg.model_id, msg.probabilities = decision.model_id, list(decision.probabilities)
    msg.controls, msg.sampling_rules = controls_msg(choice), [int(r) for r in choice.rules]
    if result.seen is None:
        msg.object_crop = blank_crop()
        msg.crop_roi.width = msg.crop_roi.height = 1
    else:
        msg.detection = result.seen.target
        msg.object_crop, msg.crop_roi = object_crop(result.seen.rgb, result.seen.target.bbox)
    if result.grasp_pose is not None:
        msg.grasp_pose = pose(*result.grasp_pose)
    times = result.times
    msg.perception_time, msg.policy_time = times["perception"], times["policy"]
    msg.planning_time, msg.execution_time = times["planning"], times["execution"]
    return msg
