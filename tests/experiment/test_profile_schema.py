"""The profile's schema (cassl.experiment.profile): every committed profile reads as it did before the schema, and
each bad file, key or value stops it with one line naming the file and the key."""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path

import pytest
import yaml

import cassl.experiment.profile as profile_module
from cassl.cli import main
from cassl.experiment.profile import PROFILE_DIR, load_profile
from cassl_base.errors import ConfigError

HERE = Path(__file__).resolve().parent
BEFORE = json.loads((HERE / "profiles_before_schema.json").read_text())  # the loader before the schema (f56c970)
TINY = yaml.safe_load((PROFILE_DIR / "tiny.yaml").read_text())


def _assert_same(value, recorded, where: str) -> None:
    """`value` is what the loader before the schema gave, as recorded (a dataclass as its class and fields, a tuple
    marked): the same types (30.0 not 30, tuples not lists) and values; a field a dataclass gained since (not
    the profile's) at its default."""
    if dataclasses.is_dataclass(value):
        assert recorded["dataclass"] == type(value).__name__, where
        fields = dataclasses.fields(value)
        assert set(recorded["fields"]) <= {f.name for f in fields}, where
        for f in fields:
            if f.name in recorded["fields"]:
                _assert_same(getattr(value, f.name), recorded["fields"][f.name], f"{where}.{f.name}")
            else:
                default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
                assert getattr(value, f.name) == default, f"{where}.{f.name}"
    elif isinstance(value, tuple):
        assert list(recorded) == ["tuple"] and len(value) == len(recorded["tuple"]), where
        for i, (v, r) in enumerate(zip(value, recorded["tuple"])):
            _assert_same(v, r, f"{where}[{i}]")
    else:
        assert type(value) is type(recorded) and value == recorded, (where, value, recorded)


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_a_profile_reads_exactly_as_before_the_schema(name):
    path = PROFILE_DIR / name if (PROFILE_DIR / name).is_file() else HERE / name  # two here: every key, the least
    if not path.is_file():
        pytest.skip(f"{name} is no longer a profile")
    _assert_same(load_profile(path), BEFORE[name], name)


def test_the_comparison_sees_a_changed_type_or_value():
    recorded = BEFORE["tiny.yaml"]
    profile = load_profile("tiny")
    for changed in (dataclasses.replace(profile, trial_timeout_s=20), dataclasses.replace(profile, retries=2),
                    dataclasses.replace(profile, evaluation=list(profile.evaluation))):
        with pytest.raises(AssertionError):
            _assert_same(changed, recorded, "tiny")


def test_every_committed_profile_reads_and_by_its_name():
    names = sorted(p.stem for p in PROFILE_DIR.glob("*.yaml"))
    assert len(names) >= 8
    for name in names:
        assert load_profile(name) == load_profile(PROFILE_DIR / f"{name}.yaml")


def test_the_docstring_lists_every_key():
    doc = profile_module.__doc__
    models = [m for m in vars(profile_module).values()
              if isinstance(m, type) and issubclass(m, profile_module._Mapping) and m is not profile_module._Mapping]
    assert len(models) == 9
    missing = [f"{m.__name__}.{key}" for m in models for key in m.model_fields if f"{key}:" not in doc]
    assert not missing


def _edit(path: str, value=None, *, drop: bool = False, rename: str | None = None) -> dict:
    """tiny.yaml with the key at `path` (dotted) set to value, dropped or renamed."""
    data = copy.deepcopy(TINY)
    *parents, key = path.split(".")
    node = data
    for part in parents:
        node = node[part]
    if rename is not None:
        node[rename] = node.pop(key)
    elif drop:
        del node[key]
    else:
        node[key] = value
    return data


BAD = [  # (the file's data, what the line says after the file's name)
    (_edit("seed", rename="seeed"), "unknown key `seeed`; did you mean `seed`?"),
    (_edit("foo", 1), "unknown key `foo` (the keys at the top: name, seed, sensitivity,"),
    (_edit("training.epochs", rename="epochz"), "unknown key `training.epochz`; did you mean `training.epochs`?"),
    (_edit("sensitivity.sobol_n", rename="sobol"),
     "unknown key `sensitivity.sobol`; did you mean `sensitivity.sobol_n`?"),
    (_edit("evaluation.B.split", rename="splt"), "unknown key `evaluation.B.splt`; did you mean `evaluation.B.split`?"),
    (_edit("study.evaluation.A.placement", rename="placment"),
     "unknown key `study.evaluation.A.placment`; did you mean `study.evaluation.A.placement`?"),
    (_edit("trial.colour", "red"), "unknown key `trial.colour` (the keys of `trial`: timeout_s, retries)"),
    (_edit("training.epochs", drop=True), "missing key `training.epochs`"),
    (_edit("name", drop=True), "missing key `name`"),
    (_edit("study.evaluation", drop=True), "missing key `study.evaluation`"),
    (_edit("training", 5), "`training` must be a mapping of keys, not 5"),
    (_edit("evaluation", ["A", "B"]), "`evaluation` must be a mapping of names, not ['A', 'B']"),
    (_edit("name", ""), "`name` must not be empty, not ''"),
    (_edit("seed", -1), "`seed` must be at least 0, not -1"),
    (_edit("seed", "zero"), "`seed` must be an integer, not 'zero'"),
    (_edit("training.epochs", 0), "`training.epochs` must be at least 1, not 0"),
    (_edit("training.epochs", 1.5), "`training.epochs` must be an integer, not 1.5"),
    (_edit("training.epochs", True), "`training.epochs` must be an integer, not True"),
    (_edit("training.input_size", 8), "`training.input_size` must be at least 32, not 8"),
    (_edit("training.batch_size", 0), "`training.batch_size` must be at least 1, not 0"),
    (_edit("training.lr", 0), "`training.lr` must be above 0, not 0"),
    (_edit("training.lr", "fast"), "`training.lr` must be a number, not 'fast'"),
    (_edit("training.lr", float("nan")), "`training.lr` must be a finite number, not nan"),
    (_edit("training.new_weight", -1), "`training.new_weight` must be above 0, not -1"),
    (_edit("training.val_fraction", 1.5), "`training.val_fraction` must be in [0, 1], not 1.5"),
    (_edit("training.members", 0), "`training.members` must be at least 1, not 0"),
    (_edit("training.patch_px", -4), "`training.patch_px` must be at least 0, not -4"),
    (_edit("training.keep_best", "maybe"), "`training.keep_best` must be true or false, not 'maybe'"),
    (_edit("training.trunk", "resnet"),
     "`training.trunk` must be one of 'alexnet', 'compact' or 'efficientnet_lite0', not 'resnet'"),
    (_edit("training.frozen", True),
     "`training.frozen`: only a pretrained trunk (efficientnet_lite0) can be frozen, not compact"),
    (_edit("sensitivity.sobol_n", 1), "`sensitivity.sobol_n` must be at least 2, not 1"),
    (_edit("sensitivity.surrogate_n", 1), "`sensitivity.surrogate_n` must be at least 2, not 1"),
    (_edit("sensitivity.source", "guess"), "`sensitivity.source` must be one of 'trials' or 'surrogate', not 'guess'"),
    (_edit("sensitivity.surrogate", "cubic"),
     "`sensitivity.surrogate` must be one of 'additive' or 'pairwise', not 'cubic'"),
    (_edit("curriculum.stage_trials", 0), "`curriculum.stage_trials` must be at least 1, not 0"),
    (_edit("curriculum.epsilon_post", 1.5), "`curriculum.epsilon_post` must be in [0, 1], not 1.5"),
    (_edit("curriculum.epsilon_pre", -0.1), "`curriculum.epsilon_pre` must be in [0, 1], not -0.1"),
    (_edit("curriculum.order", ["theta", "alpha"]),
     "`curriculum.order` must be 'auto' or a list naming each of theta, alpha, beta, height, mode, force once"),
    (_edit("policy.n_patches", 0), "`policy.n_patches` must be at least 1, not 0"),
    (_edit("objects.train", "everything"),
     "`objects.train` must be a split of config/objects.yaml: train, set_a, set_b, set_c, A, B, C, not 'everything'"),
    (_edit("evaluation.B.split", "D"), "`evaluation.B.split` must be a split of config/objects.yaml: train,"),
    (_edit("evaluation.B.trials_per_object", 0), "`evaluation.B.trials_per_object` must be at least 1, not 0"),
    (_edit("evaluation.B.placement", "sideways"),
     "`evaluation.B.placement` must be one of 'random' or 'canonical', not 'sideways'"),
    (_edit("trial.timeout_s", 0), "`trial.timeout_s` must be above 0, not 0"),
    (_edit("trial.retries", -1), "`trial.retries` must be at least 0, not -1"),
    (_edit("view", "rgbx"), "`view` must be one of 'rgb', 'rgbd' or 'none', not 'rgbx'"),
    (_edit("study.placement_seed", -1), "`study.placement_seed` must be at least 0, not -1"),
    (_edit("study.staged_epsilon", 2), "`study.staged_epsilon` must be in [0, 1], not 2"),
    (_edit("study.stability_resamples", 0), "`study.stability_resamples` must be at least 1, not 0"),
    (_edit("study.training_seeds", 0), "`study.training_seeds` must be at least 1, not 0"),
    (_edit("study.blind_baselines", 1), "`study.blind_baselines` must be true or false, not 1"),
    (_edit("study.stage_evaluation", {"Z": 2}), "`study.stage_evaluation`: names Z, not a set of study.evaluation"),
    (_edit("study.stage_evaluation.A", 0), "`study.stage_evaluation.A` must be at least 1, not 0"),
    (_edit("study.evaluation.C.split", "E"), "`study.evaluation.C.split` must be a split of config/objects.yaml"),
]


@pytest.mark.parametrize("data, says", BAD, ids=[says.split(" must")[0].split(";")[0] for _, says in BAD])
def test_a_bad_key_or_value_is_one_line_naming_the_file_and_the_key(tmp_path, data, says):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ConfigError) as error:
        load_profile(path)
    line = str(error.value)
    assert line.startswith(f"{path}: {says}") and "\n" not in line, line


@pytest.mark.parametrize("text, says", [
    ("This is a text file, not a profile.\nIt has two lines.\n",
     "not a profile: a profile is a mapping of keys (name: ..., seed: ...), this file holds a string"),
    ("- name\n- seed\n", "not a profile: a profile is a mapping of keys (name: ..., seed: ...), this file holds a "
                         "list"),
    ("", "empty: a profile needs the keys name, seed, sensitivity, curriculum, training, policy, objects, evaluation, "
         "trial (every key and its default: cassl.experiment.profile)"),
    ("# a comment, nothing else\n", "empty: a profile needs the keys name, seed,"),
    ("name: [quick\n", "malformed YAML"),
])
def test_a_file_that_is_not_a_profile_is_one_line(tmp_path, text, says):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as error:
        load_profile(path)
    assert str(error.value).startswith(f"{path}: {says}") and "\n" not in str(error.value)


def test_an_unknown_profile_names_the_known_ones():
    with pytest.raises(ConfigError, match=r"^no profile nowhere \(known: .*quick.*tiny"):
        load_profile("nowhere")


def test_a_number_yaml_reads_as_a_string_still_reads(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(_edit("training.lr", "1e-4")))  # YAML 1.1: `lr: 1e-4` is the string '1e-4'
    assert load_profile(path).train.lr == 1e-4


def test_a_bad_profile_on_the_command_line_is_one_line_exit_2_and_makes_no_run_folder(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(_edit("training.epochs", rename="epochz")))
    assert main(["collect", "--profile", str(path), "--run-dir", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {path}: unknown key `training.epochz`; did you mean `training.epochs`?\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]
