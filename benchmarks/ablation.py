"""The learner's ablations: one fixed batch, one fixed placement list, one change at a time, paired.

    python benchmarks/ablation.py BATCH_BAGS... --work /work/runs/ablation --out docs/results/ablation \\
        [--variants base,blind,modal,rotate] [--seeds 0,1,2] [--robots 2] [--offline | --report]

For every variant and training seed: train M0 on the batch (the first 560 of the profile's 1960 quasi-random trials,
the study profile's batch, unless the variant says otherwise) with the `ablation` profile's training settings
changed as the variant says, then evaluate it greedily (in-process workers, or through the node graph with `--engine
graph`: the same trials) on the profile's 360 novel-object placements (`cassl evaluate --profile ablation`). Each
variant is scored against `base` trained with the same seed, on the same placements (exact McNemar test; with
several seeds, stratified by seed). `modal` is no training: base's most frequent greedy control vector of the same
seed, held constant. Image dependence (cassl.report.image_dependence) is measured on the variant's own evaluation;
`--offline` trains and measures it on base seed 0's recorded evaluation crops instead, which needs no graph (a quick
screen of a variant before its trials).
Resumable: a checkpoint or a finished evaluation under --work is kept; `--report` trains and runs nothing and
tables every variant and seed that --work holds a finished evaluation of. Prints the JSON it writes to
OUT/ablation.json; OUT/report.md holds the table.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from cassl.bag.trials import load_trials
from cassl.experiment.profile import load_profile
from cassl.report.image_dependence import Choice, image_dependence
from cassl.report.run_folder import closed_bags, read_run_folder
from cassl.report.stats import mean_interval, paired_difference, rate_with_interval
from cassl_base.codes import Phase
from cassl_learner.baselines import modal_bins, save_constant_policy
from cassl_learner.checkpoints import load_checkpoint, save_checkpoint
from cassl_learner.datasets import TrialRecord, build_dataset
from cassl_learner.inference import infer
from cassl_learner.training import TrainConfig, split_by_object, train_stage

PROFILE = "ablation"
BATCH_TRIALS = 560  # the study profile's batch, the first 560 rows of the ablation profile's design


@dataclass(frozen=True)
class Variant:
    """One change to a learner: TrainConfig fields (or batch_trials) over the learner `against`, scored against
    it; changes None: the modal greedy control vector of `against`, held constant (with `centre`, at the box's
    centre instead of a random patch in it), or with `prior` `against`'s own network answering with a prior toward
    its modal greedy vector on the batch it trained on (no evaluation trial chooses it); `bins` holds that vector
    constant instead of the modal one (the same for every seed). `also`: learners it is scored against too."""

    what: str
    changes: dict | None
    against: str = "base"
    centre: bool = False
    also: tuple[str, ...] = ()  # further learners it is paired against, seed by seed
    prior: float = 0.0  # changes None: `against`'s network with a prior of this logit toward its own batch's modal
    bins: tuple[int, ...] = ()  # changes None: this control vector held constant instead, the same for every seed


VARIANTS = {
    "base": Variant("the study profile's learner: compact CNN, 64 px, lr 1e-3, 10 epochs, 20% of objects held out, "
                    "560 batch trials", {}, ""),
    "blind": Variant("the same network and data, every input replaced by one constant image", {"blind": True}),
    "modal": Variant("base's most frequent greedy control vector, held constant (no training)", None),
    "rotate": Variant("patches turned by random theta bins, theta label shifted with them", {"rotate_theta": True}),
    "no_holdout": Variant("no validation hold-out: every object's trials train (as the paper)", {"val_fraction": 0.0}),
    "paper_lr": Variant("the paper's lr 1e-4, 20 epochs", {"lr": 1e-4, "epochs": 20}),
    "input96": Variant("96 px patches instead of 64", {"input_size": 96}),
    "fixed_patch": Variant("patches of a fixed 96 px side, keeping the object's apparent size (not the box's side)",
                           {"patch_px": 96}),
    "pretrained": Variant("EfficientNet-Lite0's ImageNet features, frozen, at 64 px; fc6 and the heads trained",
                          {"trunk": "efficientnet_lite0", "frozen": True}),
    "paper_batch": Variant("the paper's batch: all 1960 quasi-random trials instead of the first 560",
                           {"batch_trials": 1960}),
    "paper_batch_blind": Variant("paper_batch with every input replaced by one constant image",
                                 {"batch_trials": 1960, "blind": True}, "paper_batch"),
    "paper_batch_modal": Variant("paper_batch's most frequent greedy control vector, held constant", None,
                                 "paper_batch"),
    "paper_batch_centre": Variant("paper_batch's network scoring one patch, at the box's centre (it still chooses "
                                  "the controls from the image)", {"batch_trials": 1960, "centre_patch": True},
                                  "paper_batch"),
    "paper_batch_modal_centre": Variant("paper_batch's most frequent greedy control vector, held constant, at the "
                                        "box's centre", None, "paper_batch", centre=True,
                                        also=("paper_batch_centre",)),
    "joint": Variant("the joint head (one success logit per patch and control vector, its best vector by search) on "
                     "paper_batch's data, scoring the box's centre", {"batch_trials": 1960, "head": "joint",
                                                                      "centre_patch": True},
                     "paper_batch_centre", also=("paper_batch_modal_centre",)),
    "joint_lcb": Variant("joint as an ensemble of three, its search on the members' mean success less one standard "
                         "deviation of theirs (a lower confidence bound: no credit where the members disagree)",
                         {"batch_trials": 1960, "head": "joint", "centre_patch": True, "members": 3, "pessimism": 1.0},
                         "joint", also=("paper_batch_modal_centre",)),
    "joint_modal_centre": Variant("joint's most frequent greedy control vector, held constant, at the box's centre: "
                                  "the joint learner's own centre constant", None, "joint", centre=True),
    **{f"paper_batch_prior{b:g}": Variant(
        f"paper_batch_centre's network answering with a prior of {b:g} logits toward its own modal greedy vector on "
        "the 1,960 batch crops: a control leaves that vector's bin only for a bin it rates that much higher", None,
        "paper_batch_centre", also=("paper_batch_modal_centre",), prior=b) for b in (0.5, 1.0, 2.0)},
    "ceiling_constant": Variant("docs/results/ceiling's centre constant (9, 4, 5, 2, 0, 12: the first paper batch's "
                                "seed-0 modal vector), held constant at the box's centre, the same for every seed",
                                None, "paper_batch_centre", centre=True, bins=(9, 4, 5, 2, 0, 12)),
    "paper_batch_centre_ens3": Variant("paper_batch_centre as an ensemble of three networks (seeds s, s+1, s+2), "
                                       "each bin's probability their mean",
                                       {"batch_trials": 1960, "centre_patch": True, "members": 3},
                                       "paper_batch_centre", also=("ceiling_constant",)),
    "paper_batch_centre_ens3_modal_centre": Variant("paper_batch_centre_ens3's most frequent greedy control vector, "
                                                    "held constant, at the box's centre: its centre constant", None,
                                                    "paper_batch_centre_ens3", centre=True,
                                                    also=("ceiling_constant",)),
    **{f"batch{n}{suffix}": v for n in (560, 1960, 5040, 10080) for suffix, v in (
        ("", Variant(f"M0 (paper_batch's learner, scoring the box's centre) on the first {n} quasi-random trials",
                     {"batch_trials": n, "centre_patch": True}, "paper_batch_centre")),
        ("_modal_centre", Variant(f"batch{n}'s most frequent greedy control vector, held constant, at the box's "
                                  f"centre: its centre constant", None, f"batch{n}", centre=True)),
        ("_joint", Variant(f"the joint head on the first {n} quasi-random trials, scoring the box's centre",
                           {"batch_trials": n, "head": "joint", "centre_patch": True}, f"batch{n}",
                           also=(f"batch{n}_modal_centre",))),
        ("_joint_modal_centre", Variant(f"batch{n}_joint's most frequent greedy control vector, held constant, at "
                                        "the box's centre: the joint learner's own centre constant", None,
                                        f"batch{n}_joint", centre=True)),
    )},
}
NETWORK_FIELDS = ("blind", "input_size", "trunk", "frozen", "patch_px", "centre_patch", "head", "pessimism")


def variant_config(base: TrainConfig, changes: dict, seed: int) -> TrainConfig:
    network = replace(base.network, **{k: v for k, v in changes.items() if k in NETWORK_FIELDS})
    train = {k: v for k, v in changes.items() if k not in (*NETWORK_FIELDS, "batch_trials")}
    return replace(base, network=network, seed=seed, **train)


def variant_batch(batch: list[TrialRecord], changes: dict) -> list[TrialRecord]:
    """The batch's first trials (by trial id, which is the design row) that the variant trains on."""
    n = changes.get("batch_trials", BATCH_TRIALS)
    if len(batch) < n:
        raise SystemExit(f"the batch holds {len(batch)} quasi-random trials, the variant needs {n}: collect "
                         f"the ablation profile's batch (`cassl collect --profile {PROFILE}`)")
    return batch[:n]


def train(batch: list[TrialRecord], config: TrainConfig, path: Path) -> dict:
    """Train M0 and save it at path; returns the timing (kept beside it, so a resumed run reports it too)."""
    timing_path = path.with_suffix(".json")
    if path.exists() and timing_path.exists():
        return json.loads(timing_path.read_text())
    data = build_dataset(batch, config.network.input_size, patch_px=config.network.patch_px)
    started = time.perf_counter()
    model, history = train_stage(data, config)
    seconds = time.perf_counter() - started
    path.parent.mkdir(parents=True, exist_ok=True)
    save_checkpoint(path, model, config, data.digest(), 0, ())
    n_train = len(split_by_object(data.objects, config.val_fraction, config.seed)[0])
    timing = {"train_s": round(seconds, 1), "images_per_s": round(config.epochs * n_train / seconds, 1),
              "examples": len(data), "final": history[-1]}
    timing_path.write_text(json.dumps(timing, indent=1))
    return timing


def evaluate(checkpoint: Path, run_dir: Path, robots: int, run: bool, engine: str = "local"
             ) -> list[TrialRecord] | None:
    """The checkpoint's greedy evaluation trials on `robots` robots (graph) or workers (local), by trial id
    (resumed when cut off); with run False only a finished evaluation's (None when there is none)."""
    if not (run_dir / "evaluation.json").exists():
        if not run:
            return None
        env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        cmd = [sys.executable, "-m", "cassl.cli", "evaluate", str(checkpoint), "--profile", PROFILE, "--engine",
               engine, "--robots" if engine == "graph" else "--workers", str(robots), "--run-dir", str(run_dir)]
        with open(run_dir.parent / f"{run_dir.name}.log", "a") as log:
            subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, check=True)
    records = [r for r in load_trials(closed_bags(run_dir / "bags", [])) if r.phase == Phase.EVALUATION]
    return sorted(records, key=lambda r: r.trial_id)


def prior_checkpoint(learned: Path, path: Path, logit: float, trained_on: list[TrialRecord], n_patches: int
                     ) -> list[int]:
    """Save at `path` the learned checkpoint's network with a prior of `logit` toward its modal greedy vector on the
    batch it trained on (the network's choices on those crops); returns that vector's bins."""
    bins = modal_bins(np.array([c.bins for c in offline_choices(learned, trained_on, n_patches)]))
    checkpoint = load_checkpoint(learned)
    model = checkpoint.model
    model.config = replace(model.config, prior_bins=tuple(int(b) for b in bins), prior_logit=float(logit))
    path.parent.mkdir(parents=True, exist_ok=True)
    save_checkpoint(path, model, replace(checkpoint.train, network=model.config), checkpoint.data_digest, 0, ())
    return bins.tolist()


def choices_of(records: list[TrialRecord]) -> list[Choice]:
    return [Choice(r.object_id, r.object_yaw, tuple(int(b) for b in r.bins), (r.bbox[2], r.bbox[3])) for r in records]


def offline_choices(checkpoint: Path, records: list[TrialRecord], n_patches: int) -> list[Choice]:
    """The model's greedy choices on recorded evaluation crops (the box moved into the crop), seeded per trial."""
    model = load_checkpoint(checkpoint).model
    out = []
    for r in records:
        x0, y0 = r.crop_roi[0], r.crop_roi[1]
        box = (r.bbox[0] - x0, r.bbox[1] - y0, r.bbox[2], r.bbox[3])
        bins = infer(model, r.crop, box, np.random.default_rng(r.trial_id), n_patches).greedy().bins
        out.append(Choice(r.object_id, r.object_yaw, tuple(int(b) for b in bins), (r.bbox[2], r.bbox[3])))
    return out


def policy_ms(run_dir: Path) -> float:
    times = [t.times["policy"] for t in read_run_folder(run_dir).trials if t.phase == Phase.EVALUATION]
    return round(1000 * float(np.median(times)), 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("batch", type=Path, nargs="+",
                        help="the fixed batch's bags (`cassl collect --profile ablation`)")
    parser.add_argument("--work", type=Path, required=True, help="folder for checkpoints and evaluation runs")
    parser.add_argument("--out", type=Path, required=True, help="folder for ablation.json and report.md")
    parser.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated (default: all)")
    parser.add_argument("--seeds", default="0,1", help="training seeds, comma-separated (default 0,1)")
    parser.add_argument("--robots", type=int, default=2, help="simulated robots or workers of each evaluation "
                        "(default 2)")
    parser.add_argument("--engine", choices=("local", "graph"), default="local",
                        help="the evaluations' engine: in-process workers (default) or the node graph")
    parser.add_argument("--offline", action="store_true", help="train and measure image dependence offline only")
    parser.add_argument("--report", action="store_true", help="only table the finished evaluations under --work")
    args = parser.parse_args()
    if args.report:
        done = sorted(p.parent.parent.name for p in args.work.glob("*-s*/eval/evaluation.json"))
        args.variants = ",".join(dict.fromkeys(n.rsplit("-s", 1)[0] for n in done))
        args.seeds = ",".join(sorted({n.rsplit("-s", 1)[1] for n in done}, key=int))
        args.offline = True
    names = args.variants.split(",")
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        parser.error(f"unknown variants {unknown}; variants are {', '.join(VARIANTS)}")
    seeds = [int(s) for s in args.seeds.split(",")]
    torch.set_num_threads(2)

    profile = load_profile(PROFILE)
    batch = sorted((r for r in load_trials(args.batch) if r.phase != Phase.EVALUATION and r.stage == 0),
                   key=lambda r: r.trial_id)
    order = list(dict.fromkeys(n for name in names for n in (*against_chain(name), name)))
    results: dict[str, dict] = {}
    reference: list[TrialRecord] | None = None
    for name in order:
        variant = VARIANTS[name]
        changes = variant.changes
        runs = {}
        for seed in seeds:
            folder = args.work / f"{name}-s{seed}"
            checkpoint = folder / "model.pt"
            if args.report and not (folder / "eval" / "evaluation.json").exists():
                continue
            if changes is None and variant.prior:
                learned = args.work / f"{variant.against}-s{seed}" / "model.pt"
                if not checkpoint.exists():
                    timing = {"prior_bins": prior_checkpoint(learned, checkpoint, variant.prior, variant_batch(
                        batch, VARIANTS[variant.against].changes), profile.n_patches)}
                else:
                    timing = {"prior_bins": list(load_checkpoint(checkpoint).model.config.prior_bins)}
            elif changes is None:
                learned = results[variant.against]["runs"].get(seed, {}).get("records")
                if learned is None and not variant.bins:
                    continue  # offline: the learner has no evaluation to take its modal vector from
                folder.mkdir(parents=True, exist_ok=True)
                bins = np.array(variant.bins) if variant.bins else modal_bins(np.array([r.bins for r in learned]))
                trained_as = load_checkpoint(args.work / f"{variant.against}-s{seed}" / "model.pt").train
                if variant.centre:
                    trained_as = replace(trained_as, network=replace(trained_as.network, centre_patch=True))
                save_constant_policy(checkpoint, trained_as, bins)
                timing = {"constant_bins": bins.tolist()}
            else:
                timing = train(variant_batch(batch, changes), variant_config(profile.train, changes, seed), checkpoint)
            records = evaluate(checkpoint, folder / "eval", args.robots, run=not args.offline, engine=args.engine)
            run = {"timing": timing, "records": records}
            if records is not None:
                run["policy_ms"] = policy_ms(folder / "eval")
            if reference is None and name == "base":
                reference = records  # base's first seed: the crops every model is measured on offline
            if reference is not None and args.offline and not args.report:
                run["offline"] = image_dependence(offline_choices(checkpoint, reference, profile.n_patches))
            runs[seed] = run
        results[name] = {"what": variant.what, "against": variant.against, "also": variant.also, "runs": runs}
    summary = summarize(results, seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    summary["machine"] = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                          "torch": torch.__version__}
    (args.out / "ablation.json").write_text(json.dumps(summary, indent=1) + "\n")
    (args.out / "report.md").write_text(markdown(summary))
    print(json.dumps(summary, indent=1))


def against_chain(name: str) -> list[str]:
    """The learners a variant is scored against (its `against` chain, then those of `also`), the first of them
    base: they run before it."""
    chain = []
    while VARIANTS[name].against:
        name, also = VARIANTS[name].against, VARIANTS[name].also
        chain = [name] + chain + [n for a in also for n in (*against_chain(a), a)]
    return list(dict.fromkeys(chain))


def summarize(results: dict, seeds: list[int]) -> dict:
    """Per variant: per seed the rate, image dependence and timing; against its reference learner (and those of
    `also`) the pooled paired difference."""
    out = {"profile": PROFILE, "seeds": seeds, "variants": {}}
    for name, v in results.items():
        row = {"what": v["what"], "seeds": {}}
        for seed, run in v["runs"].items():
            entry = {"timing": run["timing"]}
            if "offline" in run:
                entry["offline_dependence"] = run["offline"]
            records = run["records"]
            if records is not None:
                success = [int(r.success) for r in records]
                entry.update(evaluation=rate_with_interval(sum(success), len(success)),
                             dependence=image_dependence(choices_of(records)), policy_ms=run["policy_ms"],
                             success=success)
            row["seeds"][str(seed)] = entry
        rates = [e["evaluation"]["rate"] for e in row["seeds"].values() if "evaluation" in e]
        if rates:
            row["mean_rate"] = mean_interval(rates)
        if v["against"]:
            row["against"] = v["against"]
            for other in (v["against"], *v["also"]):
                paired = _paired(name, v["runs"], other, results[other]["runs"])
                if paired:
                    row.setdefault("paired_against", {})[other] = paired
        out["variants"][name] = row
    return out


def _paired(name: str, runs: dict, other: str, reference: dict) -> dict | None:
    """The pooled paired difference of a variant's evaluations against another learner's of the same seeds."""
    paired_a, paired_b = [], []
    for seed, run in runs.items():
        mine, theirs = run["records"], reference.get(seed, {}).get("records")
        if mine is None or theirs is None:
            continue
        if [r.trial_id for r in theirs] != [r.trial_id for r in mine]:
            raise SystemExit(f"{name} seed {seed}: not the placements of {other} seed {seed}")
        paired_a.append([int(r.success) for r in mine])
        paired_b.append([int(r.success) for r in theirs])
    return paired_difference(paired_a, paired_b) if paired_a else None


def _pct(x: float) -> str:
    return f"{100 * x:.1f}"


def markdown(summary: dict) -> str:
    offline = any("offline_dependence" in e for row in summary["variants"].values() for e in row["seeds"].values())
    lines = ["# Learner ablations (one fixed batch, 360 paired novel-object placements)", "",
             "Generated by `benchmarks/ablation.py` from ablation.json. Success of greedy M0 on the `ablation` "
             "profile's Sets B+C; each variant against the learner it changes (base unless named) trained with the "
             "same seed, on the same placements "
             "(difference with 95% bootstrap interval, discordant pairs, exact McNemar p stratified by seed). "
             "Image dependence on the variant's own evaluation: bins of theta used (of 20) and the share of the "
             "modal theta bin; the mean axial correlation of the closing direction with the object's yaw over "
             "elongated objects (n). Training time and images/s, and the policy's median answer time per trial, "
             "as measured beside the graph's two robots.", "",
             "| variant | what changes | success per seed [Wilson 95%] | against | theta bins / modal "
             "| theta ~ yaw (n) "
             + ("| offline theta bins / corr " if offline else "") + "| train s (images/s) | policy ms |",
             "|---|---|---|---|---|---|" + ("---|" if offline else "") + "---|---|"]
    for name, row in summary["variants"].items():
        cells, dep, screened, timing, policy = [], [], [], [], []
        for seed, e in row["seeds"].items():
            if "evaluation" in e:
                ev = e["evaluation"]
                cells.append(f"s{seed} {_pct(ev['rate'])}% [{_pct(ev['ci95'][0])}, {_pct(ev['ci95'][1])}]")
                t, th = e["dependence"]["bin_usage"]["theta"], e["dependence"]["theta"]
                dep.append((f"{t['bins_used']} / {_pct(t['modal_fraction'])}%",
                            f"{th['mean_correlation']} ({th['elongated']})"))
                policy.append(str(e["policy_ms"]))
            if "offline_dependence" in e:
                o = e["offline_dependence"]
                screened.append(f"{o['bin_usage']['theta']['bins_used']} / {o['theta']['mean_correlation']}")
            if "train_s" in e["timing"]:
                timing.append(f"{e['timing']['train_s']} ({e['timing']['images_per_s']})")
        vs_cell = "; ".join(f"{other}: {vs['difference'] * 100:+.1f} "
                            f"[{vs['ci95'][0] * 100:+.1f}, {vs['ci95'][1] * 100:+.1f}], "
                            f"{vs['a_only']} vs {vs['b_only']}, p = {vs['mcnemar_p']:.3g}"
                            for other, vs in row.get("paired_against", {}).items())
        lines.append(f"| {name} | {row['what']} | {'; '.join(cells)} | {vs_cell} | {'; '.join(d[0] for d in dep)} | "
                     f"{'; '.join(d[1] for d in dep)} | " + (f"{'; '.join(screened)} | " if offline else "") +
                     f"{'; '.join(timing)} | {'; '.join(policy)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
