"""Graph trials against the sim's own trial on the same design rows, printed as JSON.

Reads the quasi-random trials of a graph run (its bags: the object, the placement seed, the controls, the
detection and the grasp pose each trial used) and replays every one of them in a ROS-free SimWorld with
cassl_sim.trial.run_trial (fast mode: IK, a teleport to the pre-grasp, the guarded approach, close, lift):
- `sim_at_graph_pose`: the graph's own grasp pose: what differs from the graph is only the execution
  (the planner's IK and collision checks of the pre-grasp, the planned transit, the judge);
- `sim_at_true_heights`: the same patch point, but H_pc and H_table from the truth (the object's top, the
  table) instead of perception: the part perception's heights play;
- `sim_own_patch`: the sim's own calibration trial (cassl_sim.calibration.controls_trial: the patch drawn in
  the object's true bounding box on the table, true heights), seeded by the trial's seed: the 27-30% batch.
Each comes with its success rate and Wilson 95% interval, its outcomes, the paired comparison with the
graph on the same rows (trials only the graph grasped, only it grasped, exact McNemar p), and a cross-table
of the graph's outcome against it; perception's errors (H_pc and H_table against the truth, the patch point against the
object's footprint) are summarised beside them.

Usage: python benchmarks/graph.py --trials 300 --run-dir DIR   # a graph run to compare (kept in DIR)
       python benchmarks/graph_vs_sim.py --run-dir DIR/quick-robots1 [--limit 300]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from collections import Counter
from pathlib import Path

import numpy as np

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)
from rosbags.highlevel import AnyReader  # noqa: E402
from scipy.stats import binomtest  # noqa: E402

from cassl.bag.typestore import cassl_typestore  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402
from cassl.report.stats import rate_with_interval  # noqa: E402
from cassl.report.summary import outcome_name  # noqa: E402
from cassl_base import grasp_pose  # noqa: E402
from cassl_base.codes import TRIALS_TOPIC, Phase  # noqa: E402
from cassl_base.workcell import TABLE_HEIGHT  # noqa: E402
from cassl_sim import calibration, objects, trial  # noqa: E402
from cassl_sim.world import SimWorld  # noqa: E402

UNTRIED = ("no_detection", "timeout", "error")  # graph trials that never got to a grasp pose: left out


def graph_trials(run_dir: Path) -> list:
    with AnyReader(closed_bags(run_dir / "bags"), default_typestore=cassl_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == TRIALS_TOPIC]
        decoded = (reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections))
        msgs = {m.trial_id: m for m in decoded}
    return [msgs[k] for k in sorted(msgs) if msgs[k].phase == Phase.SENSITIVITY]


def replay(world: SimWorld, msg, how: str) -> tuple[str, dict]:
    """One graph trial's scene and controls in the sim's own trial; (outcome, facts about the scene)."""
    world.clear_objects()
    world.reset_robot()
    world.rng = np.random.default_rng(msg.seed)  # as sim_world places with a PLACE's seed
    placed = world.place(objects.get(msg.object_id))
    position = np.array(world.object_pose(placed)[0])
    recorded = msg.object_pose.position
    lo, hi = world.object_bounds(placed)
    c = msg.controls
    p, o = msg.grasp_pose.position, msg.grasp_pose.orientation
    facts = {"placement_error_m": float(np.linalg.norm(position - [recorded.x, recorded.y, recorded.z])),
             "h_pc_error_m": float(msg.detection.height_pc - hi[2]),
             "h_table_error_m": float(msg.detection.table_height - TABLE_HEIGHT),
             "patch_on_footprint": bool(lo[0] <= p.x <= hi[0] and lo[1] <= p.y <= hi[1])}
    if how == "sim_own_patch":
        controls = calibration.Controls(c.theta, c.alpha, c.beta, c.height, int(c.mode), c.force)
        result = calibration.controls_trial(world, placed, controls, np.random.default_rng(msg.seed))
        return result.outcome, facts
    if how == "sim_at_graph_pose":
        goal, quaternion = np.array([p.x, p.y, p.z]), (o.x, o.y, o.z, o.w)
    else:  # sim_at_true_heights
        goal, quaternion = grasp_pose.grasp_pose(p.x, p.y, hi[2], TABLE_HEIGHT, c.height, c.alpha, c.beta, c.theta)
    return trial.run_trial(world, placed, goal, quaternion, int(c.mode), float(c.force)).outcome, facts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True, help="a graph run folder (bags/ with trial records)")
    parser.add_argument("--limit", type=int, default=0, help="at most this many trials (0: all)")
    args = parser.parse_args()
    msgs = [m for m in graph_trials(args.run_dir) if outcome_name(m.outcome) not in UNTRIED]
    msgs = msgs[:args.limit] if args.limit else msgs
    ways = ("sim_at_graph_pose", "sim_at_true_heights", "sim_own_patch")
    outcomes = {way: [] for way in ways}
    facts = []
    world = SimWorld(seed=0, use_egl=False)
    try:
        for msg in msgs:
            for way in ways:
                outcome, fact = replay(world, msg, way)
                outcomes[way].append(outcome)
            facts.append(fact)
    finally:
        world.close()
    graph = [outcome_name(m.outcome) for m in msgs]

    def summary(names: list[str]) -> dict:
        return {**rate_with_interval(sum(n == trial.SUCCESS for n in names), len(names)),
                "outcomes": dict(Counter(names).most_common())}

    def paired(names: list[str]) -> dict:
        only_graph = sum(g == trial.SUCCESS and n != trial.SUCCESS for g, n in zip(graph, names))
        only_sim = sum(g != trial.SUCCESS and n == trial.SUCCESS for g, n in zip(graph, names))
        p = binomtest(only_graph, only_graph + only_sim).pvalue if only_graph + only_sim else 1.0
        return {"only_graph_succeeded": only_graph, "only_sim_succeeded": only_sim, "mcnemar_exact_p": round(p, 5)}

    def errors(key: str) -> dict:
        v = np.array([f[key] for f in facts])
        return {"median": round(float(np.median(v)), 4), "p90_abs": round(float(np.percentile(np.abs(v), 90)), 4)}

    out = {"benchmark": "graph_vs_sim", "run_dir": str(args.run_dir), "trials": len(msgs),
           "graph": summary(graph), **{way: {**summary(names), "paired_with_graph": paired(names)}
                                       for way, names in outcomes.items()},
           "graph_vs": {way: {f"{g} -> {s}": n for (g, s), n in Counter(zip(graph, names)).most_common()}
                        for way, names in outcomes.items()},
           "perception": {"h_pc_minus_true_top_m": errors("h_pc_error_m"),
                          "h_table_minus_true_m": errors("h_table_error_m"),
                          "patch_on_object_footprint": round(float(np.mean([f["patch_on_footprint"]
                                                                            for f in facts])), 3)},
           "placement_replay_error_m_max": round(max(f["placement_error_m"] for f in facts), 5)}
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())


if __name__ == "__main__":
    main()
