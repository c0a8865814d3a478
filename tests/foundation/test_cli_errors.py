"""Bad input on the command line ends in one line on stderr and exit code 2, never a traceback."""

from __future__ import annotations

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
