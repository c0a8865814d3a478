"""`cassl train` on bags of trial records: progress, validation accuracy, a checkpoint that loads, fine-tuning."""
import re

import numpy as np
import pytest
import torch
from policy_helpers import trial_message

from cassl.bag.trials import write_trials
from cassl.cli import main
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.network import NetworkConfig

ORDER = ["height", "theta", "force", "mode", "alpha", "beta"]


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """A stage-0 and a stage-1 bag; a trial's crop is reddish when it succeeded (a cue the network can learn)."""
    folder = tmp_path_factory.mktemp("train")
    rng = np.random.default_rng(3)
    values = [0.3, 0.0, 0.1, 0.5, 1, 30.0]
    stage0 = [trial_message("s", i, values, bool(rng.random() < 0.4), design_row=i) for i in range(160)]
    stage1 = [trial_message("s", 500 + i, values, bool(rng.random() < 0.4), phase=1, stage=1) for i in range(60)]
    evaluation = [trial_message("s", 900 + i, values, True, phase=3) for i in range(30)]
    write_trials(folder / "stage0", stage0)
    write_trials(folder / "stage1", stage1 + evaluation)
    return folder


@pytest.fixture(autouse=True)
def two_threads():
    torch.set_num_threads(2)


def test_train_writes_a_checkpoint_and_learns_the_cue(bags, tmp_path, capsys):
    out = tmp_path / "m0.pt"
    assert main(["train", str(bags / "stage0"), str(bags / "stage1"), "--out", str(out), "--input-size", "32",
                 "--epochs", "6", "--lr", "1e-3", "--stage", "0", "--order", ",".join(ORDER)]) == 0
    printed = capsys.readouterr().out
    assert "training stage 0 on 160 labelled trials of 5 objects" in printed
    epochs = re.findall(r"epoch (\d)/6: train loss [\d.]+, val loss [\d.]+, val accuracy ([\d.]+)", printed)
    assert [int(e) for e, _ in epochs] == list(range(1, 7))
    assert float(epochs[-1][1]) > 0.85, printed
    checkpoint = load_checkpoint(out, expect=NetworkConfig("compact", 32))
    assert checkpoint.stage == 0 and checkpoint.curriculum == tuple(ORDER) and checkpoint.train.epochs == 6


def test_fine_tuning_the_next_stage(bags, tmp_path, capsys):
    first, second = tmp_path / "m0.pt", tmp_path / "m1.pt"
    assert main(["train", str(bags / "stage0"), "--out", str(first), "--input-size", "32", "--epochs", "1"]) == 0
    assert main(["train", str(bags / "stage0"), str(bags / "stage1"), "--out", str(second), "--init", str(first),
                 "--epochs", "1"]) == 0
    printed = capsys.readouterr().out
    assert "training stage 1 on 220 labelled trials" in printed and "60 of the newest stage 1" in printed
    assert f"fine-tuning {first}" in printed
    tuned = load_checkpoint(second)
    assert tuned.stage == 1 and tuned.train.network == NetworkConfig("compact", 32) and tuned.curriculum == ()
    before = load_checkpoint(first).model.state_dict()
    assert any(not torch.equal(v, before[k]) for k, v in tuned.model.state_dict().items())
    assert main(["train", str(bags / "stage0"), "--out", str(tmp_path / "x.pt"), "--init", str(first),
                 "--trunk", "alexnet"]) == 2
    assert "is a compact network at 32 px" in capsys.readouterr().err


def test_bad_input(bags, tmp_path, capsys):
    lucky = tmp_path / "lucky"
    write_trials(lucky, [trial_message("s", i, [0, 0, 0, 0.5, 1, 30], True) for i in range(10)])
    failed = tmp_path / "failed"
    write_trials(failed, [trial_message("s", i, [0, 0, 0, 0.5, 1, 30], False, outcome=7) for i in range(10)])
    cases = [
        ([str(lucky)], "all 10 training trials succeeded: nothing to learn from"),
        ([str(failed)], "no labelled trials to train on"),
        ([str(tmp_path / "nothing")], "no such bag"),
        ([str(bags / "stage0"), "--init", str(tmp_path / "none.pt")], "no such checkpoint"),
        ([str(bags / "stage0"), "--order", "theta,alpha"], "a fixed order must name each of"),
        ([str(bags / "stage0"), "--epochs", "0"], "argument --epochs: takes an integer of at least 1, not '0'"),
        ([str(bags / "stage0"), "--members", "0"], "argument --members: takes an integer of at least 1, not '0'"),
    ]
    for args, message in cases:
        assert main(["train", *args, "--out", str(tmp_path / "m.pt")]) == 2, args
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    assert not (tmp_path / "m.pt").exists()
