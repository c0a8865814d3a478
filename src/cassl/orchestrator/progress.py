"""Progress lines of a run: the step, trials done of its total, success rate, pace and ETA."""

from __future__ import annotations

import time
from collections.abc import Callable, Sized


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class ProgressLines:
    """Algorithm 1's progress callback: one line per call, through `say`.

    The pace counts only the trials run by this process (resumed ones arrive at once), so the ETAs of the
    step and of the whole run stay honest after a resume; training time is left out of them."""

    def __init__(self, say: Callable[[str], None], done: Sized, planned: int) -> None:
        self.say, self.done, self.planned = say, done, planned
        self.start, self.first = time.monotonic(), len(done)

    def __call__(self, label: str, n: int, total: int, successes: int) -> None:
        if label.rsplit(": ", 1)[-1].startswith("training"):  # a study prefixes "seed S UNIT: "
            self.say(f"{label}: {'done' if n == total else 'started'}")
            return
        line = f"{label}: {n}/{total} trials, success {successes / n:.0%}"
        ran = len(self.done) - self.first
        if ran > 0:
            pace = (time.monotonic() - self.start) / ran
            line += (f", {60 / pace:.1f} trials/min, ETA step {_clock(pace * (total - n))}, "
                     f"run {_clock(pace * (self.planned - len(self.done)))}")
        self.say(f"{line} ({len(self.done)}/{self.planned} in all)")
