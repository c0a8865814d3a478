"""Bad input on the command line ends in one line on stderr and exit code 2, never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from cassl.cli import main


@pytest.mark.parametrize("args, says", [
    (["bag", "info", "{d}/notabag"], "is not a rosbag2 bag"),
    (["bag", "info", "{d}/missing"], "no such bag"),
    (["bag", "diff", "{d}/notabag", "{d}/notabag"], "is neither a bag nor a folder of bags"),
    (["replay", "{d}/notabag"], "is not a rosbag2 bag"),
    (["analyze", "{d}/notabag"], "is not a rosbag2 bag"),
    (["report", "{d}/notabag"], "no such folder"),
    (["run", "--profile", "smoke", "--run-dir", "/sys/cassl-run"], "/sys/cassl-run: Operation not permitted"),
    (["demo", "--run-dir", "/sys/cassl-demo"], "/sys/cassl-demo: Operation not permitted"),
])
def test_a_folder_that_is_no_bag_or_run_or_cannot_be_made_is_one_line_and_exit_2(tmp_path, capsys, args, says):
    (tmp_path / "notabag").mkdir()
    assert main([a.format(d=tmp_path) for a in args]) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.startswith("cassl ")


DEMO_GRAPH = Path(__file__).resolve().parents[2] / "config" / "graphs" / "demo.yaml"
TRAIN = ["train", "{d}/bag", "--out", "{d}/model.pt"]


@pytest.mark.parametrize("args, says", [
    ([*TRAIN, "--stage", "99"], "cassl train: error: argument --stage: takes a stage 0..6 (0: the batch), not '99'"),
    ([*TRAIN, "--input-size", "0"],
     "cassl train: error: argument --input-size: takes a patch size in px, at least 32, not '0'"),
    ([*TRAIN, "--epochs", "0"], "cassl train: error: argument --epochs: takes an integer of at least 1, not '0'"),
    ([*TRAIN, "--lr", "0"], "cassl train: error: argument --lr: takes a number above 0, not '0'"),
    ([*TRAIN, "--device", "toaster"],
     "cassl train: error: argument --device: takes a torch device (cpu, cuda, cuda:N), not 'toaster'"),
    (["certs", "{d}/certs", "--hosts", "robot,learner", "--days", "0"],
     "cassl certs: error: argument --days: takes a number of days, at least 1, not '0'"),
    (["launch", str(DEMO_GRAPH), "--run-dir", "{d}/run", "--domain-id", "999"],
     "cassl launch: error: argument --domain-id: takes a ROS domain id 0..232, not '999'"),
    (["collect", "--run-dir", "{d}/run", "--domain-id", "999"],
     "cassl collect: error: argument --domain-id: takes a ROS domain id 0..232, not '999'"),
    (["run", "--run-dir", "{d}/run", "--domain-id", "-1"],
     "cassl run: error: argument --domain-id: takes a ROS domain id 0..232, not '-1'"),
    (["study", "--run-dir", "{d}/run", "--domain-id", "233"],
     "cassl study: error: argument --domain-id: takes a ROS domain id 0..232, not '233'"),
    (["evaluate", "{d}/model.pt", "--run-dir", "{d}/run", "--domain-id", "x"],
     "cassl evaluate: error: argument --domain-id: takes a ROS domain id 0..232, not 'x'"),
    (["demo", "--run-dir", "{d}/run", "--domain-id", "999"],
     "cassl demo: error: argument --domain-id: takes a ROS domain id 0..232, not '999'"),
    (["watch", "--domain-id", "999"],
     "cassl watch: error: argument --domain-id: takes a ROS domain id 0..232, not '999'"),
    (["watch", "--count", "-1"],
     "cassl watch: error: argument --count: takes a number of trials, 0 (no limit) or more, not '-1'"),
])
def test_a_bad_number_is_one_line_naming_it_and_what_is_allowed_exit_2_and_nothing_made(tmp_path, capsys, args, says):
    assert main([a.format(d=tmp_path) for a in args]) == 2
    err = capsys.readouterr().err
    assert err.startswith(says + " (`") and err.count("\n") == 1 and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []  # no certificate, run or log folder: checked before anything is made


def test_cuda_where_there_is_none_is_one_line_exit_2(tmp_path, capsys):
    import torch

    if torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    assert main(["train", f"{tmp_path}/bag", "--out", f"{tmp_path}/model.pt", "--device", "cuda"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cassl train: error: argument --device: 'cuda': CUDA is not available on this machine")
    assert err.count("\n") == 1 and list(tmp_path.iterdir()) == []


def test_a_bad_ros_domain_id_in_the_environment_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "999")
    assert main(["launch", str(DEMO_GRAPH), "--run-dir", f"{tmp_path}/run"]) == 2
    assert capsys.readouterr().err == "error: $ROS_DOMAIN_ID must be a ROS domain id 0..232, not '999'\n"
    assert list(tmp_path.iterdir()) == []


def test_a_good_domain_id_and_days_pass():
    from cassl.cli import domain_id, env_domain_id, integer

    assert [domain_id(t) for t in ("0", "101", "232")] == [0, 101, 232]
    assert integer(1)("365") == 365
    assert env_domain_id() in range(233)
