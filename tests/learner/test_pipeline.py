"""Algorithm 1 in miniature, through the public API as docs/learner.md shows it."""
import numpy as np

from cassl_learner.checkpoints import load_checkpoint, save_checkpoint
from cassl_learner.controls import NAMES
from cassl_learner.curriculum import rank
from cassl_learner.datasets import TrialRecord, build_dataset, concatenate, design_outcomes
from cassl_learner.design import sobol_design
from cassl_learner.inference import infer
from cassl_learner.network import NetworkConfig
from cassl_learner.samplers import Rule, cassl_stage, quasi_random
from cassl_learner.sensitivity import analyze
from cassl_learner.training import TrainConfig, train_stage

SCENE = np.full((120, 160, 3), 90, dtype=np.uint8)
SCENE[40:80, 60:100] = (200, 60, 40)
BOX = (60, 40, 40, 40)


def grasp(trial_id, stage, choice, centre, rng, design_row=-1):
    """A simulated trial: success likelier at height bins 3-4; design rows 5 and 19 run out of planning time."""
    success = bool(rng.random() < (0.6 if choice.bins[3] >= 3 else 0.1))
    outcome = 5 if design_row in (5, 19) else (0 if success else 1)
    return TrialRecord(trial_id, "s", 1 if stage else 0, stage, design_row, f"obj{trial_id % 4}",
                       SCENE[20:100, 40:120].copy(), (40, 20, 80, 80), BOX, centre, choice.bins, choice.values,
                       choice.rules, success and outcome == 0, outcome)


def test_cassl_in_miniature(tmp_path):
    rng = np.random.default_rng(0)
    design = sobol_design(16, seed=1)
    records = [grasp(r, 0, quasi_random(v), (80, 60), rng, design_row=r) for r, v in enumerate(design.values)]
    indices = analyze(design, design_outcomes(records, len(design)), seed=1)
    assert indices.dropped == (0, 1) and indices.n == 14  # base samples with a plan failure are left out
    curriculum = rank(indices)
    assert sorted(curriculum.order) == sorted(NAMES)

    config = TrainConfig(NetworkConfig("compact", 32), epochs=1, seed=0)
    data = build_dataset(records, 32)
    model, _ = train_stage(data, config)
    save_checkpoint(tmp_path / "stage0.pt", model, config, data.digest(), 0, curriculum.order)
    model = load_checkpoint(tmp_path / "stage0.pt", expect=config.network).model

    new = []
    for t in range(40):
        result = infer(model, SCENE, BOX, np.random.default_rng(t), n_patches=20)
        choice = cassl_stage(result.patch_probs, curriculum.order, 1, np.random.default_rng(t))
        assert choice.rules[NAMES.index(curriculum.order[0])] == Rule.UNCERTAINTY
        new.append(grasp(1000 + t, 1, choice, result.centre, rng))
    aggregated = concatenate([data, build_dataset(new, 32)])
    tuned, history = train_stage(aggregated, config, model=model)
    assert tuned is model and np.isfinite(history[0]["train_loss"])
