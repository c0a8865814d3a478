"""How a trial or a call to a node fails (ROS-free): the trial's own failures carry their GraspTrial outcome;
a node that does not answer, a wait cut short by a respawn and a goal refused on every try are the calls'."""

from __future__ import annotations


class TrialFailed(Exception):
    """A trial ended early with this GraspTrial.OUTCOME_* and reason."""

    def __init__(self, outcome: int, detail: str) -> None:
        super().__init__(detail)
        self.outcome, self.detail = outcome, detail


class NodeTimeout(Exception):
    """A node did not answer in time on any try."""


class Interrupted(NodeTimeout):
    """A wait was ended because a node of the graph was respawned meanwhile."""


class Rejected(Exception):
    """An action server rejected a goal on every try."""
