"""`cassl report` on a synthetic run folder: the tables, report.json and figures hold what the run holds."""
import json
import shutil

import matplotlib.image
import numpy as np
import pytest

from cassl.bag.trials import write_trials
from cassl.cli import main
from cassl_learner.controls import NAMES
from cassl_learner.sensitivity import Indices

SESSION = "synth"
ORDER = ["height", "theta", "force", "alpha", "beta", "mode"]
BATCH = 28  # sensitivity trials: every 4th a success, the others missed, collision, unreachable in turn
STAGE_TRIALS = 10  # per curriculum stage k: k + 2 successes, the rest slipped
TIMES = {"perception": 0.5, "policy": 0.1, "planning": 0.2, "execution": 1.2, "total": 2.0}
EVALUATION = {"M0": {"A": {"trials": 6, "successes": 1}, "C": {"trials": 8, "successes": 2}},
              "M6": {"A": {"trials": 6, "successes": 3}, "C": {"trials": 8, "successes": 6}}}
FIGURES = ("learning_curve.png", "outcomes.png", "sensitivity.png", "evaluation.png")
S1 = np.array([0.05, 0.02, 0.01, 0.4, 0.03, 0.2])
ST = np.array([0.2, 0.05, 0.04, 0.6, 0.1, 0.3])


def grasp_trial(trial_id: int, phase: int, stage: int, outcome: int, dimension: str = ""):
    """A GraspTrial (rclpy) with mid-range controls, a small crop and the TIMES; its robot time is 3 s per
    trial id (write_trials records it 1 ms per id: the report's wall clock must use the latter)."""
    from cassl_base.image_conversion import to_image_msg
    from cassl_msgs.msg import GraspControls, GraspTrial

    trial = GraspTrial(session=SESSION, trial_id=trial_id, phase=phase, stage=stage, dimension=dimension,
                       design_row=trial_id if phase == GraspTrial.PHASE_SENSITIVITY else -1,
                       object_id=f"obj{trial_id % 3}", success=outcome == GraspTrial.OUTCOME_SUCCESS, outcome=outcome,
                       **{f"{step}_time": seconds for step, seconds in TIMES.items()})
    trial.header.stamp.sec = 3 * trial_id
    trial.object_crop = to_image_msg(np.full((8, 8, 3), 120, dtype=np.uint8), "rgb8")
    for roi in (trial.crop_roi, trial.detection.bbox):
        roi.x_offset, roi.y_offset, roi.width, roi.height = 10, 10, 8, 8
    trial.controls = GraspControls(theta=0.0, alpha=0.0, beta=0.0, height=0.5, mode=1, force=30.0,
                                   bins=[GraspControls.BIN_NONE] * 6)
    return trial


def run_trials() -> list:
    """The batch, six curriculum stages and evaluation trials of M0 and M6, in trial id order."""
    from cassl_msgs.msg import GraspTrial as T

    failures = [T.OUTCOME_MISSED, T.OUTCOME_COLLISION, T.OUTCOME_UNREACHABLE]
    trials = [grasp_trial(i, T.PHASE_SENSITIVITY, 0, T.OUTCOME_SUCCESS if i % 4 == 0 else failures[i % 4 - 1])
              for i in range(BATCH)]
    for k, control in enumerate(ORDER, 1):
        trials += [grasp_trial(BATCH + (k - 1) * STAGE_TRIALS + i, T.PHASE_CURRICULUM, k,
                               T.OUTCOME_SUCCESS if i < k + 2 else T.OUTCOME_SLIPPED, control)
                   for i in range(STAGE_TRIALS)]
    for j, stage in enumerate((0, 6)):
        trials += [grasp_trial(BATCH + 6 * STAGE_TRIALS + 4 * j + i, T.PHASE_EVALUATION, stage,
                               T.OUTCOME_SUCCESS if i < 2 else T.OUTCOME_PLAN_FAILED) for i in range(4)]
    return trials


def indices_json() -> dict:
    s2 = np.full((6, 6), 0.01)
    np.fill_diagonal(s2, np.nan)
    indices = Indices(S1, ST, s2, S1 / 4, ST / 4, s2 / 2, n=2, dropped=())
    return {"source": "trials", "design_rows": BATCH, "labelled": BATCH, "success_rate": 0.25,
            "trials": indices.to_dict()}


def curriculum_json() -> dict:
    steps = [{"remaining": [n for n in NAMES if n not in ORDER[:k]], "chosen": [c], "E": 0.1 * k}
             for k, c in enumerate(ORDER)]
    return {"order": ORDER, "fixed": False, "steps": steps}


def evaluation_json() -> dict:
    return {m: {s: {**e, "success_rate": e["successes"] / e["trials"]} for s, e in sets.items()}
            for m, sets in EVALUATION.items()}


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    """A finished run: two overlapping closed bags, an unclosed one, the JSON results and the orchestrator's params."""
    run = tmp_path_factory.mktemp("runs") / SESSION
    trials = run_trials()
    write_trials(run / "bags" / "run", trials[:50])
    write_trials(run / "bags" / "run_1", trials[40:])
    write_trials(run / "bags" / "run_2", [grasp_trial(999, 1, 6, 0, "mode")], close=False)
    for name, data in (("indices", indices_json()), ("curriculum", curriculum_json()),
                       ("evaluation", evaluation_json())):
        (run / f"{name}.json").write_text(json.dumps(data))
    (run / "params").mkdir()
    (run / "params" / "orchestrator.yaml").write_text(
        f"/**:\n  ros__parameters:\n    profile: quick\n    run_dir: {run}\n")
    return run


@pytest.fixture
def copy_of(full_run, tmp_path):
    """copy_of(*names): a copy of the full run without the named files or folders."""
    def copy(*without: str):
        run = tmp_path / SESSION
        shutil.copytree(full_run, run)
        for name in without:
            path = run / name
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        return run
    return copy


def check_png(path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 1000
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and min(image.shape[:2]) > 200


def test_report_of_a_full_run(copy_of, capsys):
    run = copy_of()
    assert main(["report", str(run)]) == 0
    out = run / "report"
    printed = capsys.readouterr()
    assert f"wrote {out / 'report.md'}" in printed.out and f"wrote {out / 'evaluation.png'}" in printed.out
    assert f"{BATCH + 6 * STAGE_TRIALS + 8} trials of session synth (profile quick)" in printed.out
    assert "run_2 was not closed" in printed.err  # its trial 999 is left out
    for name in FIGURES:
        check_png(out / name)

    report = json.loads((out / "report.json").read_text())
    assert report["profile"] == "quick" and report["sessions"] == [SESSION] and report["bags"] == ["run", "run_1"]
    assert report["trials"] == BATCH + 6 * STAGE_TRIALS + 8 and report["missing"] == []
    stages = report["stages"]
    assert [(r["stage"], r["dimension"], r["trials"]) for r in stages] == \
        [(0, "", BATCH)] + [(k, c, STAGE_TRIALS) for k, c in enumerate(ORDER, 1)]
    assert [r["success_rate"] for r in stages] == [0.25] + [(k + 2) / STAGE_TRIALS for k in range(1, 7)]
    assert {o: n for o, n in stages[0]["outcomes"].items() if n} == \
        {"success": 7, "missed": 7, "collision": 7, "unreachable": 7}
    phases = {p["phase"]: {o: n for o, n in p["outcomes"].items() if n} for p in report["phases"]}
    assert phases == {"sensitivity": {"success": 7, "missed": 7, "collision": 7, "unreachable": 7},
                      "curriculum": {"success": 3 + 4 + 5 + 6 + 7 + 8, "slipped": 60 - 33},
                      "evaluation": {"success": 4, "plan_failed": 4}}
    assert {(r["model"], r["set"]): (r["trials"], r["success_rate"]) for r in report["evaluation"]} == \
        {(m, s): (e["trials"], e["successes"] / e["trials"]) for m, sets in EVALUATION.items() for s, e in sets.items()}
    rows = report["sensitivity"]["indices"]["trials"]
    assert [r["S1"] for r in rows] == pytest.approx(S1) and [r["ST_conf"] for r in rows] == pytest.approx(ST / 4)
    assert report["curriculum"]["order"] == ORDER
    assert [s["chosen"] for s in report["curriculum"]["steps"]] == [[c] for c in ORDER]
    overall = report["timing"]["rows"][-1]
    assert overall["phase"] == "all" and {k: overall[k] for k in TIMES} == pytest.approx(TIMES)
    assert overall["trials_per_minute"] == pytest.approx(30.0)
    assert report["timing"]["wall_clock_minutes"] == pytest.approx(0.001 * (report["trials"] - 1) / 60)

    md = (out / "report.md").read_text()
    assert md.startswith(f"# CASSL run report: {SESSION}\n") and report["run_dir"] == SESSION  # never a path
    assert "| phase | trials | success | missed | slipped | collision | unreachable | plan_failed |" in md
    assert "| sensitivity | 28 | 7 | 7 | 0 | 7 | 7 | 0 |" in md
    assert "| 0 | quasi-random batch | 28 | 7 | 25.0% |" in md and "| 3 | force | 10 | 5 | 50.0% |" in md
    assert "28 of 28 design rows labelled, success rate 25.0%" in md
    assert "| height | 0.400 | 0.100 | 0.600 | 0.150 |" in md
    assert "| 1 | height | 0.000 | theta, alpha, beta, height, mode, force |" in md
    assert "| model | A | C |" in md and "| M6 | 50.0% (3/6) | 75.0% (6/8) |" in md
    assert "| all | 96 | 0.50 | 0.10 | 0.20 | 1.20 | 2.00 | 30.0 |" in md
    # every evaluation trial chose theta 0.0 (bin 10), height bin 2, ...: one bin per control, theta never turned
    assert [(r["model"], r["trials"], r["bin_usage"]["theta"]["modal_bin"], r["bin_usage"]["theta"]["bins_used"])
            for r in report["image_dependence"]] == [("M0", 4, 10, 1), ("M6", 4, 10, 1)]
    assert "| model | trials | theta | alpha | beta | height | mode | force | theta ~ yaw |" in md
    assert ("| M6 | 4 | 1/20, 100.0% | 1/10, 100.0% | 1/10, 100.0% | 1/5, 100.0% | 1/3, 100.0% | 1/20, 100.0% | – |"
            in md)
    for name in FIGURES:
        assert f"]({name})" in md


def test_partial_run_reports_what_it_has(copy_of, capsys):
    run = copy_of("evaluation.json", "params")
    out = run / "elsewhere"
    out.mkdir()
    (out / "evaluation.png").write_bytes(b"stale")
    assert main(["report", str(run), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"warning: {run / 'evaluation.json'} missing" in err and "no profile found" in err
    report = json.loads((out / "report.json").read_text())
    assert report["evaluation"] is None and report["missing"] == ["evaluation"] and report["profile"] is None
    assert report["curriculum"]["order"] == ORDER
    md = (out / "report.md").read_text()
    assert "*evaluation.json missing: the models have not been evaluated yet.*" in md
    assert "evaluation.png" not in md and not (out / "evaluation.png").exists()
    check_png(out / "learning_curve.png")


def test_a_report_written_elsewhere_names_the_run_folder_relative_to_itself(copy_of, tmp_path):
    run = copy_of()
    out = tmp_path / "docs" / "results" / "run"
    assert main(["report", str(run), "--out", str(out)]) == 0
    assert (out / "report.md").read_text().startswith(f"# CASSL run report: ../../../{SESSION}\n")
    assert json.loads((out / "report.json").read_text())["run_dir"] == f"../../../{SESSION}"


def test_run_with_bags_only(copy_of):
    run = copy_of("evaluation.json", "indices.json", "curriculum.json")
    assert main(["report", str(run)]) == 0
    report = json.loads((run / "report" / "report.json").read_text())
    assert report["missing"] == ["indices", "curriculum", "evaluation"]
    assert [r["dimension"] for r in report["stages"][1:]] == ORDER  # from the trials' own records
    assert sorted(p.name for p in (run / "report").glob("*.png")) == ["learning_curve.png", "outcomes.png"]


@pytest.mark.parametrize("case, message", [
    ("missing", "no such run folder"),
    ("no_bags", "bags: no such folder"),
    ("only_unclosed", "no closed bags"),
    ("corrupt_bag", "cannot read"),
    ("bad_json", "indices.json: not readable JSON"),
    ("bad_indices", "indices.json, trials: indices lack ST"),
])
def test_unusable_input_is_a_one_line_error(copy_of, tmp_path, capsys, case, message):
    run = tmp_path / "nothing" if case == "missing" else copy_of(*(["bags"] if case == "no_bags" else []))
    if case == "only_unclosed":
        for bag in ("run", "run_1"):
            shutil.rmtree(run / "bags" / bag)
    if case == "corrupt_bag":
        mcap = run / "bags" / "run" / "run.mcap"
        mcap.write_bytes(mcap.read_bytes()[:200])
    if case == "bad_json":
        (run / "indices.json").write_text("{\"source\": ")
    if case == "bad_indices":
        (run / "indices.json").write_text(json.dumps({"trials": {"S1": {}, "S2": {}}}))
    assert main(["report", str(run)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("error: ") and message in err[-1]


def test_help_describes_the_command(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["report", "--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    assert "RUN_DIR/report" in text and "report.md" in text and "--out" in text
