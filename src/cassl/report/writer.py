"""The report of a run folder of `cassl run` or a study folder of `cassl study` (`cassl report` is its command;
`cassl run` and the study write it when they end), and the compact copy of a study's results."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from cassl_base.errors import ConfigError


def compact_copy(study_dir: Path, out: Path) -> Path:
    """Copy what a study's report needs (no bags, no checkpoints) into `out`; return `out`. When `out` holds
    the compact copy of another run of the same study (profile, methods, placements), the replicates are
    merged: replicates run in separate folders or sessions make one report, each seed with its own command
    and commit (study.json `replicates`)."""
    import shutil

    if not (study_dir / "study.json").is_file():
        raise ConfigError(f"{study_dir}: --compact needs a study folder (with study.json)")
    merged = None
    if (out / "study.json").is_file():
        merged = _merged(json.loads((out / "study.json").read_text()),
                         json.loads((study_dir / "study.json").read_text()), study_dir, out)
    files = [*([] if merged else [study_dir / "study.json"]), study_dir / "placements.json",
             *(f for seed in sorted(study_dir.glob("seed_*")) for f in (seed / "results.json", seed / "montage.png"))]
    try:
        for f in files:
            if f.is_file():
                target = out / f.relative_to(study_dir)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(f, target)
        if merged:
            (out / "study.json").write_text(json.dumps(merged, indent=2) + "\n")
    except OSError as e:
        raise ConfigError(f"cannot copy the compact results to {out}: {e}") from None
    return out


def _merged(kept: dict, new: dict, study_dir: Path, out: Path) -> dict:
    """study.json of `out`'s replicates and `study_dir`'s together; ConfigError unless they are one study."""
    from cassl.report.study_summary import provenance

    for key in ("profile", "methods"):
        if kept[key] != new[key]:
            raise ConfigError(f"{out} holds a study with {key} {kept[key]}, {study_dir} has {new[key]}: "
                              "merge only replicates of one study (or give another --compact folder)")
    placements = [d / "placements.json" for d in (out, study_dir)]
    if all(p.is_file() for p in placements) and placements[0].read_bytes() != placements[1].read_bytes():
        raise ConfigError(f"{out} and {study_dir} were evaluated on other placements: not one study")
    replicates = {**provenance(kept), **provenance(new)}
    return {"profile": new["profile"], "methods": new["methods"], "seeds": sorted(int(s) for s in replicates),
            "replicates": dict(sorted(replicates.items(), key=lambda kv: int(kv[0])))}


def write_report(run_dir: Path, out: Path | None = None) -> None:
    """Write the report of `run_dir` into `out` (default RUN_DIR/report) and print what was written."""
    if (run_dir / "study.json").is_file():
        write_study_report(run_dir, out or run_dir / "report")
        return
    from cassl.report.figures import write_figures
    from cassl.report.markdown import render
    from cassl.report.run_folder import RESULTS, read_run_folder
    from cassl.report.summary import build_summary

    folder = read_run_folder(run_dir)
    for warning in folder.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    for name in folder.missing:
        print(f"warning: {run_dir / f'{name}.json'} missing: {RESULTS[name]}", file=sys.stderr)
    out = out or run_dir / "report"
    summary = build_summary(folder, out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        figures = write_figures(summary, folder.trials, out)
        (out / "report.json").write_text(json.dumps(summary, indent=2) + "\n")
        (out / "report.md").write_text(render(summary, [f.name for f in figures]))
    except OSError as e:
        raise ConfigError(f"cannot write the report to {out}: {e}") from None
    for path in [out / "report.md", out / "report.json", *figures]:
        print(f"wrote {path}")
    stages = ", ".join(f"{r['stage']} {r['success_rate']:.0%}" for r in summary["stages"])
    missing = f"; missing {', '.join(f'{m}.json' for m in folder.missing)}" if folder.missing else ""
    print(f"{summary['trials']} trials of session {', '.join(summary['sessions'])} "
          f"(profile {summary['profile'] or 'unknown'}); success per stage: {stages or 'none'}{missing}")


def write_study_report(study_dir: Path, out: Path) -> None:
    """The study's report from its compact results (and montages from its bags when it has them)."""
    import shutil

    from cassl.report.montage import write_montages
    from cassl.report.study_figures import write_study_figures
    from cassl.report.study_markdown import render_study
    from cassl.report.study_summary import build_study_summary, read_study

    started = time.monotonic()

    def step(what: str) -> None:  # progress: a study's report takes tens of seconds
        print(f"[report] {time.monotonic() - started:5.1f} s: {what}", flush=True)

    study, replicates = read_study(study_dir)
    step(f"read {len(replicates)} replicate(s) of study {study['profile']}; pairing their evaluations "
         "(bootstrap intervals, McNemar tests)")
    summary = build_study_summary(study, replicates)
    try:
        out.mkdir(parents=True, exist_ok=True)
        step("montages of the policy's crops (from the bags, where the study has them)")
        write_montages(study_dir, [r["seed"] for r in replicates])
        montages = []
        for r in replicates:
            source = study_dir / f"seed_{r['seed']}" / "montage.png"
            if source.is_file():
                target = out / f"montage_seed_{r['seed']}.png"
                if source.resolve() != target.resolve():
                    shutil.copyfile(source, target)
                montages.append(target.name)
        step("figures")
        figures = write_study_figures(summary, out)
        (out / "study_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (out / "report.md").write_text(render_study(summary, [f.name for f in figures], montages))
    except OSError as e:
        raise ConfigError(f"cannot write the report to {out}: {e}") from None
    for path in [out / "report.md", out / "study_summary.json", *figures]:
        print(f"wrote {path}")
    novel = summary["aggregate"]
    print(f"study {study['profile']}: {len(replicates)} replicate(s); novel-object success: " +
          ", ".join(f"{m} {100 * a['novel_mean']['mean']:.1f}%" for m, a in novel.items()))
