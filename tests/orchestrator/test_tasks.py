"""The orchestrator's tasks checked at the node's start, and the plan each runs (no graph)."""

from __future__ import annotations

import dataclasses

import pytest

from cassl.experiment.profile import load_profile
from cassl.orchestrator.tasks import Task
from cassl_base.codes import Phase
from cassl_base.errors import ConfigError


def _task(tmp_path, name, **kwargs) -> Task:
    return Task(name, kwargs.pop("profile", load_profile("smoke")), tmp_path, tmp_path / "bags", **kwargs)


def test_an_unknown_task_a_bad_checkpoint_or_method_and_a_study_without_protocol_stop_at_the_start(tmp_path):
    with pytest.raises(ConfigError, match="task must be one of experiment, collect, evaluate, study"):
        _task(tmp_path, "train")
    with pytest.raises(ConfigError, match="missing.pt"):
        _task(tmp_path, "evaluate", checkpoint=tmp_path / "missing.pt")
    with pytest.raises(ConfigError, match="methods must be distinct names"):
        _task(tmp_path, "study", study_methods=("cassl", "nonsense"))
    no_study = dataclasses.replace(load_profile("smoke"), study=None)
    with pytest.raises(ConfigError, match="has no study section"):
        _task(tmp_path, "study", profile=no_study, study_methods=("cassl",))


def test_collect_plans_the_quasi_random_batch_and_experiment_the_whole_of_algorithm_1(tmp_path):
    everything = _task(tmp_path, "experiment").plan()
    batch = _task(tmp_path, "collect").plan()
    assert batch and all(t.phase == Phase.SENSITIVITY for t in batch)
    assert batch == [t for t in everything if t.phase == Phase.SENSITIVITY] and len(everything) > len(batch)
