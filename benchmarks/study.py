"""The study's timing, printed as JSON: wall time per replicate and per method, and trials per minute.

Reads the timing in a study folder's seed_S/results.json (the wall time of the processes that ran each unit,
trainings included; resumes add up), or in a committed copy under docs/results/. Run the study on a quiet
machine for figures worth quoting.

Usage: python benchmarks/study.py STUDY_DIR [STUDY_DIR ...]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def study_timing(folder: Path) -> dict:
    study = json.loads((folder / "study.json").read_text())
    replicates = {}
    for path in sorted(folder.glob("seed_*/results.json"), key=lambda p: int(p.parent.name[5:])):
        timing = json.loads(path.read_text()).get("timing", {})
        units = {u: {"minutes": round(t["seconds"] / 60, 2), "trials_run": t["trials_run"],
                     "trials_per_min": round(60 * t["trials_run"] / t["seconds"], 1) if t["seconds"] else None}
                 for u, t in timing.items()}
        seconds = sum(t["seconds"] for t in timing.values())
        trials = sum(t["trials_run"] for t in timing.values())
        replicates[path.parent.name] = {"minutes": round(seconds / 60, 1), "trials_run": trials,
                                        "trials_per_min": round(60 * trials / seconds, 1) if seconds else None,
                                        "units": units}
    return {"study": str(folder), "profile": study["profile"], "robots": study.get("robots"),
            "commit": study.get("commit"), "replicates": replicates}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+", help="study folders (or their committed copies)")
    args = parser.parse_args()
    print(json.dumps([study_timing(f) for f in args.folders], indent=2))


if __name__ == "__main__":
    main()
