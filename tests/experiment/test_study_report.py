"""`cassl report` on a tiny study (run with the synthetic executor): the whole report, every figure it quotes
computed from the results, and the same numbers from the compact copy that docs/results/ keeps."""

import contextlib
import io
import json

import numpy as np
import pytest
from synthetic_executor import SyntheticExecutor

from cassl.cli import main
from cassl.experiment.profile import load_profile
from cassl.experiment.study import Study
from cassl.report.stats import mcnemar_exact
from cassl.report.writer import write_report

SPLITS = {"train": [f"t{i}" for i in range(6)], "A": [f"t{i}" for i in range(3)], "B": ["b0", "b1", "b2", "b3"]}
METHODS = ("cassl", "random_exploration", "staged")


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    """The tiny study's folder, its report written once (what write_report printed beside it)."""
    folder = tmp_path_factory.mktemp("study")
    (folder / "study.json").write_text(json.dumps({"command": "cassl study --profile tiny", "profile": "tiny",
                                                   "methods": list(METHODS), "seeds": [0, 1], "commit": "test"}))
    Study(load_profile("tiny"), METHODS, (0, 1), folder, SyntheticExecutor(), {}, lambda *a: None,
          lambda: SPLITS).run()
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        write_report(folder)
    return folder, printed.getvalue()


@pytest.fixture
def study_dir(reported):
    return reported[0]


def test_the_report_quotes_numbers_computed_from_the_outcomes(reported):
    study_dir, printed = reported
    out = study_dir / "report"
    text = (out / "report.md").read_text()
    for name in ("methods.png", "stages.png", "learning_curves.png", "s2_seed_0.png", "s2_seed_1.png"):
        assert (out / name).stat().st_size > 1000
    summary = json.loads((out / "study_summary.json").read_text())
    r0 = json.loads((study_dir / "seed_0" / "results.json").read_text())
    staged = np.array(r0["methods"]["staged"]["models"]["M2"]["sets"]["C"]["success"])
    cassl = np.array(r0["methods"]["cassl"]["models"]["M6"]["sets"]["C"]["success"])
    row = summary["replicates"][0]["models"]["staged"]
    assert row["novel"]["successes"] == staged.sum() and row["novel"]["trials"] == len(staged) == 4
    vs = row["vs_cassl"]["novel"]
    assert vs["difference"] == pytest.approx((staged - cassl).mean())
    assert vs["mcnemar_p"] == pytest.approx(mcnemar_exact(int((staged > cassl).sum()), int((staged < cassl).sum())))
    both = [json.loads((study_dir / f"seed_{s}" / "results.json").read_text()) for s in (0, 1)]
    pooled = [np.array(r["methods"]["staged"]["models"]["M2"]["sets"]["C"]["success"]) -
              np.array(r["methods"]["cassl"]["models"]["M6"]["sets"]["C"]["success"]) for r in both]
    assert summary["aggregate"]["staged"]["vs_cassl"]["difference"] == pytest.approx(np.concatenate(pooled).mean())
    assert summary["aggregate"]["staged"]["vs_cassl"]["pairs"] == 8
    assert f"{100 * row['novel']['rate']:.1f}%" in text and "Table III analogue" in text and "Fig. 6" in text
    assert "Ranking stability" in text and "paper's 4 trials a cell" in text
    assert "study tiny: 2 replicate(s)" in printed
    assert "s: read 2 replicate(s) of study tiny; pairing" in printed and "s: figures" in printed  # progress
    assert "The centre constant (M0's most frequent greedy control vector held constant" in text  # no baselines ran
    assert "was not measured in this study" in text


def test_the_committed_compact_results_give_the_same_report(study_dir, tmp_path):
    compact = tmp_path / "compact"
    assert main(["report", str(study_dir), "--compact", str(compact)]) == 0
    kept = sorted(str(p.relative_to(compact)) for p in compact.rglob("*") if p.is_file() and p.parent.name != "report")
    assert kept == ["placements.json", "seed_0/results.json", "seed_1/results.json", "study.json"]
    assert (json.loads((compact / "report" / "study_summary.json").read_text()) ==
            json.loads((study_dir / "report" / "study_summary.json").read_text()))
    assert (compact / "report" / "report.md").read_text() == (study_dir / "report" / "report.md").read_text()


def _one_replicate(study_dir, seed: int, folder, commit: str):
    """A copy of the study folder holding only replicate `seed`, as if run alone at `commit`."""
    import shutil

    folder.mkdir()
    shutil.copyfile(study_dir / "placements.json", folder / "placements.json")
    shutil.copytree(study_dir / f"seed_{seed}", folder / f"seed_{seed}", ignore=shutil.ignore_patterns("*.pt"))
    (folder / "study.json").write_text(json.dumps({"command": f"cassl study --profile tiny --seeds {seed}",
                                                   "profile": "tiny", "methods": list(METHODS), "seeds": [seed],
                                                   "commit": commit}))
    return folder


def test_replicates_run_apart_merge_into_one_report(study_dir, tmp_path):
    """`--compact DIR` onto DIR holding another run's replicates of the same study: one report over both
    seeds, with the same numbers as the study run at once, and each seed's command and commit."""
    first, second = (_one_replicate(study_dir, s, tmp_path / f"run{s}", f"c{s}") for s in (0, 1))
    compact = tmp_path / "compact"
    assert main(["report", str(first), "--compact", str(compact)]) == 0
    assert main(["report", str(second), "--compact", str(compact)]) == 0
    merged = json.loads((compact / "study.json").read_text())
    assert merged["seeds"] == [0, 1] and merged["replicates"]["1"]["commit"] == "c1"
    together = json.loads((study_dir / "report" / "study_summary.json").read_text())
    apart = json.loads((compact / "report" / "study_summary.json").read_text())
    assert apart["aggregate"] == together["aggregate"] and apart["seeds"] == [0, 1]
    text = (compact / "report" / "report.md").read_text()
    assert "seed 0 by `cassl study --profile tiny --seeds 0` at commit `c0`" in text


def test_replicates_of_another_study_are_not_merged(study_dir, tmp_path, capsys):
    compact = tmp_path / "compact"
    assert main(["report", str(_one_replicate(study_dir, 0, tmp_path / "a", "c0")), "--compact", str(compact)]) == 0
    other = _one_replicate(study_dir, 1, tmp_path / "b", "c1")
    (other / "study.json").write_text(json.dumps({"command": "x", "profile": "tiny", "methods": ["cassl"],
                                                  "seeds": [1], "commit": "c1"}))
    assert main(["report", str(other), "--compact", str(compact)]) != 0
    assert "holds a study with methods" in capsys.readouterr().err
    moved = _one_replicate(study_dir, 1, tmp_path / "c", "c1")
    (moved / "placements.json").write_text("{}")
    assert main(["report", str(moved), "--compact", str(compact)]) != 0
    assert "evaluated on other placements" in capsys.readouterr().err
    assert json.loads((compact / "study.json").read_text())["seeds"] == [0]  # nothing changed


def test_the_report_shows_the_baselines_the_training_seeds_and_image_dependence(tmp_path):
    import dataclasses

    profile = load_profile("tiny")
    profile = dataclasses.replace(profile, study=dataclasses.replace(profile.study, training_seeds=2,
                                                                     blind_baselines=True))
    (tmp_path / "study.json").write_text(json.dumps({"command": "cassl study", "profile": "tiny",
                                                     "methods": ["random_exploration"], "seeds": [0],
                                                     "commit": "test"}))
    Study(profile, ("random_exploration",), (0,), tmp_path, SyntheticExecutor(), {}, lambda *a: None,
          lambda: SPLITS).run()
    with contextlib.redirect_stdout(io.StringIO()):
        write_report(tmp_path)
    summary = json.loads((tmp_path / "report" / "study_summary.json").read_text())
    text = (tmp_path / "report" / "report.md").read_text()
    r = json.loads((tmp_path / "seed_0" / "results.json").read_text())
    novel = summary["novel_sets"]

    def novel_outcomes(model):
        return np.concatenate([np.array(model["sets"][k]["success"]) for k in novel])

    m0, t1, blind = novel_outcomes(r["M0"]), novel_outcomes(r["baselines"]["M0_t1"]), novel_outcomes(
        r["baselines"]["blind"])
    b = summary["replicates"][0]["baselines"]
    assert b["models"]["blind"]["vs_M0"]["difference"] == pytest.approx((blind - m0).mean())
    assert b["training_seeds"]["models"] == ["M0", "M0_t1"]
    assert b["training_seeds"]["range"] == pytest.approx(abs(m0.mean() - t1.mean()), abs=1e-4)
    assert b["training_seeds"]["disagreement"] == [pytest.approx((m0 != t1).mean(), abs=1e-4)]
    dependence = summary["replicates"][0]["image_dependence"]
    assert set(dependence) == {"M0", "M0_t1", "blind", "modal", "centre", "random_exploration"}
    assert all(u["bins_used"] == 1 and u["modal_fraction"] == 1.0 for u in dependence["modal"]["bin_usage"].values())
    assert set(summary["aggregate_baselines"]) == {"M0_t1", "blind", "modal", "centre"}
    assert "centre (the centre constant: M0's most frequent greedy control vector at the box's centre)" in text
    assert "was not measured" not in text
    for heading in ("## Baselines against M0, all replicates", "### Baselines and training seeds, seed 0",
                    "### Image dependence, seed 0", "M0_t1: M0 retrained with training seed 1000"):
        assert heading in text
