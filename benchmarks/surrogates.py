"""Surrogates of a batch side by side: the Sobol indices of the additive and the pairwise surrogate, and how the
dense design's size sets their own estimator noise. Printed as JSON.

    python benchmarks/surrogates.py BATCH_BAGS... [--profile ablation] [--n 512,2048]

For each surrogate (cassl_learner.surrogates) fitted to the batch's sensitivity trials: S1, ST and S2 with their
95% bootstrap half-widths on dense designs of each --n base samples, the fit's held-out log loss (5-fold, per
trial) and the Eqn. 2 order. Sizing rule: the dense design is large enough when the half-widths are small
against the indices (say, under 0.01).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from cassl.bag.trials import load_trials
from cassl.experiment.profile import load_profile
from cassl_learner.curriculum import rank
from cassl_learner.datasets import design_outcomes
from cassl_learner.design import sobol_design
from cassl_learner.sensitivity import surrogate_indices
from cassl_learner.surrogates import SURROGATES

FOLDS = 5


def held_out_log_loss(kind: str, values: np.ndarray, y: np.ndarray, seed: int) -> float:
    keep = np.isfinite(y)
    values, y = values[keep], y[keep]
    fold = np.random.default_rng(seed + 1).permutation(len(y)) % FOLDS
    total = 0.0
    for k in range(FOLDS):
        model = SURROGATES[kind](values[fold != k], y[fold != k])
        p = np.clip(model(values[fold == k]), 1e-9, 1 - 1e-9)
        total -= float(np.sum(y[fold == k] * np.log(p) + (1 - y[fold == k]) * np.log(1 - p)))
    return total / len(y)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", type=Path, nargs="+")
    parser.add_argument("--profile", default="ablation", help="the profile the batch was collected with")
    parser.add_argument("--n", default="512,2048", help="dense design sizes (base samples), comma-separated")
    args = parser.parse_args()
    profile = load_profile(args.profile)
    design = sobol_design(profile.sobol_n, seed=profile.seed)
    batch = [r for r in load_trials(args.bags) if r.phase == 0]
    y = design_outcomes(batch, len(design))
    out = {"profile": profile.name, "design_rows": len(design), "labelled": int(np.isfinite(y).sum()),
           "success_rate": round(float(np.nanmean(y)), 4), "surrogates": {}}
    for kind in SURROGATES:
        started = time.perf_counter()
        model = SURROGATES[kind](design.values, y)
        entry = {"fit_s": round(time.perf_counter() - started, 2),
                 "held_out_log_loss": round(held_out_log_loss(kind, design.values, y, profile.seed), 4)}
        if hasattr(model, "l2"):
            entry["l2"] = model.l2
        for n in (int(v) for v in args.n.split(",")):
            ix = surrogate_indices(model, n, profile.seed)
            upper = np.triu_indices(6, 1)
            entry[f"n{n}"] = {**{k: v for k, v in ix.to_dict().items() if k in ("S1", "ST", "S2")},
                              "max_S1_conf": round(float(np.max(ix.s1_conf)), 4),
                              "max_S2_conf": round(float(np.nanmax(ix.s2_conf[upper])), 4),
                              "max_abs_S2": round(float(np.nanmax(np.abs(ix.s2[upper]))), 4),
                              "eqn2_order": list(rank(ix).order)}
        out["surrogates"][kind] = entry
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
