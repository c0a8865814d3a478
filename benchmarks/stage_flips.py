"""How much each fine-tuning stage changes the policy: consecutive models evaluated on the same placements.

    python benchmarks/stage_flips.py EVAL_RUN_0 EVAL_RUN_1 ... [--out FILE.json]

Each argument is the run folder of `cassl evaluate CHECKPOINT --profile P` for M0, M1, ... in order (the same
profile, so the same trial ids and placements). Prints JSON: each model's success with its Wilson interval,
and for every consecutive pair the share of placements whose outcome flipped, the paired difference and its
exact McNemar p.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from cassl.bag.trials import load_trials
from cassl.report.run_folder import closed_bags
from cassl.report.stats import paired_difference, rate_with_interval
from cassl_base.codes import Phase


def outcomes(run_dir: Path) -> dict[int, int]:
    records = load_trials(closed_bags(run_dir / "bags", []))
    return {r.trial_id: int(r.success) for r in records if r.phase == Phase.EVALUATION}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+", help="evaluation run folders of M0, M1, ... in order")
    parser.add_argument("--out", type=Path, help="also write the JSON here")
    args = parser.parse_args()
    models = [outcomes(run) for run in args.runs]
    ids = sorted(set.intersection(*(set(m) for m in models)))
    if not ids or any(len(m) != len(ids) for m in models):
        raise SystemExit("the evaluations are not of the same placements")
    result = {"placements": len(ids),
              "models": [{"run": str(run), **rate_with_interval(sum(m[i] for i in ids), len(ids))}
                         for run, m in zip(args.runs, models)],
              "consecutive": []}
    for k in range(1, len(models)):
        before, after = [models[k - 1][i] for i in ids], [models[k][i] for i in ids]
        flipped = sum(a != b for a, b in zip(before, after))
        result["consecutive"].append({"from": k - 1, "to": k, "flipped": flipped,
                                      "flipped_share": round(flipped / len(ids), 3),
                                      "difference": paired_difference([after], [before])})
    text = json.dumps(result, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
