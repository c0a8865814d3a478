"""Helpers of the policy tests: a scene image, requests, tiny training data."""
from __future__ import annotations

import numpy as np

from cassl_base.image_conversion import to_image_msg
from cassl_learner.controls import BINS
from cassl_learner.datasets import TrialDataset
from cassl_msgs.srv import GetGraspPolicy

SCENE = np.full((120, 160, 3), 90, dtype=np.uint8)
SCENE[40:80, 60:100] = (200, 60, 40)
SCENE[50:70, 70:90] = (40, 60, 200)
BOX = (60, 40, 40, 40)


def tiny_data(seed: int) -> TrialDataset:
    """64 noisy 32 px patches from 4 objects with random bins and outcomes."""
    rng = np.random.default_rng(seed)
    images = rng.integers(0, 255, (64, 32, 32, 3), dtype=np.uint8)
    bins = np.stack([rng.integers(b, size=64) for b in BINS], axis=1).astype(np.int64)
    success = (rng.random(64) < 0.4).astype(np.float32)
    objects = np.array([f"obj{i % 4}" for i in range(64)])
    return TrialDataset(images, bins, success, objects, np.zeros(64, dtype=np.int64))


def make_request(mode: int = GetGraspPolicy.Request.MODE_GREEDY, box=BOX, image=SCENE, encoding: str = "rgb8",
                 seed: int = 3, **fields) -> GetGraspPolicy.Request:
    """A GetGraspPolicy request for the scene (or another image) and a box (x, y, w, h)."""
    request = GetGraspPolicy.Request(mode=mode, seed=seed, **fields)
    request.image = to_image_msg(image, encoding, "head_camera_rgb_optical_frame")
    request.object.bbox.x_offset, request.object.bbox.y_offset, request.object.bbox.width, \
        request.object.bbox.height = box
    return request


def trial_message(session: str, trial_id: int, values, success: bool, outcome: int | None = None,
                  phase: int = 0, stage: int = 0, design_row: int = -1, seed: int = 0):
    """A GraspTrial (rclpy) of a 24x24 crop at (100, 80) whose colour depends on success (learnable)."""
    from cassl_msgs.msg import GraspControls, GraspTrial

    rng = np.random.default_rng(seed * 100_003 + trial_id)
    colour = (180, 60, 40) if success else (40, 60, 180)
    crop = np.clip(np.array(colour) + rng.normal(0, 25, (24, 24, 3)), 0, 255).astype(np.uint8)
    trial = GraspTrial(session=session, trial_id=trial_id, phase=phase, stage=stage, design_row=design_row,
                       seed=seed, object_id=f"obj{trial_id % 5}", success=success,
                       outcome=(GraspTrial.OUTCOME_SUCCESS if success else GraspTrial.OUTCOME_MISSED)
                       if outcome is None else outcome)
    trial.object_crop = to_image_msg(crop, "rgb8")
    for roi in (trial.crop_roi, trial.detection.bbox):
        roi.x_offset, roi.y_offset, roi.width, roi.height = 100, 80, 24, 24
    trial.patch_x, trial.patch_y = 112, 92
    v = [float(x) for x in values]
    trial.controls = GraspControls(theta=v[0], alpha=v[1], beta=v[2], height=v[3], mode=int(v[4]), force=v[5],
                                   bins=[GraspControls.BIN_NONE] * 6)
    return trial
