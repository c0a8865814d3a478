"""The trial's codes as plain Python, defined once for every module that must not import the messages: a
GraspTrial's phases and outcomes and the policy's modes (GetGraspPolicy.MODE_*). Their names in lower case are
the names used in profiles, logs and `Sampling.mode`. tests/foundation/test_codes.py checks every value
against the .msg and .srv constants (the sampling rules, cassl_learner.samplers.Rule, too)."""

from __future__ import annotations

from enum import IntEnum

TRIALS_TOPIC = "/cassl/trials"  # where the orchestrator publishes every trial's GraspTrial (and bags hold them)


class Phase(IntEnum):
    """GraspTrial.PHASE_*: which part of Algorithm 1 a trial belongs to."""

    SENSITIVITY = 0  # the quasi-random batch
    CURRICULUM = 1  # a curriculum stage
    BASELINE = 2  # data collection for a baseline method
    EVALUATION = 3  # a test-set evaluation, never trained on


class Outcome(IntEnum):
    """GraspTrial.OUTCOME_*: how a trial ended."""

    SUCCESS = 0
    MISSED = 1
    SLIPPED = 2
    COLLISION = 3
    UNREACHABLE = 4
    PLAN_FAILED = 5
    NO_DETECTION = 6
    TIMEOUT = 7
    ERROR = 8


LABELLED = frozenset({Outcome.SUCCESS, Outcome.MISSED, Outcome.SLIPPED, Outcome.COLLISION, Outcome.UNREACHABLE})


class PolicyMode(IntEnum):
    """GetGraspPolicy.MODE_*: how the policy chooses the controls."""

    GREEDY = 0
    EPSILON_GREEDY = 1
    CASSL_STAGE = 2
    RANDOM = 3

    @property
    def label(self) -> str:
        """The mode's name in profiles, logs and Sampling.mode: greedy, epsilon_greedy, cassl_stage, random."""
        return self.name.lower()
