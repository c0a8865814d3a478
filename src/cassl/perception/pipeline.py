"""Background model + detector in one object the node (or a test, or an offline runner) feeds frames
(ROS-free)."""

from __future__ import annotations

import cv2
import numpy as np

from cassl.perception.background import BackgroundModel, ForegroundConfig
from cassl.perception.detection import Detection, DetectionConfig, TablePlane, detect, fit_table
from cassl_base.camera import Camera


class Perception:
    """Learns the background from the first `background_frames` frames after `relearn()` (or creation),
    then `process` returns the detections of each frame."""

    def __init__(self, camera: Camera, background_frames: int = 5, foreground: ForegroundConfig | None = None,
                 detection: DetectionConfig | None = None) -> None:
        self.camera = camera
        self.background = BackgroundModel(background_frames, foreground)
        self.detection = detection or DetectionConfig()
        self.table: TablePlane | None = None

    @property
    def ready(self) -> bool:
        return self.background.ready

    def relearn(self) -> None:
        self.background.reset()
        self.table = None

    def learn(self, rgb: np.ndarray, depth: np.ndarray) -> bool:
        """Add a background frame; True once the background (and the table plane) are learned."""
        if self.background.add(rgb, depth) and self.table is None:
            self.table = fit_table(self.camera.cloud(self.background.depth).reshape(-1, 3), self.detection)
        return self.ready

    def process(self, rgb: np.ndarray, depth: np.ndarray) -> list[Detection]:
        """Detections in one frame (the background must be ready)."""
        mask = self.background.foreground(rgb, depth)
        return detect(mask, depth, self.camera, self.table, self.detection)


def draw(rgb: np.ndarray, detections: list[Detection]) -> np.ndarray:
    """A copy of the image with each detection's mask outline, box, id and heights drawn."""
    out = np.ascontiguousarray(rgb.copy())
    for i, d in enumerate(detections):
        x, y, w, h = d.bbox
        contours, _ = cv2.findContours(d.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(out, contours, -1, (255, 255, 0), 1)
        cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), (0, 255, 0), 2)
        label = f"{i}: {100 * (d.height_pc - d.table_height):.1f} cm" if np.isfinite(d.table_height) else str(i)
        cv2.putText(out, label, (x, max(12, y - 4)), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 255, 0), 1, cv2.LINE_AA)
    return out
