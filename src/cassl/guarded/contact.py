"""When a guarded approach stops, and on what (ROS-free).

A real Fetch's arm controller follows a trajectory to its end; stopping on contact is ours. The wrist force
sensor's reading at the start (its offset, the hand's weight) is the baseline; the approach stops once the
force differs from it by `force` newtons (the sim's own rule stops at 15 N against an object, and at the first
touch of the table, which pushes back far harder within a millimetre). Where it stopped says on what: the
open fingertips (TCP_TIP_REACH beyond the TCP along the approach) within `table_margin` above the table
means the table (the trial then backs off before closing), anything else an object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cassl_base.description import TCP_TIP_REACH


@dataclass(frozen=True)
class ContactConfig:
    force: float = 15.0  # N of change from the baseline that stops the approach
    baseline_samples: int = 3  # wrench readings averaged at the start
    table_margin: float = 0.01  # m above the table where a stop counts as on the table

    def check(self) -> str:
        if self.force <= 0 or self.baseline_samples < 1 or self.table_margin < 0:
            return "contact_force > 0, baseline_samples >= 1, table_margin >= 0"
        return ""


class ContactWatch:
    """Fed the wrist force (3-vector, N) as it comes; says when it has changed by the configured force."""

    def __init__(self, config: ContactConfig = ContactConfig()) -> None:
        self.config = config
        self.samples: list[np.ndarray] = []
        self.peak = 0.0  # N: the largest change seen

    def update(self, force) -> bool:
        """Whether this reading is a contact (never during the first baseline_samples readings)."""
        force = np.asarray(force, dtype=float)
        if not np.all(np.isfinite(force)):
            return False
        if len(self.samples) < self.config.baseline_samples:
            self.samples.append(force)
            return False
        change = float(np.linalg.norm(force - np.mean(self.samples, axis=0)))
        self.peak = max(self.peak, change)
        return change >= self.config.force


def on_table(tcp_position, approach_axis, table_height: float, config: ContactConfig = ContactConfig()) -> bool:
    """Whether the open fingertips, at the TCP plus TCP_TIP_REACH along the approach axis, are within
    table_margin above the table."""
    tips = np.asarray(tcp_position, dtype=float) + TCP_TIP_REACH * np.asarray(approach_axis, dtype=float)
    return bool(tips[2] <= table_height + config.table_margin)
