"""Experiment profiles (config/profiles/NAME.yaml): how many trials of each kind, and how to train.

Every key, with its default (none: the key is required) and what it may be; a profile is checked against this
schema when it is read (the pydantic models below), and an unknown key, a missing one or a bad value stops it
with one line naming the file and the key.

    name: quick                                     # a non-empty string
    seed: 0                                         # an integer >= 0
    sensitivity:
      sobol_n: 16                                   # 14 * sobol_n quasi-random trials (sobol_n >= 2)
      source: trials                                # trials (default) | surrogate
      surrogate: additive                           # additive (default) | pairwise (cassl_learner.surrogates)
      surrogate_n: 512                              # its dense design's base samples (default 512, >= 2)
    curriculum:
      order: auto                                   # auto (default: Eqn. 2) or a list naming each control once
      stage_trials: 60                              # >= 1
      epsilon_post: 0.15                            # default 0.15, in [0, 1]
      epsilon_pre: 0.7                              # default 0.7, in [0, 1]
    training:
      trunk: compact                                # a trunk of cassl_learner.network: alexnet, compact, ...
      input_size: 64                                # px, >= 32
      epochs: 8                                     # >= 1
      batch_size: 64                                # default 64, >= 1
      lr: 1.0e-4                                    # default 1e-4, above 0
      new_weight: 2.5                               # the newest stage's weight: default 2.5, above 0
      val_fraction: 0.2                             # default 0.2, in [0, 1]
      rotate_theta: false                           # default no
      frozen: false                                 # default no (pretrained trunks only)
      patch_px: 0                                   # default 0: patches of the box's side; else a side in px
      centre_patch: false                           # default no: the policy scores sampled patches; yes: the
                                                    # box's centre alone
      members: 1                                    # default 1: one network; K: an ensemble of K
      keep_best: false                              # default no: the last epoch's weights
    policy: {n_patches: 150}                        # >= 1
    objects: {train: train}                         # object split the robot learns on (cassl.experiment.objects:
                                                    # train, A, B, C, or set_a, set_b, set_c)
    evaluation:                                     # per test set (any name): split, trials per object (>= 1),
      A: {split: A, trials_per_object: 2, placement: random}      # placement random (default) | canonical
      C: {split: C, trials_per_object: 8, placement: canonical}
    trial: {timeout_s: 30, retries: 2}              # timeout_s above 0, retries >= 0
    view: rgb                                       # what each trial shows viewers and bags (cassl.orchestrator.view):
                                                    # rgb (default), rgbd (also depth) or none
    study:                                          # optional: `cassl study` (see cassl.experiment.study)
      placement_seed: 1                             # the paired evaluation's placements, the same for every model
                                                    # (default 1, >= 0)
      evaluation: {A: {split: A, trials_per_object: 10, placement: random}, ...}   # required, as `evaluation`
      stage_evaluation: {A: 20, B: 20}              # curriculum models CL1..CL5: the first N (>= 1) placements of
                                                    # a set of study.evaluation (default: none)
      staged_epsilon: 0.15                          # staged learning's on-policy exploration (default 0.15, [0, 1])
      stability_resamples: 200                      # bootstrap resamples of the batch for the ranking's stability
                                                    # (default 200, >= 1)
      training_seeds: 3                             # M0 trained with 3 training seeds (default 1), all evaluated
      blind_baselines: true                         # a blind M0 and M0's modal control vector, in a random patch
                                                    # and at the box's centre (the centre constant), evaluated
                                                    # (default no)
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cassl_base.errors import ConfigError
from cassl_learner.controls import NAMES
from cassl_learner.network import TRUNKS, NetworkConfig
from cassl_learner.surrogates import SURROGATES
from cassl_learner.training import TrainConfig

PROFILE_DIR = Path(__file__).resolve().parents[3] / "config" / "profiles"
PLACEMENTS = ("random", "canonical")


VIEWS = ("rgb", "rgbd", "none")  # a profile's `view`: the frame, the frame and its depth, nothing

@dataclass(frozen=True)
class EvalSet:
    name: str
    split: str
    trials_per_object: int
    placement: str


@dataclass(frozen=True)
class StudySettings:
    """What `cassl study` adds to a profile: the paired evaluation protocol and the baselines' settings."""

    placement_seed: int
    evaluation: tuple[EvalSet, ...]
    stage_evaluation: tuple[tuple[str, int], ...]  # (set, first N placements) for the intermediate stages
    staged_epsilon: float
    stability_resamples: int = 200
    training_seeds: int = 1  # M0 trained with this many training seeds: the replicate's own and more
    blind_baselines: bool = False  # a blind M0; M0's most frequent control vector held constant (modal; centre)

    @property
    def baselines(self) -> tuple[str, ...]:
        """The replicate's extra models, each evaluated on M0's placements: M0_t1.. (M0's data and settings,
        training seed = replicate seed + 1000 k), blind, modal, centre (the modal vector at the box's centre)."""
        return (*(f"M0_t{k}" for k in range(1, self.training_seeds)),
                *(("blind", "modal", "centre") if self.blind_baselines else ()))


@dataclass(frozen=True)
class Profile:
    name: str
    seed: int
    sobol_n: int
    sensitivity_source: str
    order: tuple[str, ...] | None  # None: from the sensitivity analysis (Eqn. 2)
    stage_trials: int
    epsilon_post: float
    epsilon_pre: float
    train: TrainConfig
    n_patches: int
    train_split: str
    evaluation: tuple[EvalSet, ...]
    trial_timeout_s: float
    retries: int
    study: StudySettings | None = None
    surrogate: str = "additive"  # the surrogate's kind (cassl_learner.surrogates.SURROGATES)
    surrogate_n: int = 512  # base samples of the dense design the surrogate is analysed on
    view: str = "rgb"  # what each trial publishes for viewers: one of VIEWS (cassl.orchestrator.view)

    @property
    def sensitivity_trials(self) -> int:
        return 14 * self.sobol_n


def load_profile(name_or_path: str | Path) -> Profile:
    """A profile by name (config/profiles/NAME.yaml) or path; ConfigError with a one-line reason if bad."""
    path = Path(name_or_path)
    if not path.suffix:
        path = PROFILE_DIR / f"{name_or_path}.yaml"
    try:
        data = yaml.safe_load(path.read_text())
    except OSError:
        known = ", ".join(sorted(p.stem for p in PROFILE_DIR.glob("*.yaml")))
        raise ConfigError(f"no profile {name_or_path} (known: {known})") from None
    except (yaml.YAMLError, ValueError):  # ValueError: not text (UnicodeDecodeError)
        raise ConfigError(f"{path}: malformed YAML") from None
    if data is None:
        raise ConfigError(f"{path}: empty: a profile needs the keys {', '.join(_required(_ProfileFile))} (every key "
                          "and its default: cassl.experiment.profile)")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: not a profile: a profile is a mapping of keys (name: ..., seed: ...), this file "
                          f"holds a {_kind(data)}")
    try:
        return _ProfileFile.model_validate(data).profile()
    except ValidationError as exc:
        raise ConfigError(f"{path}: {_reason(exc)}") from None
    except ValueError as exc:  # a dataclass's own check (NetworkConfig, TrainConfig) the schema let through
        raise ConfigError(f"{path}: {exc}") from None


# The schema: one pydantic model per mapping of the file, unknown keys forbidden, every value's type and range.

def _no_bool(value: Any) -> Any:
    if isinstance(value, bool):  # YAML's yes/no/true/false: not a number
        raise PydanticCustomError("number_type", "must be a number")
    return value


def _probability(value: float) -> float:
    if not 0.0 <= value <= 1.0:
        raise PydanticCustomError("probability", "must be in [0, 1]")
    return value


def _known_split(value: str) -> str:
    from cassl.experiment.objects import SPLIT_NAMES, SPLITS  # objects.py imports this module's PROFILE_DIR

    if value not in (*SPLITS, *SPLIT_NAMES):
        raise PydanticCustomError("split", "must be a split of config/objects.yaml: {splits}",
                                  {"splits": ", ".join((*SPLITS, *SPLIT_NAMES))})
    return value


Int = Annotated[int, Strict()]  # a YAML integer: not 2.0, "2" or true
Float = Annotated[float, BeforeValidator(_no_bool), Field(allow_inf_nan=False)]  # also "1e-4" (YAML 1.1: a string)
Bool = Annotated[bool, Strict()]
Probability = Annotated[Float, AfterValidator(_probability)]
Split = Annotated[str, AfterValidator(_known_split)]


class _Mapping(BaseModel):
    """A mapping of the file: its keys are the fields; an unknown key is named with the nearest known one."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict):
            for key in data:
                if key not in cls.model_fields:
                    near = difflib.get_close_matches(str(key), list(cls.model_fields), n=1)
                    raise PydanticCustomError("unknown_key", "unknown key `{key}`",
                                              {"key": str(key), "near": near[0] if near else "",
                                               "known": ", ".join(cls.model_fields)})
        return data


class _Sensitivity(_Mapping):
    sobol_n: Annotated[Int, Field(ge=2)]
    source: Literal["trials", "surrogate"] = "trials"
    surrogate: Literal[tuple(SURROGATES)] = "additive"  # type: ignore[valid-type]
    surrogate_n: Annotated[Int, Field(ge=2)] = 512


class _Curriculum(_Mapping):
    order: Literal["auto"] | tuple[str, ...] = "auto"
    stage_trials: Annotated[Int, Field(ge=1)]
    epsilon_post: Probability = 0.15
    epsilon_pre: Probability = 0.7

    @field_validator("order", mode="before")
    @classmethod
    def _order(cls, value: Any) -> Any:
        if value == "auto" or (isinstance(value, list) and all(isinstance(v, str) for v in value)
                               and sorted(value) == sorted(NAMES)):
            return value
        raise PydanticCustomError("order", "must be 'auto' or a list naming each of {names} once",
                                  {"names": ", ".join(NAMES)})


class _Training(_Mapping):
    trunk: Literal[tuple(TRUNKS)]  # type: ignore[valid-type]
    input_size: Annotated[Int, Field(ge=32)]
    epochs: Annotated[Int, Field(ge=1)]
    batch_size: Annotated[Int, Field(ge=1)] = 64
    lr: Annotated[Float, Field(gt=0)] = 1e-4
    new_weight: Annotated[Float, Field(gt=0)] = 2.5
    val_fraction: Probability = 0.2
    rotate_theta: Bool = False
    frozen: Bool = False
    patch_px: Annotated[Int, Field(ge=0)] = 0
    centre_patch: Bool = False
    members: Annotated[Int, Field(ge=1)] = 1
    keep_best: Bool = False

    @field_validator("frozen")
    @classmethod
    def _frozen(cls, value: bool, info: ValidationInfo) -> bool:
        trunk = info.data.get("trunk")
        if value and trunk is not None and not TRUNKS[trunk].pretrained:
            raise PydanticCustomError("frozen", "only a pretrained trunk ({pretrained}) can be frozen, not {trunk}",
                                      {"pretrained": ", ".join(n for n, t in TRUNKS.items() if t.pretrained),
                                       "trunk": trunk})
        return value


class _Policy(_Mapping):
    n_patches: Annotated[Int, Field(ge=1)]


class _Objects(_Mapping):
    train: Split


class _EvalSet(_Mapping):
    split: Split
    trials_per_object: Annotated[Int, Field(ge=1)]
    placement: Literal[PLACEMENTS] = "random"  # type: ignore[valid-type]


class _Trial(_Mapping):
    timeout_s: Annotated[Float, Field(gt=0)]
    retries: Annotated[Int, Field(ge=0)]


class _Study(_Mapping):
    placement_seed: Annotated[Int, Field(ge=0)] = 1
    evaluation: dict[str, _EvalSet]
    stage_evaluation: dict[str, Annotated[Int, Field(ge=1)]] = {}
    staged_epsilon: Probability = 0.15
    stability_resamples: Annotated[Int, Field(ge=1)] = 200
    training_seeds: Annotated[Int, Field(ge=1)] = 1
    blind_baselines: Bool = False

    @field_validator("stage_evaluation")
    @classmethod
    def _stage_sets(cls, value: dict[str, int], info: ValidationInfo) -> dict[str, int]:
        sets = info.data.get("evaluation")
        unknown = [name for name in value if sets is not None and name not in sets]
        if unknown:
            raise PydanticCustomError("stage_set", "names {name}, not a set of study.evaluation ({sets})",
                                      {"name": unknown[0], "sets": ", ".join(sets)})
        return value


class _ProfileFile(_Mapping):
    name: Annotated[str, Field(min_length=1)]
    seed: Annotated[Int, Field(ge=0)]
    sensitivity: _Sensitivity
    curriculum: _Curriculum
    training: _Training
    policy: _Policy
    objects: _Objects
    evaluation: dict[str, _EvalSet]
    trial: _Trial
    view: Literal[VIEWS] = "rgb"  # type: ignore[valid-type]
    study: _Study | None = None

    def profile(self) -> Profile:
        sens, cur, tr = self.sensitivity, self.curriculum, self.training
        return Profile(
            name=self.name, seed=self.seed, sobol_n=sens.sobol_n, sensitivity_source=sens.source,
            order=None if cur.order == "auto" else cur.order, stage_trials=cur.stage_trials,
            epsilon_post=cur.epsilon_post, epsilon_pre=cur.epsilon_pre,
            train=TrainConfig(
                network=NetworkConfig(tr.trunk, tr.input_size, frozen=tr.frozen, patch_px=tr.patch_px,
                                      centre_patch=tr.centre_patch),
                epochs=tr.epochs, batch_size=tr.batch_size, lr=tr.lr, new_weight=tr.new_weight,
                val_fraction=tr.val_fraction, rotate_theta=tr.rotate_theta, members=tr.members,
                keep_best=tr.keep_best, seed=self.seed,
            ),
            n_patches=self.policy.n_patches, train_split=self.objects.train, evaluation=_eval_sets(self.evaluation),
            trial_timeout_s=self.trial.timeout_s, retries=self.trial.retries,
            study=None if self.study is None else StudySettings(
                self.study.placement_seed, _eval_sets(self.study.evaluation),
                tuple(self.study.stage_evaluation.items()), self.study.staged_epsilon,
                self.study.stability_resamples, self.study.training_seeds, self.study.blind_baselines),
            surrogate=sens.surrogate, surrogate_n=sens.surrogate_n, view=self.view,
        )


def _eval_sets(sets: dict[str, _EvalSet]) -> tuple[EvalSet, ...]:
    return tuple(EvalSet(name, e.split, e.trials_per_object, e.placement) for name, e in sets.items())


def _required(model: type[BaseModel]) -> list[str]:
    return [name for name, field in model.model_fields.items() if field.is_required()]


def _kind(value: Any) -> str:
    return {str: "string", list: "list", int: "number", float: "number", bool: "boolean"}.get(type(value),
                                                                                             type(value).__name__)


WHAT = {  # pydantic's error types, as this module says them
    "int_type": "must be an integer", "int_from_float": "must be an integer", "int_parsing": "must be an integer",
    "float_type": "must be a number", "float_parsing": "must be a number", "finite_number": "must be a finite number",
    "bool_type": "must be true or false", "string_type": "must be a string", "string_too_short": "must not be empty",
    "model_type": "must be a mapping of keys", "model_attributes_type": "must be a mapping of keys",
    "dict_type": "must be a mapping of names", "tuple_type": "must be a list", "list_type": "must be a list",
}


def _reason(exc: ValidationError) -> str:
    """The first of the file's problems, on one line: the key (dotted from the top) and what it must be."""
    error = exc.errors(include_url=False)[0]
    loc = [str(part) for part in error["loc"]]
    kind, ctx = error["type"], error.get("ctx", {})
    if kind == "unknown_key":  # named from the top, with the nearest known key (or those it could be)
        key, near = (".".join([*loc, ctx[k]]) for k in ("key", "near"))
        return f"unknown key `{key}`; did you mean `{near}`?" if ctx["near"] else \
            f"unknown key `{key}` (the keys {'of `' + '.'.join(loc) + '`' if loc else 'at the top'}: {ctx['known']})"
    key = ".".join(loc)
    if kind == "missing":
        return f"missing key `{key}`"
    if kind == "extra_forbidden":  # not reached: _Mapping names unknown keys first
        return f"unknown key `{key}`"
    what = {"greater_than_equal": f"must be at least {ctx.get('ge')}", "greater_than": f"must be above {ctx.get('gt')}",
            "literal_error": f"must be one of {ctx.get('expected')}"}.get(kind) or WHAT.get(kind) or error["msg"]
    if not what.startswith("must"):  # a check of this module's that says it all
        return f"`{key}`: {what}"
    return f"`{key}` {what}, not {_shown(error.get('input'))}"


def _shown(value: Any) -> str:
    text = repr(value) if not isinstance(value, float) or math.isfinite(value) else str(value)
    return text if len(text) <= 60 else f"{text[:57]}..."
