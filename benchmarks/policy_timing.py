"""The policy's answer a trial and a curriculum stage's training, on this machine's CPU, printed as JSON.

    python benchmarks/policy_timing.py BATCH_BAGS... [--profile study_batch] [--members 3] [--answers 100]

Trained on real trial records (a quasi-random batch's bags), with the profile's training settings:
- the answer: the policy server's inference (patches sampled in the detection's box, cropped, resized, one batched
  forward pass, the greedy choice) on recorded crops, for one network and an ensemble of `--members`, each scoring
  the profile's `n_patches` patches and the box's centre alone; median and p95 over `--answers` crops;
- a stage's training: `train_stage` on as many records as the profile's last stage trains on (the batch and
  every stage's trials, aggregated DAgger-style), from M0's weights as a stage starts, for one network and for the
  ensemble. Targets (2-core machine, nothing else running): an answer at most 250 ms a trial, a stage's training
  at most 3 minutes.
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
import torch

from cassl.bag.trials import load_trials
from cassl.experiment.profile import load_profile
from cassl_base.codes import Phase
from cassl_learner.datasets import build_dataset
from cassl_learner.inference import infer
from cassl_learner.training import train_stage

ANSWER_MS, STAGE_S = 250.0, 180.0


def answer_times(model, records, n_patches: int) -> dict:
    """Median and p95 ms of one greedy answer per record's crop (the box moved into the crop)."""
    times = []
    for r in records:
        x0, y0 = r.crop_roi[0], r.crop_roi[1]
        box = (r.bbox[0] - x0, r.bbox[1] - y0, r.bbox[2], r.bbox[3])
        start = time.perf_counter()
        infer(model, r.crop, box, np.random.default_rng(r.trial_id), n_patches).greedy()
        times.append(1000 * (time.perf_counter() - start))
    return {"median_ms": round(float(np.median(times)), 1), "p95_ms": round(float(np.percentile(times, 95)), 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("batch", type=Path, nargs="+", help="a quasi-random batch's bags")
    parser.add_argument("--profile", default="study_batch")
    parser.add_argument("--members", type=int, default=3, help="the ensemble's networks (default 3)")
    parser.add_argument("--answers", type=int, default=100, help="answers timed (default 100)")
    parser.add_argument("--threads", type=int, default=2, help="torch CPU threads (default 2)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    profile = load_profile(args.profile)
    config = profile.train
    batch_n = profile.sensitivity_trials
    stage_n = batch_n + 6 * profile.stage_trials  # the last stage's aggregated data
    records = sorted((r for r in load_trials(args.batch) if r.phase != Phase.EVALUATION),
                     key=lambda r: r.trial_id)
    if len(records) < stage_n:
        raise SystemExit(f"the bags hold {len(records)} batch trials; a stage of {args.profile} trains on {stage_n}")
    out: dict = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                             "torch": torch.__version__, "threads": args.threads},
                 "profile": args.profile, "targets": {"answer_ms": ANSWER_MS, "stage_s": STAGE_S}, "models": {}}
    m0_data = build_dataset(records[:batch_n], config.network.input_size)
    stage_data = build_dataset(records[:stage_n], config.network.input_size)
    crops = records[batch_n:batch_n + args.answers]
    for members in (1, args.members):
        train = replace(config, members=members)
        started = time.perf_counter()
        m0, _ = train_stage(m0_data, train)
        m0_s = time.perf_counter() - started
        started = time.perf_counter()
        train_stage(stage_data, train, model=m0)
        stage_s = time.perf_counter() - started
        entry = {"m0_training_s": round(m0_s, 1), "m0_examples": len(m0_data),
                 "stage_training_s": round(stage_s, 1), "stage_examples": len(stage_data),
                 "answer": answer_times(m0, crops, profile.n_patches)}
        for network in getattr(m0, "members", [m0]):  # the same weights scoring the box's centre alone
            network.config = replace(network.config, centre_patch=True)
        entry["answer_centre"] = answer_times(m0, crops, profile.n_patches)
        out["models"]["one network" if members == 1 else f"ensemble of {members}"] = entry
    out["met"] = all(e["answer"]["median_ms"] <= ANSWER_MS and e["stage_training_s"] <= STAGE_S
                     for e in out["models"].values())
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
