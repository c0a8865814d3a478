"""The objects an experiment grasps: config/objects.yaml's splits of object ids (ROS-free, no simulator)."""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import yaml

from cassl.experiment.profile import PROFILE_DIR
from cassl_base.errors import ConfigError

OBJECTS_FILE = PROFILE_DIR.parent / "objects.yaml"
SPLITS = ("train", "set_a", "set_b", "set_c")
SPLIT_NAMES = {"A": "set_a", "B": "set_b", "C": "set_c"}  # the profiles' names for the test sets


@lru_cache(maxsize=None)
def object_splits() -> dict[str, Sequence[str]]:
    """The splits under their own names (train, set_a, set_b, set_c) and the profiles' (A, B, C)."""
    try:
        data = yaml.safe_load(OBJECTS_FILE.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{OBJECTS_FILE}: {exc}") from None
    if not isinstance(data, dict) or set(data) != set(SPLITS):
        raise ConfigError(f"{OBJECTS_FILE}: needs exactly the splits {', '.join(SPLITS)}")
    for name, ids in data.items():
        if not isinstance(ids, list) or not ids or not all(isinstance(i, str) and i for i in ids):
            raise ConfigError(f"{OBJECTS_FILE}: split '{name}' must be a non-empty list of object ids")
    splits = {name: tuple(ids) for name, ids in data.items()}
    return {**splits, **{short: splits[name] for short, name in SPLIT_NAMES.items()}}
