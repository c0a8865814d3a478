"""The sample run of bags/tiny_run: its bag reads, analyses to the run's own indices and curriculum, and trains."""
import json
from collections import Counter
from pathlib import Path

import numpy as np
import torch
from rosbags.highlevel import AnyReader

from cassl.bag.trials import load_trials
from cassl.bag.typestore import cassl_typestore
from cassl.cli import main
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.image_conversion import from_image_msg
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.network import NetworkConfig

RUN = Path(__file__).resolve().parents[2] / "bags" / "tiny_run"
BAG = RUN / "bags" / "run"


def test_the_bag_holds_every_trial_of_the_tiny_run():
    records = load_trials([BAG])
    assert {r.session for r in records} == {"tiny_run"} and len(records) == 112
    assert Counter(r.phase for r in records) == {0: 56, 1: 36, 3: 20}  # batch, 6 stages of 6, M0 and M6 on set B
    assert sorted(r.design_row for r in records if r.phase == 0) == list(range(56))
    assert all(r.crop.ndim == 3 and r.crop.size and r.bbox[2] > 0 for r in records)  # what the policy saw
    assert sum(r.success for r in records) == 33


def test_bags_recorded_before_and_after_a_message_change_read_together(tmp_path):
    """The sample bag predates GraspTrial.probabilities; a bag of today's GraspTrial beside it (a run resumed
    after an upgrade) reads too, each with its own definitions, in either order."""
    from cassl.bag.trials import write_trials
    from cassl.orchestrator.records import UNCHOSEN, blank_crop, controls_msg
    from cassl_msgs.msg import GraspTrial

    write_trials(tmp_path / "new", [GraspTrial(session="tiny_run", trial_id=500, object_id="rand_010",
                                               controls=controls_msg(UNCHOSEN), object_crop=blank_crop(),
                                               probabilities=[0.25] * 68)])
    for bags in ([BAG, tmp_path / "new"], [tmp_path / "new", BAG]):
        records = {r.trial_id: r for r in load_trials(bags)}
        assert len(records) == 113 and np.allclose(records[500].probabilities, 0.25)
        assert records[0].probabilities.size == 0


def test_records_hold_their_crops_packed_and_give_back_the_bags_pixels():
    """A run keeps every record in memory (its data D): real crops are held in under a fifth of their bytes."""
    records = load_trials([BAG])
    raw = sum(r.crop.nbytes for r in records)
    packed = sum(len(vars(r)["_crop_packed"][1]) for r in records)
    assert packed < raw / 5
    with AnyReader([BAG], default_typestore=cassl_typestore()) as reader:
        first = next(reader.messages(connections=[c for c in reader.connections if c.topic == TRIALS_TOPIC]))
        msg = reader.deserialize(first[2], first[0].msgtype)
    mine = next(r for r in records if r.trial_id == msg.trial_id)
    assert np.array_equal(mine.crop, from_image_msg(msg.object_crop))


def test_analyze_gives_the_runs_indices_and_curriculum(tmp_path, capsys):
    out = tmp_path / "indices.json"
    assert main(["analyze", str(BAG), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"settings of run {RUN} (profile tiny): seed 0, design-n 4, source trials, session tiny_run" in printed
    report, indices = json.loads(out.read_text()), json.loads((RUN / "indices.json").read_text())
    curriculum = json.loads((RUN / "curriculum.json").read_text())
    assert report["trials"] == indices["design_rows"] == 56 and report["labelled"] == indices["labelled"]
    assert report["success_rate"] == indices["success_rate"]
    assert {k: report[k] for k in indices["trials"]} == indices["trials"]
    assert report["curriculum"]["order"] == curriculum["order"] == ["beta", "force", "mode", "alpha", "height", "theta"]
    assert report["curriculum"]["steps"] == curriculum["steps"]


def test_train_one_epoch_on_the_sample(tmp_path, capsys):
    torch.set_num_threads(2)
    out = tmp_path / "m6.pt"
    assert main(["train", str(BAG), "--out", str(out), "--epochs", "1", "--input-size", "32"]) == 0
    assert "training stage 6 on 92 labelled trials of 10 objects" in capsys.readouterr().out
    assert load_checkpoint(out, expect=NetworkConfig("compact", 32)).stage == 6
