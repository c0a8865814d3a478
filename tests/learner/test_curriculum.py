"""Eqn. 2 ranking against values computed by hand."""
import json
from pathlib import Path

import numpy as np
import pytest

from cassl_learner.controls import NAMES
from cassl_learner.curriculum import energy, fixed_order, rank
from cassl_learner.curriculum_cli import main
from cassl_learner.sensitivity import Indices, NonFiniteIndexError

TABLE2 = Path(__file__).resolve().parents[2] / "config" / "table2_indices.json"


def made_up() -> Indices:
    """ST - S1: theta .2, alpha .2, beta .4, height .1, mode .5, force .3; |S2| theta-alpha .5, every
    other pair .02 (signs mixed: Eqn. 2 takes |S2|)."""
    s1 = np.full(6, 0.1)
    st = np.array([0.3, 0.3, 0.5, 0.2, 0.6, 0.4])
    s2 = np.full((6, 6), 0.02)
    s2[::2, 1::2] = -0.02
    s2 = np.triu(s2, 1) + np.triu(s2, 1).T
    s2[0, 1] = s2[1, 0] = 0.5
    return Indices(s1, st, s2)


def test_hand_computed_steps():
    # step 1, all six remain: {height} .1 + 5*.02 = .20 beats {force} .3 + .1 = .40, {theta, alpha} .4 + 8*.02 = .56
    # step 2 {theta, alpha, beta, mode, force}: {force} .3 + 4*.02 = .38
    # step 3 {theta, alpha, beta, mode}: {beta} .4 + 3*.02 = .46 beats {theta, alpha} .4 + 4*.02 = .48
    # step 4 {theta, alpha, mode}: {theta, alpha} .4 + 2*.02 = .44 beats {theta} .2 + .5 + .02 = .72, {mode} .54
    # step 5 {mode}: .5
    c = rank(made_up())
    assert c.order == ("height", "force", "beta", "theta", "alpha", "mode")
    assert [s.chosen for s in c.steps] == [("height",), ("force",), ("beta",), ("theta", "alpha"), ("mode",)]
    np.testing.assert_allclose([s.energy for s in c.steps], [0.20, 0.38, 0.46, 0.44, 0.50])
    assert c.steps[3].remaining == ("theta", "alpha", "mode")
    assert energy(made_up(), (0,), (0, 1, 4)) == pytest.approx(0.72)


def test_ties_go_to_the_smaller_subset_then_table_one_order():
    zero = Indices(np.zeros(6), np.zeros(6), np.zeros((6, 6)))
    c = rank(zero)
    assert c.order == NAMES
    assert all(len(s.chosen) == 1 and s.energy == 0 for s in c.steps)


def test_table_two():
    c = rank(Indices.from_dict(json.loads(TABLE2.read_text())))
    # step 1 by hand: height (0.788 - 0.124) + |0.0956| + |0.0385| + |-0.236| + |-0.0519| + |-0.260| = 1.3460
    assert c.steps[0].chosen == ("height",)
    assert c.steps[0].energy == pytest.approx(1.3460)
    # the paper prints h, theta, f, M, alpha, beta
    assert c.order == ("height", "mode", "theta", "alpha", "force", "beta")


def test_fixed_order():
    assert fixed_order(["mode", "alpha", "theta", "beta", "force", "height"]).order[0] == "mode"
    with pytest.raises(ValueError, match="exactly once"):
        fixed_order(["mode", "alpha", "theta", "beta", "force", "force"])
    with pytest.raises(ValueError, match="unknown control 'grip'"):
        fixed_order(["grip"])


def test_cli_prints_steps(capsys):
    assert main(["--indices", str(TABLE2)]) == 0
    out = capsys.readouterr().out
    assert "step 1: remaining [theta, alpha, beta, height, mode, force] -> chose [height] E = 1.3460" in out
    assert out.strip().endswith("order: [height, mode, theta, alpha, force, beta]")
    assert main(["--indices", str(TABLE2), "--order", "beta,force,alpha,height,mode,theta"]) == 0
    assert "order: [beta, force, alpha, height, mode, theta]" in capsys.readouterr().out


@pytest.mark.parametrize("content, message", [
    ("{not json", "is not valid JSON"),
    ('{"S1": {}, "ST": {}, "S2": {}}', "S1 lacks theta"),
    ("[1, 2]", "must be a JSON object"),
    (None, "cannot read"),
])
def test_cli_errors(tmp_path, capsys, content, message):
    path = tmp_path / "indices.json"
    if content is not None:
        path.write_text(content)
    assert main(["--indices", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_cli_missing_pair_and_bad_order(tmp_path, capsys):
    data = json.loads(TABLE2.read_text())
    del data["S2"]["theta"]
    path = tmp_path / "indices.json"
    path.write_text(json.dumps(data))
    assert main(["--indices", str(path)]) == 2
    assert "S2 lacks pairs theta-height" in capsys.readouterr().err
    assert main(["--indices", str(TABLE2), "--order", "theta,alpha"]) == 2
    assert "exactly once" in capsys.readouterr().err


@pytest.mark.parametrize("key, where, value", [
    ("s1", (3,), np.nan), ("st", (0,), np.inf), ("s2", (0, 4), np.nan), ("s2", (2, 5), -np.inf),
])
def test_rank_refuses_non_finite_indices(key, where, value):
    ix = made_up()
    getattr(ix, key)[where] = value
    if key == "s2":
        ix.s2[where[::-1]] = value
    label = f"{key.upper()} {'-'.join(NAMES[i] for i in where)} = {value}"  # e.g. S2 theta-mode = nan
    with pytest.raises(NonFiniteIndexError, match=f"non-finite sensitivity indices: {label}$"):
        rank(ix)


@pytest.mark.parametrize("index, control, value, message", [
    ("S1", "height", "NaN", "S1 height = nan"),
    ("ST", "mode", "-Infinity", "ST mode = -inf"),
    ("S2", ("alpha", "theta"), "NaN", "S2 theta-alpha = nan"),  # pairs as Table II prints them
    ("S2", ("force", "beta"), "Infinity", "S2 beta-force = inf"),
])
def test_cli_refuses_non_finite_indices(tmp_path, capsys, index, control, value, message):
    data = json.loads(TABLE2.read_text())
    if index == "S2":
        data["S2"][control[0]][control[1]] = "VALUE"
    else:
        data[index][control] = "VALUE"
    path = tmp_path / "indices.json"
    path.write_text(json.dumps(data).replace('"VALUE"', value))
    assert main(["--indices", str(path)]) == 2
    err = capsys.readouterr().err
    assert err == f"cassl curriculum: {path}: non-finite sensitivity indices: {message}\n"
    with pytest.raises(NonFiniteIndexError, match=message):
        Indices.from_dict(json.loads(path.read_text()))


def test_a_runs_indices_json_ranks_to_the_runs_curriculum(capsys):
    """`cassl curriculum` reads the indices.json a run writes (one entry per source), not only `analyze --out`'s."""
    run = Path(__file__).resolve().parents[2] / "bags" / "tiny_run"
    assert main(["--indices", str(run / "indices.json")]) == 0
    order = json.loads((run / "curriculum.json").read_text())["order"]
    assert capsys.readouterr().out.rstrip().endswith(f"order: [{', '.join(order)}]")
    assert main(["--indices", str(run / "indices.json"), "--source", "surrogate"]) == 2
    assert "no surrogate indices in the file" in capsys.readouterr().err
