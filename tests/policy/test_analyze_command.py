"""`cassl analyze` and `cassl curriculum` on bags of synthetic trials: the same numbers as the learner's API."""
import json
import math
import shutil

import numpy as np
import pytest
import yaml
from policy_helpers import trial_message

from cassl.bag.recover import recover_bag
from cassl.bag.trials import write_trials
from cassl.cli import main
from cassl.experiment.algorithm import SURROGATE_N
from cassl.experiment.profile import PROFILE_DIR
from cassl_learner.curriculum import rank
from cassl_learner.design import sobol_design
from cassl_learner.sensitivity import analyze, surrogate_indices
from cassl_learner.surrogates import fit_surrogate

N = 16  # base samples: 224 design rows
PLAN_FAILED = {3, 40}  # design rows whose trial is not labelled: base samples 0 and 2 drop
OUTCOME_PLAN_FAILED = 5


def success_probability(values: np.ndarray) -> float:
    """Synthetic grasps: height drives success most, theta some, the rest not at all."""
    return 0.05 + 0.55 * (values[3] > 0.5) + 0.3 * (abs(values[0]) < math.pi / 2)


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """Two overlapping bags of a sensitivity batch (plus curriculum and evaluation trials) and its outcomes."""
    folder = tmp_path_factory.mktemp("analyze")
    design = sobol_design(N, seed=1)
    rng = np.random.default_rng(7)
    trials, outcomes = [], np.full(len(design), np.nan)
    for row, values in enumerate(design.values):
        success = bool(rng.random() < success_probability(values))
        outcome = OUTCOME_PLAN_FAILED if row in PLAN_FAILED else None
        success = success and outcome is None
        trials.append(trial_message("s1", row, values, success, outcome, design_row=row))
        if outcome is None:
            outcomes[row] = float(success)
    later = [trial_message("s1", 1000 + i, design.values[i], i % 2 == 0, phase=1, stage=1) for i in range(20)]
    later.append(trial_message("s1", 2000, design.values[0], True, phase=3))
    write_trials(folder / "a", trials[:150])
    write_trials(folder / "b", trials[100:] + later)
    return folder, design, outcomes


def test_analyze_equals_the_learner_on_the_same_data(batch, tmp_path, capsys):
    folder, design, outcomes = batch
    out = tmp_path / "indices.json"
    assert main(["analyze", str(folder / "a"), str(folder / "b"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    expected = analyze(design, outcomes, seed=0)
    report = json.loads(out.read_text())
    assert report["source"] == "trials" and report["design_n"] == N and report["trials"] == len(design)
    assert report["labelled"] == len(design) - len(PLAN_FAILED) and expected.dropped == (0, 2)
    assert {k: report[k] for k in expected.to_dict()} == expected.to_dict()
    curriculum = rank(expected)
    assert report["curriculum"]["order"] == list(curriculum.order)
    assert [s["E"] for s in report["curriculum"]["steps"]] == [s.energy for s in curriculum.steps]
    assert curriculum.describe() in printed
    assert f"{'height':10s} {expected.s1[3]:7.3f} ± {expected.s1_conf[3]:5.3f}" in printed
    assert "dropped [0, 2]" in printed

    assert main(["curriculum", "--indices", str(out)]) == 0
    assert curriculum.describe() in capsys.readouterr().out


def test_surrogate_option_ranks_by_the_surrogate(batch, tmp_path, capsys):
    folder, design, outcomes = batch
    out = tmp_path / "surrogate.json"
    assert main(["analyze", str(folder / "a"), str(folder / "b"), "--surrogate", "--surrogate-n", "64",
                 "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["source"] == "surrogate" and len(report["comparison"]) == 6
    assert report["trial_indices"] == analyze(design, outcomes, seed=0).to_dict()
    assert report["ST"]["height"] > max(report["ST"][c] for c in ("alpha", "beta", "mode", "force"))
    assert "surrogate" in capsys.readouterr().out


@pytest.mark.filterwarnings("ignore:The balance properties of Sobol' points")
def test_design_size_and_bootstrap_seed_options(batch, tmp_path):
    folder, design, outcomes = batch
    out = tmp_path / "bigger.json"
    assert main(["analyze", str(folder / "a"), str(folder / "b"), "--design-n", "17", "--seed", "3",
                 "--out", str(out)]) == 0
    bigger = sobol_design(17, seed=1)  # one more base sample, never run: its rows are NaN and it drops
    y = np.concatenate([outcomes, np.full(len(bigger) - len(design), np.nan)])
    expected = analyze(bigger, y, seed=3)
    assert expected.dropped == (0, 2, 16)
    assert {k: v for k, v in json.loads(out.read_text()).items() if k in expected.to_dict()} == expected.to_dict()


def bad_bags(tmp_path):
    """(bag, expected message) for inputs that analyze must refuse."""
    unclosed = tmp_path / "unclosed"
    write_trials(unclosed, [trial_message("s", i, [0, 0, 0, 0.5, 1, 30], i % 2 == 0, design_row=i)
                            for i in range(28)], close=False)
    corrupt = tmp_path / "corrupt"
    write_trials(corrupt, [trial_message("s", 0, [0, 0, 0, 0.5, 1, 30], True, design_row=0)])
    next(corrupt.glob("*.mcap")).write_bytes(b"\x00 not an mcap file")
    later = tmp_path / "later"
    write_trials(later, [trial_message("s", i, [0, 0, 0, 0.5, 1, 30], i % 2 == 0, phase=1, stage=1)
                         for i in range(5)])
    lucky = tmp_path / "lucky"
    write_trials(lucky, [trial_message("s", i, [0, 0, 0, 0.5, 1, 30], True, design_row=i) for i in range(28)])
    return [
        (tmp_path / "missing", "no such bag"),
        (unclosed, f"{unclosed} was not closed (its recorder was killed): run `cassl bag recover {unclosed}`"),
        (corrupt, f"cannot read {corrupt}"),
        (later, "no sensitivity trials (GraspTrial.PHASE_SENSITIVITY with a design row) in the bags"),
        (lucky, "all 28 labelled trials succeeded: the outcomes have no variance"),
    ]


def test_bad_input_is_one_line_and_exit_code_2(tmp_path, capsys):
    for bag, message in bad_bags(tmp_path):
        assert main(["analyze", str(bag)]) == 2, bag
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and err.count("\n") == 1, err


def test_a_recovered_bag_analyses(tmp_path, capsys):
    unclosed = bad_bags(tmp_path)[1][0]
    recovered, counts = recover_bag(unclosed)
    assert counts == {"/cassl/trials": 28}
    assert main(["analyze", str(recovered)]) == 0
    assert "28 sensitivity trials of session 's'" in capsys.readouterr().out


def test_several_sessions_need_a_choice(batch, tmp_path, capsys):
    folder, _, _ = batch
    other = tmp_path / "other"
    write_trials(other, [trial_message("s2", i, [0, 0, 0, 0.5, 1, 30], i % 2 == 0, design_row=i) for i in range(28)])
    assert main(["analyze", str(folder / "a"), str(other)]) == 2
    assert "sessions s1, s2: choose one with --session" in capsys.readouterr().err
    assert main(["analyze", str(folder / "a"), str(folder / "b"), str(other), "--session", "s1"]) == 0


def run_folder(tmp_path, batch, seed: int, source: str):
    """A run folder s1/ holding the batch's bags (and another session's) and the launcher's orchestrator params."""
    folder, _, _ = batch
    run = tmp_path / "s1"
    (run / "bags").mkdir(parents=True)
    for name in ("a", "b"):
        shutil.copytree(folder / name, run / "bags" / name)
    write_trials(run / "bags" / "other", [trial_message("s2", i, [0, 0, 0, 0.5, 1, 30], i % 2 == 0, design_row=i)
                                          for i in range(28)])
    profile = tmp_path / "profile.yaml"
    profile.write_text((PROFILE_DIR / "tiny.yaml").read_text().replace("seed: 0", f"seed: {seed}")
                       .replace("{sobol_n: 4, source: trials}", f"{{sobol_n: {N}, source: {source}}}"))
    (run / "params").mkdir()
    (run / "params" / "orchestrator.yaml").write_text(yaml.safe_dump(
        {"/**": {"ros__parameters": {"profile": str(profile), "run_dir": str(run), "task": "experiment"}}}))
    return run


def test_a_run_folder_gives_the_runs_settings(batch, tmp_path, capsys):
    """As Algorithm 1 ranks the batch: the profile's seed and source, SURROGATE_N base samples, the run's session."""
    _, design, outcomes = batch
    run = run_folder(tmp_path, batch, seed=1, source="surrogate")
    out = tmp_path / "run.json"
    assert main(["analyze", *(str(run / "bags" / n) for n in ("a", "b", "other")), "--out", str(out)]) == 0
    assert (f"settings of run {run} (profile tiny): seed 1, design-n {N}, source surrogate, session s1"
            in capsys.readouterr().out)
    trials = analyze(design, outcomes, seed=1)
    surrogate = surrogate_indices(fit_surrogate(design.values, outcomes), SURROGATE_N, 1)
    report = json.loads(out.read_text())
    assert report["source"] == "surrogate" and report["seed"] == 1 and report["session"] == "s1"
    assert {k: report[k] for k in surrogate.to_dict()} == surrogate.to_dict()
    assert report["trial_indices"] == trials.to_dict()
    assert report["curriculum"]["order"] == list(rank(surrogate).order)


def test_a_moved_run_folder_keeps_the_session_of_its_identity(batch, tmp_path, capsys):
    """Resumed after a move, the launcher's params name the new folder; run.json still names the session."""
    run = run_folder(tmp_path, batch, seed=1, source="trials")
    (run / "run.json").write_text(json.dumps({"session": "s1", "profile": "tiny", "task": "experiment",
                                              "plan": "0" * 16, "trials": 112}))
    moved = run.rename(tmp_path / "moved")
    params = moved / "params" / "orchestrator.yaml"
    params.write_text(params.read_text().replace(str(run), str(moved)))
    assert main(["analyze", str(moved / "bags" / "a"), str(moved / "bags" / "b"), str(moved / "bags" / "other"),
                 "--out", str(tmp_path / "out.json")]) == 0
    assert f"settings of run {moved} (profile tiny): seed 1, design-n {N}, source trials, session s1" in \
        capsys.readouterr().out


def test_options_override_the_runs_settings(batch, tmp_path, capsys):
    _, design, outcomes = batch
    run = run_folder(tmp_path, batch, seed=1, source="surrogate")
    out = tmp_path / "trials.json"
    assert main(["analyze", str(run / "bags" / "a"), str(run / "bags" / "b"), "--source", "trials", "--seed", "0",
                 "--out", str(out)]) == 0
    assert f"settings of run {run} (profile tiny): design-n {N}, session s1\n" in capsys.readouterr().out
    report = json.loads(out.read_text())
    assert report["source"] == "trials" and "trial_indices" not in report
    expected = analyze(design, outcomes, seed=0).to_dict()
    assert {k: report[k] for k in expected} == expected


def test_bad_run_params_are_one_line(batch, tmp_path, capsys):
    run = run_folder(tmp_path, batch, seed=1, source="trials")
    params = run / "params" / "orchestrator.yaml"
    params.write_text("/**: {ros__parameters: {profile: nowhere}}\n")
    assert main(["analyze", str(run / "bags" / "a")]) == 2
    assert capsys.readouterr().err.startswith(f"error: {params}: no profile nowhere (known: ")
    params.write_text("just words\n")
    assert main(["analyze", str(run / "bags" / "a")]) == 2
    assert capsys.readouterr().err == f"error: {params}: not the orchestrator's parameters with its profile\n"
