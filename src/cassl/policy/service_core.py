"""The policy server's core, without ROS: check a GetGraspPolicy request, run the learner, build the answer.

Requests are duck-typed: anything with GetGraspPolicy.Request's fields (image, object.bbox, mode,
stage_dimension, learned_dimensions, epsilon, seed) will do, so the core is tested without DDS.
A bad request raises PolicyRequestError with a one-line reason; the core stays usable.

Per request, one generator seeded by request.seed draws the patch centres and then the sampler's
random branches, so the same request always gets the same answer from the same model.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cassl_base.codes import PolicyMode
from cassl_base.image_conversion import from_image_msg
from cassl_learner import samplers
from cassl_learner.checkpoints import CheckpointError, load_checkpoint
from cassl_learner.controls import NAMES, index_of, message_fields
from cassl_learner.inference import infer
from cassl_learner.network import PolicyNet
from cassl_learner.patches import Box, sample_centres
from cassl_msgs.msg import GraspControls
from cassl_msgs.srv import GetGraspPolicy


class PolicyRequestError(ValueError):
    """A request the policy cannot answer; the message says why."""


@dataclass(frozen=True)
class Answer:
    """What goes into a GetGraspPolicy response: bins (6,), values (6,), rules (6,) (GraspTrial.RULE_*),
    patch centre (x, y) in full-image pixels, the chosen patch's p_ij flattened in control order
    (empty in PolicyMode.RANDOM) and the id of the model that chose (empty in PolicyMode.RANDOM)."""

    bins: np.ndarray
    values: np.ndarray
    rules: np.ndarray
    patch: tuple[int, int]
    probabilities: np.ndarray
    model_id: str


def response_of(answer: Answer) -> GetGraspPolicy.Response:
    """The GetGraspPolicy response of an answer."""
    response = GetGraspPolicy.Response(success=True, model_id=answer.model_id, patch_x=answer.patch[0],
                                       patch_y=answer.patch[1], sampling_rules=[int(r) for r in answer.rules],
                                       probabilities=answer.probabilities.tolist())
    response.controls = GraspControls(**message_fields(answer.values), bins=[int(b) for b in answer.bins])
    return response


def model_id_of(path: Path, stage: int) -> str:
    """`NAME@stageK:SHA` with the first 12 hex digits of the file's sha256: names the exact checkpoint."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    return f"{path.name}@stage{stage}:{digest}"


class PolicyCore:
    """Holds the current model (or none) and answers requests for each sampling mode."""

    def __init__(self, n_patches: int = 150, patch_scale: float = 1.0,
                 epsilon_post: float = samplers.EPSILON_POST, epsilon_pre: float = samplers.EPSILON_PRE,
                 device: str = "cpu") -> None:
        if n_patches < 1:
            raise ValueError(f"n_patches must be at least 1, got {n_patches}")
        if not patch_scale > 0:
            raise ValueError(f"patch_scale must be positive, got {patch_scale}")
        for name, eps in (("epsilon_post", epsilon_post), ("epsilon_pre", epsilon_pre)):
            if not 0.0 <= eps <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {eps}")
        self.n_patches, self.patch_scale = n_patches, patch_scale
        self.epsilon_post, self.epsilon_pre = epsilon_post, epsilon_pre
        self.device = device
        self.model: PolicyNet | None = None
        self.model_id = ""

    def load(self, path: str | Path) -> str:
        """Switch to the checkpoint at path and return its model id; on CheckpointError the old model stays."""
        path = Path(path)
        checkpoint = load_checkpoint(path, device=self.device)
        try:
            model_id = model_id_of(path, checkpoint.stage)
        except OSError as e:
            raise CheckpointError(f"{path}: {e.strerror}") from None
        self.model, self.model_id = checkpoint.model, model_id
        return model_id

    def answer(self, request) -> Answer:
        """Controls, rules, patch and probabilities for a request; PolicyRequestError if it is bad."""
        image, box = check_image_and_box(request)
        rng = np.random.default_rng(int(request.seed))
        mode = int(request.mode)
        if mode == PolicyMode.RANDOM:
            centre = sample_centres(box, 1, rng)[0]
            choice = samplers.random(rng)
            return Answer(choice.bins, choice.values, choice.rules, (int(centre[0]), int(centre[1])),
                          np.zeros(0, dtype=np.float32), "")
        if mode not in set(PolicyMode):
            raise PolicyRequestError(f"unknown mode {mode}; modes are " +
                                     ", ".join(f"{m.value} ({m.label})" for m in PolicyMode))
        if self.model is None:
            raise PolicyRequestError(f"mode {PolicyMode(mode).label} needs a model and none is loaded "
                                     "(set parameter 'checkpoint' or call /policy/load); only random works")
        sampler = self._sampler(request, mode)
        result = infer(self.model, image, box, rng, self.n_patches, self.patch_scale)
        probs = result.patch_probs
        choice = sampler(probs, rng)
        return Answer(choice.bins, choice.values, choice.rules, result.centre,
                      np.concatenate(probs).astype(np.float32), self.model_id)

    def _sampler(self, request, mode: int):
        """The sampler of a model mode, checked before any inference: (probs, rng) -> Choice."""
        if mode == PolicyMode.GREEDY:
            return lambda probs, rng: samplers.greedy(probs)
        if mode == PolicyMode.EPSILON_GREEDY:
            eps = float(request.epsilon)
            if not (math.isfinite(eps) and 0.0 <= eps <= 1.0):
                raise PolicyRequestError(f"epsilon must be a number in [0, 1], got {eps}")
            return lambda probs, rng: samplers.epsilon_greedy(probs, eps, rng)
        order, stage = stage_order(str(request.stage_dimension), list(request.learned_dimensions))
        return lambda probs, rng: samplers.cassl_stage(probs, order, stage, rng, self.epsilon_post, self.epsilon_pre)


def check_image_and_box(request) -> tuple[np.ndarray, Box]:
    """The request's rgb8 image as HxWx3 uint8 and its bounding box, which must lie inside the image."""
    try:
        image = from_image_msg(request.image, "rgb8")
    except ValueError as e:
        raise PolicyRequestError(f"bad image: {e}") from None
    roi = request.object.bbox
    box = (int(roi.x_offset), int(roi.y_offset), int(roi.width), int(roi.height))
    height, width = image.shape[:2]
    if box[2] == 0 or box[3] == 0:
        raise PolicyRequestError(f"bounding box {box} (x, y, w, h) is empty")
    if box[0] + box[2] > width or box[1] + box[3] > height:
        raise PolicyRequestError(f"bounding box {box} (x, y, w, h) is outside the {width}x{height} image")
    return image, box


def stage_order(stage_dimension: str, learned: list[str]) -> tuple[tuple[str, ...], int]:
    """Curriculum order and 1-based stage for MODE_CASSL_STAGE: the learned controls, the stage's control,
    then the rest (Table I order; their place after k does not change the policy)."""
    try:
        for name in [stage_dimension, *learned]:
            index_of(name)
    except ValueError as e:
        raise PolicyRequestError(f"cassl_stage: {e}") from None
    if len(set(learned)) != len(learned) or stage_dimension in learned:
        raise PolicyRequestError(f"cassl_stage: learned_dimensions {learned} repeat a control or hold "
                                 f"the stage dimension {stage_dimension!r}")
    first = [*learned, stage_dimension]
    return tuple(first + [n for n in NAMES if n not in first]), len(first)
