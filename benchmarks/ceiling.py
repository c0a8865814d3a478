"""The physics ceiling of the ablation's placements: what choosing the control vector could gain at the box's centre.

    python benchmarks/ceiling.py --work /work/runs/ceiling --out docs/results/ceiling [--vectors 12] \\
        [--constant 9,4,5,2,0,12] [--robots 2] [--engine local]

K control vectors, each held constant at the detection box's centre, are evaluated greedily through the one trial
the project runs (in-process workers, or the node graph with `--engine graph`) on the `ablation` profile's 360
novel-object placements (`cassl evaluate --profile ablation`; the same placements as every learner of
benchmarks/ablation.py). The vectors are the centre constant (`--constant`: a learner's most frequent greedy vector;
the default is the paper batch's, seed 0) and K - 1 quasi-random ones (a scrambled Sobol draw over the bins, seed
0). From the K x 360 outcomes:
- the constant's rate;
- per placement, the best of the K: the rate if a policy always picked a vector that works there (an upper bound,
  chosen with the outcome in hand);
- per object, its best vector chosen on its other placements (leave one placement out, the constant on ties) and
  scored on the held-out one: what a policy that recognised the object and knew its best vector would score;
- the best single vector of the K, chosen on all placements (how good the constant is among constants).
Every rate with its Wilson interval; the per-object choice paired against the constant (exact McNemar).
Resumable: a finished evaluation under --work is kept. Writes OUT/ceiling.json and OUT/report.md.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from ablation import PROFILE, evaluate

from cassl.experiment.profile import load_profile
from cassl.report.ceiling import PAPER_BATCH_CONSTANT, markdown, summarize, vectors
from cassl_learner.baselines import constant_policy, save_constant_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="folder for the constant checkpoints and runs")
    parser.add_argument("--out", type=Path, required=True, help="folder for ceiling.json and report.md")
    parser.add_argument("--vectors", type=int, default=12, help="control vectors K, the constant included")
    parser.add_argument("--constant", default=",".join(map(str, PAPER_BATCH_CONSTANT)),
                        help="the centre constant's six bins, comma-separated")
    parser.add_argument("--robots", type=int, default=2, help="simulated robots or workers of each evaluation "
                        "(default 2)")
    parser.add_argument("--engine", choices=("local", "graph"), default="local",
                        help="the evaluations' engine: in-process workers (default) or the node graph")
    args = parser.parse_args()
    if args.vectors < 2:
        parser.error("--vectors must be at least 2")
    train = load_profile(PROFILE).train
    train = replace(train, network=replace(train.network, centre_patch=True))
    try:  # the constant policy's own check of its bins
        constant = tuple(int(b) for b in args.constant.split(","))
        constant_policy(train.network, constant)
    except ValueError as e:
        parser.error(f"--constant {args.constant}: {e}")
    vs = vectors(constant, args.vectors)
    started = time.monotonic()
    outcomes, objects = [], None
    for k, v in enumerate(vs):
        folder = args.work / f"v{k}"
        folder.mkdir(parents=True, exist_ok=True)
        checkpoint = folder / "model.pt"
        if not checkpoint.exists():
            save_constant_policy(checkpoint, train, v)
        records = evaluate(checkpoint, folder / "eval", args.robots, run=True, engine=args.engine)
        if objects is None:
            objects, ids = [r.object_id for r in records], [r.trial_id for r in records]
        elif [r.trial_id for r in records] != ids:
            raise SystemExit(f"vector {k}: not the placements of vector 0")
        outcomes.append([int(r.success) for r in records])
        print(f"vector {k} {v}: {sum(outcomes[-1])}/{len(outcomes[-1])}", flush=True)
    summary = {"profile": PROFILE, **summarize(vs, np.array(outcomes), objects)}
    summary["seconds"] = round(time.monotonic() - started, 1)
    summary["machine"] = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count()}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "ceiling.json").write_text(json.dumps(summary, indent=1) + "\n")
    (args.out / "report.md").write_text(markdown(summary))
    print(json.dumps({k: summary[k] for k in ("constant", "per_object_choice", "per_placement_best")}))


if __name__ == "__main__":
    main()
