"""Trial records and training sets: from memory or from rosbag2 bags of cassl_msgs/GraspTrial.

A trial is labelled when its outcome is a property of its controls: success (label 1), or missed,
slipped, collision or unreachable (no IK solution for the grasp the controls describe; label 0).
Labelled trials train the policy and give the sensitivity outcomes; the others (plan failed, no
detection, timeout, error) say nothing about the controls and are left out (NaN in the outcomes).
"""
from __future__ import annotations

import hashlib
import math
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from cassl_base.codes import LABELLED
from cassl_base.image_conversion import from_image_msg

from .controls import K, check_values, values_of, values_to_bins
from .patches import Box, extract_patch, patch_side

BIN_NONE = -1


class DatasetError(ValueError):
    """Trial records that cannot form a dataset (conflicting duplicates, bad images, no trials)."""


class PackedImage:
    """A uint8 image attribute held zlib-compressed, given and read as an array: a run keeps every record of its
    data D in memory, and an object crop is about 64 kB raw, 6 kB packed (losslessly: training sees the same
    pixels). Read back, it is a read-only array."""

    def __set_name__(self, owner, name: str) -> None:
        self.slot = f"_{name}_packed"

    def __get__(self, obj, owner=None) -> np.ndarray:
        if obj is None:
            raise AttributeError("a packed image has no default")  # a dataclass field without a default
        shape, data = getattr(obj, self.slot)
        return np.frombuffer(zlib.decompress(data), dtype=np.uint8).reshape(shape)

    def __set__(self, obj, pixels) -> None:
        array = np.ascontiguousarray(pixels)
        if array.dtype != np.uint8:
            raise DatasetError(f"an image must be uint8, got {array.dtype}")
        object.__setattr__(obj, self.slot, (array.shape, zlib.compress(array.tobytes(), 1)))


@dataclass(frozen=True, eq=False)
class TrialRecord:
    """One grasp trial as the learner needs it. Boxes are x, y, width, height in full-image pixels;
    `crop` is the HxWx3 uint8 RGB image around the detection, lying at `crop_roi` (held packed); `object_yaw` is
    the placed object's yaw in base_link [rad] (0 where the placement gave no pose); `probabilities` the chosen
    patch's p_ij in control order (empty where no model chose, or the record predates the field)."""

    trial_id: int
    session: str
    phase: int
    stage: int
    design_row: int
    object_id: str
    crop: np.ndarray = PackedImage()
    crop_roi: Box
    bbox: Box
    patch: tuple[int, int]
    bins: np.ndarray
    values: np.ndarray
    rules: np.ndarray
    success: bool
    outcome: int
    object_yaw: float = 0.0
    probabilities: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.float32))

    @property
    def key(self) -> tuple[str, int]:
        return self.session, self.trial_id

    @property
    def labelled(self) -> bool:
        return self.outcome in LABELLED

    def same_as(self, other: "TrialRecord") -> bool:
        """Field-by-field equality, arrays included."""
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))


def _box(roi) -> Box:
    return int(roi.x_offset), int(roi.y_offset), int(roi.width), int(roi.height)


def yaw_of(q) -> float:
    """Yaw [rad] of a geometry_msgs/Quaternion (rotation about z of the ZYX Euler angles)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def record_from_message(msg) -> TrialRecord:
    """TrialRecord from anything with GraspTrial's fields (an rclpy message or a rosbags-decoded one)."""
    c = msg.controls
    values = values_of(c)
    where = f"trial {msg.session}/{msg.trial_id}"
    try:
        check_values(values)
        crop = from_image_msg(msg.object_crop)
    except ValueError as e:
        raise DatasetError(f"{where}: {e}") from None
    if msg.object_crop.encoding == "bgr8":
        crop = crop[:, :, ::-1]
    elif msg.object_crop.encoding != "rgb8":
        raise DatasetError(f"{where}: object_crop must be rgb8 or bgr8, got {msg.object_crop.encoding}")
    bins = np.asarray(c.bins, dtype=np.int64)
    bins = np.where(bins == BIN_NONE, values_to_bins(values), bins)
    return TrialRecord(
        trial_id=int(msg.trial_id), session=str(msg.session), phase=int(msg.phase), stage=int(msg.stage),
        design_row=int(msg.design_row), object_id=str(msg.object_id), crop=crop,
        crop_roi=_box(msg.crop_roi), bbox=_box(msg.detection.bbox), patch=(int(msg.patch_x), int(msg.patch_y)),
        bins=bins, values=values, rules=np.asarray(msg.sampling_rules, dtype=np.uint8),
        success=bool(msg.success), outcome=int(msg.outcome), object_yaw=yaw_of(msg.object_pose.orientation),
        probabilities=np.asarray(getattr(msg, "probabilities", ()), dtype=np.float32),
    )


def deduplicate(records: Iterable[TrialRecord]) -> list[TrialRecord]:
    """One record per (session, trial_id), sorted by it; identical duplicates merge, differing ones raise."""
    unique: dict[tuple[str, int], TrialRecord] = {}
    for r in records:
        seen = unique.setdefault(r.key, r)
        if seen is not r and not seen.same_as(r):
            raise DatasetError(f"trial {r.session}/{r.trial_id} appears twice with different contents")
    return [unique[k] for k in sorted(unique)]


def design_outcomes(records: Iterable[TrialRecord], rows: int) -> np.ndarray:
    """Outcome per design row for sensitivity analysis: 1/0 if labelled, NaN if missing or not labelled."""
    y = np.full(rows, np.nan)
    seen: set[int] = set()
    for r in records:
        if r.design_row < 0:
            continue
        if not r.design_row < rows:
            raise DatasetError(f"trial {r.session}/{r.trial_id}: design row {r.design_row} outside 0..{rows - 1}")
        if r.design_row in seen:
            raise DatasetError(f"design row {r.design_row} has more than one trial")
        seen.add(r.design_row)
        if r.labelled:
            y[r.design_row] = float(r.success)
    return y


@dataclass(frozen=True)
class TrialDataset:
    """Training arrays: images (N, S, S, 3) uint8, bins (N, 6) int64, success (N,) float32,
    objects (N,) str, stages (N,) int64."""

    images: np.ndarray
    bins: np.ndarray
    success: np.ndarray
    objects: np.ndarray
    stages: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.images)
        if any(len(a) != n for a in (self.bins, self.success, self.objects, self.stages)):
            raise DatasetError("dataset arrays differ in length")
        if self.bins.shape[1:] != (K,):
            raise DatasetError(f"bins must be (N, {K}), got {self.bins.shape}")

    def __len__(self) -> int:
        return len(self.images)

    def subset(self, index: np.ndarray) -> "TrialDataset":
        return TrialDataset(self.images[index], self.bins[index], self.success[index], self.objects[index],
                            self.stages[index])

    def digest(self) -> str:
        """sha256 over all arrays: names the data a checkpoint was trained on."""
        h = hashlib.sha256()
        for a in (self.images, self.bins, self.success, self.stages):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update("\n".join(self.objects.tolist()).encode())
        return h.hexdigest()


def concatenate(datasets: Sequence[TrialDataset]) -> TrialDataset:
    """Aggregate datasets (D_k = {D_k-1, d_k})."""
    return TrialDataset(*(np.concatenate([getattr(d, f.name) for d in datasets]) for f in fields(TrialDataset)))


def build_dataset(records: Iterable[TrialRecord], input_size: int, patch_scale: float = 1.0,
                  patch_px: int = 0) -> TrialDataset:
    """The labelled trials' patches (cut from each crop around the applied patch centre; side as
    patches.patch_side) and labels."""
    labelled = [r for r in records if r.labelled]
    if not labelled:
        raise DatasetError("no labelled trials to train on")
    images = np.stack([
        extract_patch(r.crop, (r.patch[0] - r.crop_roi[0], r.patch[1] - r.crop_roi[1]),
                      patch_side(r.bbox, patch_scale, patch_px), input_size)
        for r in labelled
    ])
    return TrialDataset(
        images=images,
        bins=np.stack([r.bins for r in labelled]).astype(np.int64),
        success=np.array([r.success for r in labelled], dtype=np.float32),
        objects=np.array([r.object_id for r in labelled]),
        stages=np.array([r.stage for r in labelled], dtype=np.int64),
    )
