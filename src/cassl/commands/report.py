"""Report on a run folder of `cassl run` or a study folder of `cassl study`: `cassl report DIR [--out DIR]`.

Reads the trial records (/cassl/trials) of the run's closed bags and its indices.json, curriculum.json
and evaluation.json, and writes into RUN_DIR/report/ (or --out): report.md (profile and session, trials
by phase and outcome, success rate per curriculum stage, sensitivity indices S1/ST with their 95%
half-widths, the curriculum order step by step, success rate per model and evaluation set, mean time of
each trial step and trials per minute), report.json (the same numbers) and the figures
learning_curve.png, outcomes.png, sensitivity.png and evaluation.png. A partial run is reported as far
as it goes: a missing JSON file or unclosed bag is a warning and the report says what is missing.

A study folder (it has study.json) gets the study's report instead (cassl.report.study_summary): report.md,
study_summary.json, methods.png, stages.png, learning_curves.png, s2_seed_S.png and a montage of each
replicate's grasps (cut from the bags when the folder has them, else the replicates' own montage.png). It
reads only study.json and seed_S/results.json, so the compact copy committed under docs/results/ gives the
same numbers; `--compact DIR` writes that copy (study.json, placements.json, seed_S/results.json and
montage.png) into DIR and the report into DIR/report.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl.report.writer import compact_copy, write_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                        help="run folder (holding bags/ and the run's JSON results)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="folder for the report (default RUN_DIR/report)")
    parser.add_argument("--compact", type=Path, metavar="DIR",
                        help="a study only: copy its compact results into DIR (e.g. docs/results/NAME), report there")


def run(args: argparse.Namespace) -> int:
    if args.compact is not None:
        write_report(compact_copy(args.run_dir, args.compact), args.out)
    else:
        write_report(args.run_dir, args.out)
    return 0
