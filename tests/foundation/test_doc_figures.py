"""The figures the README and docs/benchmarks.md quote cannot disagree with the committed files they name.

FIGURES is the table of every figure those two pages quote: the page, the exact text it quotes, the committed
file that holds the figure, the key path of each value in that file (JSON), and the format that turns the values
into the text. A test asserts the page holds the text, the text is the formatted value, and the page names the
file. A figure from a markdown page of the repository (no JSON holds it) is checked by the same text appearing
in that page. Two scans make the table complete: every figure-like token of the README (percentages, trial
counts, durations, rates) and every number of the benchmark table's figure column must lie inside a checked
text. The README stays a short user's guide, and the profiles' comments quote no durations (a duration belongs
to a measurement, which belongs in docs/results/).
"""

from __future__ import annotations

import json
import re
from decimal import ROUND_HALF_UP, Decimal, localcontext
from functools import cache
from pathlib import Path
from typing import NamedTuple

import pytest

ROOT = Path(__file__).resolve().parents[2]

README = "README.md"
BENCH = "docs/benchmarks.md"
QUICK = "docs/results/quick/"
TPUT = "docs/results/throughput/"


class Figure(NamedTuple):
    doc: str  # the page quoting it, from the repository's root
    text: str  # exactly as the page quotes it (white space counts as one space)
    source: str  # the committed file holding it
    keys: tuple = ()  # one key path per value; () for a markdown source, which must hold the same text
    fmt: str = ""  # str.format over v (the values), p (v x 100) and m (v x 1000), rounding half up


def paths(*pairs: tuple) -> tuple:
    return pairs


# physics_step.json's settings, trial_timeline_quick_1robot.json's steps (their keys are the trial's lines).
HZ = ("settings", "240_hz"), ("settings", "180_hz"), ("settings", "120_hz")
STEP = {
    "close": "on_something = robot.close(effort_of(force))",
    "place": "placed, placed_at = robot.place(trial.object_id, trial.seed, pose)",
    "plan": "to_pre = robot.plan(reset_at, poses.pre_grasp, poses.quaternion, seen, plan_seed(trial))",
    "perceive": "seen = robot.perceive(placed_at)",
    "lift": 'robot.move(cartesian.lift(ik, q_closed), "while lifting", may_stop=True)',
    "to_pre": 'robot.move(to_pre, "to the pre-grasp", open_hand=True)',
    "approach": 'stopped = robot.move(approach, "on approach", guarded=True, may_stop=True)',
}
ARM_MOTION = "0.56 s a trial: the close 0.21, place 0.08, plan 0.06, perceive 0.06, each arm motion 0.04"
ARM_MOTION_FMT = ("{v[0]:.2f} s a trial: the close {v[1]:.2f}, place {v[2]:.2f}, plan {v[3]:.2f}, "
                  "perceive {v[4]:.2f}, each arm motion {v[5]:.2f}")
TIMELINE = "trial_timeline_quick_1robot.json"
AFTER = ("after_runs", 0, "runs"), ("after_runs", 1, "runs")
SOAK = "docs/results/soak/collect_5000_2robots_43487ea.json"
JUDGE = "docs/results/judge/one_trial_seed0_300.json"
PROFILE = TPUT + "profile_quick_1robot_render_cache.json"
ENGINES = TPUT + "engines.json"

FIGURES = [
    # README: the quick run (docs/results/quick)
    Figure(README, "M0 A 57%, M0 B 43%, M6 A 60%, M6 B 67%", QUICK + "evaluation.json",
           paths(("M0", "A", "success_rate"), ("M0", "B", "success_rate"), ("M6", "A", "success_rate"),
                 ("M6", "B", "success_rate")),
           "M0 A {v[0]:.0%}, M0 B {v[1]:.0%}, M6 A {v[2]:.0%}, M6 B {v[3]:.0%}"),
    Figure(README, "448 quasi-random", QUICK + "report.json", paths(("stages", 0, "trials")), "{v[0]} quasi-random"),
    *[Figure(README, "stages of 60 trials each", QUICK + "report.json", paths(("stages", k, "trials")),
             "stages of {v[0]} trials each") for k in range(1, 7)],
    Figure(README, "928 trials in all", QUICK + "report.json", paths(("trials",)), "{v[0]} trials in all"),
    Figure(README, "10.9 minutes from start to report", QUICK + "README.md"),
    Figure(README, "19.4% of its trials", QUICK + "report.json", paths(("stages", 0, "success_rate")),
           "{v[0]:.1%} of its trials"),
    Figure(README, "30 unpaired trials", QUICK + "evaluation.json", paths(("M0", "A", "trials")),
           "{v[0]} unpaired trials"),
    # README: the studies and ablations (docs/results)
    Figure(README, "+18.4 points above CASSL", "docs/results/study-study/report/study_summary.json",
           paths(("aggregate", "staged", "vs_cassl", "difference")), "{p[0]:+.1f} points above CASSL"),
    Figure(README, "toy scale: 28.0 s here", "docs/results/first_run/times.json", paths(("runs", 0, "seconds")),
           "toy scale: {v[0]:.1f} s here"),
    Figure(README, "the quick run took 352.9 s with one robot and 179.5 s with its default two, 0.51 of it",
           "docs/results/first_run/times.json",
           paths(("runs", 1, "seconds"), ("runs", 2, "seconds"), ("quick_default_over_one_robot",)),
           "the quick run took {v[0]:.1f} s with one robot and {v[1]:.1f} s with its default two, {v[2]:.2f} of it"),
    Figure(README, "the centre constant scores 79.4%", "docs/results/ceiling/ceiling.json",
           paths(("constant", "rate")), "the centre constant scores {p[0]:.1f}%"),
    Figure(README, "each object's best vector, chosen on its other placements, 89.4%",
           "docs/results/ceiling/ceiling.json", paths(("per_object_choice", "rate")),
           "each object's best vector, chosen on its other placements, {p[0]:.1f}%"),
    Figure(README, "1,960-trial batch", "docs/results/ablation/ablation.json",
           paths(("variants", "paper_batch", "seeds", "0", "timing", "examples")), "{v[0]:,}-trial batch"),
    Figure(README, "69.4-71.4% with three training seeds", "docs/results/ablation/ablation.json",  # seed 0: 71.1
           paths(("variants", "paper_batch", "seeds", "1", "evaluation", "rate"),
                 ("variants", "paper_batch", "seeds", "2", "evaluation", "rate")),
           "{p[0]:.1f}-{p[1]:.1f}% with three training seeds"),
    Figure(README, "2.51x as fast as the graph", ENGINES, paths(("batch", "speedup")),
           "{v[0]:.2f}x as fast as the graph"),
    # docs/benchmarks.md
    Figure(BENCH, "0.145 s median, 0.230 s p95", TPUT + "sim.json",
           paths(("one_trial", "median_s"), ("one_trial", "p95_s")), "{v[0]:.3f} s median, {v[1]:.3f} s p95"),
    Figure(BENCH, "20 ms median", TPUT + "sim.json", paths(("render_640x480", "median_s")), "{m[0]:.0f} ms median"),
    Figure(BENCH, "8 ms / 33 ms median", TPUT + "sim.json",
           paths(("transit_home_to_pre_grasp", "kinematic_median_s"),
                 ("transit_home_to_pre_grasp", "dynamic_median_s")),
           "{m[0]:.0f} ms / {m[1]:.0f} ms median"),
    Figure(BENCH, "CPU per trial 0.194 s, 0.197 s, 0.166 s", TPUT + "physics_step.json",
           tuple((*hz, "cpu_per_trial_mean_s") for hz in HZ), "CPU per trial {v[0]:.3f} s, {v[1]:.3f} s, {v[2]:.3f} s"),
    Figure(BENCH, "success 22.0% [18.2, 26.3], 20.0% [16.4, 24.2], 20.3% [16.6, 24.5]", TPUT + "physics_step.json",
           tuple(key for hz in HZ for key in ((*hz, "success", "rate"), (*hz, "success", "ci95", 0),
                                              (*hz, "success", "ci95", 1))),
           "success {p[0]:.1f}% [{p[1]:.1f}, {p[2]:.1f}], {p[3]:.1f}% [{p[4]:.1f}, {p[5]:.1f}], "
           "{p[6]:.1f}% [{p[7]:.1f}, {p[8]:.1f}]"),
    Figure(BENCH, "paired with 240 Hz: McNemar p = 0.36 (180 Hz) and p = 0.44 (120 Hz)", TPUT + "physics_step.json",
           paths(("paired_with_base", "180_hz", "mcnemar_p"), ("paired_with_base", "120_hz", "mcnemar_p")),
           "paired with 240 Hz: McNemar p = {v[0]:.2f} (180 Hz) and p = {v[1]:.2f} (120 Hz)"),
    Figure(BENCH, "86% and 85% of the trials keep their success", TPUT + "physics_step.json",
           paths(("paired_with_base", "180_hz", "same_success"), ("paired_with_base", "120_hz", "same_success")),
           "{p[0]:.0f}% and {p[1]:.0f}% of the trials keep their success"),
    Figure(BENCH, "graph 223.1 trials/min at 0.494 CPU-s a trial, in-process 560.6 at 0.210 (2.51x)", ENGINES,
           paths(("batch", "graph", "trials_per_min"), ("batch", "graph", "cpu_s_per_trial"),
                 ("batch", "local", "trials_per_min"), ("batch", "local", "cpu_s_per_trial"), ("batch", "speedup")),
           "graph {v[0]:.1f} trials/min at {v[1]:.3f} CPU-s a trial, in-process {v[2]:.1f} at {v[3]:.3f} "
           "({v[4]:.2f}x)"),
    Figure(BENCH, "graph 229.0 at 0.491, in-process 425.0 at 0.278 (1.86x)", ENGINES,
           paths(("greedy", "graph", "trials_per_min"), ("greedy", "graph", "cpu_s_per_trial"),
                 ("greedy", "local", "trials_per_min"), ("greedy", "local", "cpu_s_per_trial"), ("greedy", "speedup")),
           "graph {v[0]:.1f} at {v[1]:.3f}, in-process {v[2]:.1f} at {v[3]:.3f} ({v[4]:.2f}x)"),
    Figure(BENCH, "greedy: 300 compared, 0 differ", ENGINES,
           paths(("greedy", "outcomes", "compared"), ("greedy", "outcomes", "differ")),
           "greedy: {v[0]} compared, {v[1]} differ"),
    Figure(BENCH, "batch: 300 compared, 1 differs (trial 53", ENGINES,
           paths(("batch", "outcomes", "compared"), ("batch", "outcomes", "differ"),
                 ("batch", "outcomes", "differing_trials", 0)),
           "batch: {v[0]} compared, {v[1]} differs (trial {v[2]}"),
    Figure(BENCH, "rise prints as 0.0 and -0.0 cm", "docs/engines.md"),
    Figure(BENCH, "EST median 42 ms, p95 163 ms", "docs/perception_planner.md"),
    Figure(BENCH, "RRTConnect median 58 ms, p95 128 ms", "docs/perception_planner.md"),
    Figure(BENCH, "EST median 210, p95 673, max 1,133; RRTConnect median 193, max 398", "docs/perception_planner.md"),
    Figure(BENCH, "50-69 ms", "docs/learner.md"),
    Figure(BENCH, "1,270-1,370 img/s", "docs/learner.md"),
    Figure(BENCH, "zero loss at every rate tried up to 240 Hz", "docs/graph.md"),
    Figure(BENCH, "129 MB/s", "docs/graph.md"),
    Figure(BENCH, "one robot 112.5 and 114.5 trials/min, 0.691 and 0.681 CPU-s a trial (sim_world 0.419 and 0.398); "
                  "two robots 160.8 and 182.8 trials/min", TPUT + "graph_camera_queries.json",
           tuple((*run, "1", "trials_per_min") for run in AFTER)
           + tuple((*run, "1", "cpu_s_per_trial_total") for run in AFTER)
           + tuple((*run, "1", "cpu_s_per_trial", "sim_world") for run in AFTER)
           + tuple((*run, "2", "trials_per_min") for run in AFTER),
           "one robot {v[0]:.1f} and {v[1]:.1f} trials/min, {v[2]:.3f} and {v[3]:.3f} CPU-s a trial "
           "(sim_world {v[4]:.3f} and {v[5]:.3f}); two robots {v[6]:.1f} and {v[7]:.1f} trials/min"),
    Figure(BENCH, "1.54 a trial in the quick batch; 150 for the smoke run's 88 trials",
           TPUT + "graph_camera_queries.json",
           paths(("frames", "quick_1robot_per_trial", "after"), ("frames", "smoke_88_trials", "after")),
           "{v[0]:.2f} a trial in the quick batch; {v[1]} for the smoke run's 88 trials"),
    *[Figure(BENCH, ARM_MOTION, TPUT + TIMELINE,
             paths(("wall_s_per_trial",), *(("trial_steps", STEP[step], "s_per_trial")
                                            for step in ("close", "place", "plan", "perceive", motion))),
             ARM_MOTION_FMT) for motion in ("lift", "to_pre", "approach")],
    Figure(BENCH, "the sim thread: physics 35%, waiting for work 29%, rendering 14%, placements settling 10%",
           TPUT + TIMELINE,
           paths(*(("sim_thread", part, "share") for part in (
               "physics step", "paused: waiting for work", "render a frame",
               "scene command (placement and its settling)"))),
           "the sim thread: physics {v[0]:.0%}, waiting for work {v[1]:.0%}, rendering {v[2]:.0%}, "
           "placements settling {v[3]:.0%}"),
    Figure(BENCH, "sim_world 30.6 sampled CPU-s: physics 37%, placements settling 11%, rendering 17%; "
                  "perception 8.1, orchestrator 9.5, planner 3.9", PROFILE,
           paths(("nodes", "sim_world", "cpu_s"), ("nodes", "sim_world", "inclusive", "SimWorld.step"),
                 ("nodes", "sim_world", "inclusive", "SharedWorld.run_sim_calls"),
                 ("nodes", "sim_world", "inclusive", "HeadCamera.render"), ("nodes", "perception", "cpu_s"),
                 ("nodes", "orchestrator", "cpu_s"), ("nodes", "planner", "cpu_s")),
           "sim_world {v[0]:.1f} sampled CPU-s: physics {v[1]:.0%}, placements settling {v[2]:.0%}, "
           "rendering {v[3]:.0%}; perception {v[4]:.1f}, orchestrator {v[5]:.1f}, planner {v[6]:.1f}"),
    Figure(BENCH, "56 of 56 trials agree field by field (46 s quiet, 64 s loaded)",
           TPUT + "under_load_smoke_collect.json",
           paths(("loaded", "trials"), ("quiet", "trials"), ("quiet", "wall_s"), ("loaded", "wall_s")),
           "{v[0]} of {v[1]} trials agree field by field ({v[2]:.0f} s quiet, {v[3]:.0f} s loaded)"),
    Figure(BENCH, "100.0% [97.2, 100.0] agreement on 131 grasps (0 false successes, 0 false failures)", JUDGE,
           paths(("against_truth", "agreement"), ("against_truth", "wilson95", 0), ("against_truth", "wilson95", 1),
                 ("judged",), ("against_truth", "confusion", "false_success"),
                 ("against_truth", "confusion", "false_failure")),
           "{p[0]:.1f}% [{p[1]:.1f}, {p[2]:.1f}] agreement on {v[3]} grasps ({v[4]} false successes, {v[5]} false "
           "failures)"),
    *[Figure(BENCH, text, TPUT + f"graph_versions_0d4320f_4e803e9_{run}.json",
             paths(("after_over_before",), ("before", "trials_per_min"), ("after", "trials_per_min"),
                   ("before", "cpu_s_per_trial"), ("after", "cpu_s_per_trial"), ("outcomes", "compared"),
                   ("outcomes", "differ")),
             f"run {run}: " + "{v[0]:.3f} of the pace before ({v[1]:.1f} trials/min before, {v[2]:.1f} now; "
             "{v[3]:.3f} and {v[4]:.3f} CPU-s a trial), {v[5]} trials compared field by field, {v[6]} differ")
      for run, text in (("a", "run a: 0.976 of the pace before (327.2 trials/min before, 319.5 now; 0.335 and 0.343 "
                              "CPU-s a trial), 300 trials compared field by field, 0 differ"),
                        ("b", "run b: 0.997 of the pace before (359.6 trials/min before, 358.5 now; 0.302 and 0.303 "
                              "CPU-s a trial), 300 trials compared field by field, 0 differ"))],
    Figure(BENCH, "graph 23.9% [22.1, 25.8], in-process 23.9% [22.0, 25.8]; 1 and 0 discordant pairs, both p = 0; "
                  "2 of 2,000 trials differ in any field", TPUT + "engine_equivalence.json",
           paths(("success", "graph", "rate"), ("success", "graph", "ci95", 0), ("success", "graph", "ci95", 1),
                 ("success", "local", "rate"), ("success", "local", "ci95", 0), ("success", "local", "ci95", 1),
                 ("equivalence", "a_only"), ("equivalence", "b_only"), ("equivalence", "p_lower"),
                 ("equivalence", "p_upper"), ("differ",), ("trials",)),
           "graph {p[0]:.1f}% [{p[1]:.1f}, {p[2]:.1f}], in-process {p[3]:.1f}% [{p[4]:.1f}, {p[5]:.1f}]; {v[6]} and "
           "{v[7]} discordant pairs, both p = {v[8]:.0f}; {v[10]} of {v[11]:,} trials differ in any field"),
    Figure(BENCH, "answer 26.6 / 58.6 ms median (150 patches), 1.2 / 3.1 ms at the box's centre; the last stage's "
                  "training (4,777 examples) 21.7 / 54.4 s", TPUT + "policy_timing.json",
           paths(("models", "one network", "answer", "median_ms"), ("models", "ensemble of 3", "answer", "median_ms"),
                 ("models", "one network", "answer_centre", "median_ms"),
                 ("models", "ensemble of 3", "answer_centre", "median_ms"),
                 ("models", "one network", "stage_examples"), ("models", "one network", "stage_training_s"),
                 ("models", "ensemble of 3", "stage_training_s")),
           "answer {v[0]:.1f} / {v[1]:.1f} ms median (150 patches), {v[2]:.1f} / {v[3]:.1f} ms at the box's centre; "
           "the last stage's training ({v[4]:,} examples) {v[5]:.1f} / {v[6]:.1f} s"),
    Figure(BENCH, "5,012 trials in 36.7 min; 146.0 trials/min in the first tenth, 144.9 in the last", SOAK,
           paths(("trials",), ("minutes",), ("rate_first_tenth",), ("rate_last_tenth",)),
           "{v[0]:,} trials in {v[1]:.1f} min; {v[2]:.1f} trials/min in the first tenth, {v[3]:.1f} in the last"),
    Figure(BENCH, "growth at most 12.2 MB per 1,000 trials (perception_0), the orchestrator 0.101 CPU-s a trial", SOAK,
           paths(("nodes", "perception_0", "rss_mb_per_1000_trials"), ("nodes", "orchestrator", "cpu_s_per_trial")),
           "growth at most {v[0]:.1f} MB per 1,000 trials (perception_0), the orchestrator {v[1]:.3f} CPU-s a trial"),
    Figure(BENCH, "39.5, 38.5, 41.9 and 41.7 trials/min", "docs/results/hosts/quick_224.json",
           paths(*(("setups", setup, "trials_per_min") for setup in (
               "one_host", "two_hosts", "one_container", "two_containers"))),
           "{v[0]:.1f}, {v[1]:.1f}, {v[2]:.1f} and {v[3]:.1f} trials/min"),
    Figure(BENCH, "95.9 trials/min over the trials' own time (108.3 in the batch), 87.8 by the wall clock",
           QUICK + "report.json",
           paths(("timing", "rows", 3, "trials_per_minute"), ("timing", "rows", 0, "trials_per_minute"),
                 ("timing", "wall_clock_trials_per_minute")),
           "{v[0]:.1f} trials/min over the trials' own time ({v[1]:.1f} in the batch), {v[2]:.1f} by the wall clock"),
    Figure(BENCH, "10.9 minutes from start to report", QUICK + "README.md"),
]

# Figure-like tokens of the README that are no measurement: a confidence level.
NOT_MEASURED = {README: ["95% intervals"]}
README_FIGURE = re.compile(
    r"\d[\d,.]*\s?%|\d[\d,.]*(?:-\d[\d,.]*)?[- ](?:unpaired )?(?:trials?|minutes?|min|hours?|seconds?|s|ms|points|MB|"
    r"CPU-s|img/s)\b")
NUMBER = re.compile(r"(?<![\w.])\d[\d,]*(?:\.\d+)?")
DURATION = re.compile(r"\b(?:minutes?|min|hours?|seconds)\b|trials a minute|a minute\b|trials/min", re.IGNORECASE)
COMMENT = re.compile(r"(?:^|\s)#(.*)$")


def _flat(text: str) -> str:
    return " ".join(text.split())


@cache
def _page(path: str) -> str:
    return _flat((ROOT / path).read_text())


def _value(data, keys: tuple):
    for key in keys:
        data = data[key]
    return data


def _decimal(value):
    """A float as the decimal its JSON spells (115/400 is 0.2875, not 0.28749...), to be rounded half up."""
    return Decimal(repr(value)) if isinstance(value, float) else value


def _formatted(figure: Figure) -> str:
    data = json.loads((ROOT / figure.source).read_text())
    values = [_decimal(_value(data, keys)) for keys in figure.keys]
    with localcontext(rounding=ROUND_HALF_UP):
        return figure.fmt.format(v=values, p=[v * 100 for v in values], m=[v * 1000 for v in values])


def _id(figure: Figure) -> str:
    return f"{figure.doc}: {figure.text[:50]}"


@pytest.mark.parametrize("figure", FIGURES, ids=_id)
def test_the_page_quotes_the_figure(figure):
    assert figure.text in _page(figure.doc)


@pytest.mark.parametrize("figure", FIGURES, ids=_id)
def test_the_figure_is_its_sources(figure):
    if figure.keys:
        assert _formatted(figure) == figure.text
    else:
        assert figure.source.endswith(".md") and figure.text in _page(figure.source)


@pytest.mark.parametrize("figure", FIGURES, ids=_id)
def test_the_page_names_the_source(figure):
    relative = Path(figure.source).relative_to(Path(figure.doc).parent).as_posix()
    assert relative in _page(figure.doc)


def _covered(text: str, start: int, end: int, checked: list[str]) -> bool:
    for quoted in checked:
        at = text.find(quoted)
        while at >= 0:
            if at <= start and end <= at + len(quoted):
                return True
            at = text.find(quoted, at + 1)
    return False


def test_every_figure_of_the_readme_is_checked():
    text = _page(README)
    checked = [f.text for f in FIGURES if f.doc == README] + NOT_MEASURED[README]
    unchecked = [m.group() for m in README_FIGURE.finditer(text) if not _covered(text, *m.span(), checked)]
    assert unchecked == []


def _figure_cells() -> list[str]:
    rows = [line for line in (ROOT / BENCH).read_text().splitlines() if line.startswith("| ")]
    assert rows[0].split(" | ")[1] == "figure"
    return [row.split(" | ")[1] for row in rows[1:]]


def test_every_number_of_the_benchmark_table_is_checked():
    checked = [f.text for f in FIGURES if f.doc == BENCH]
    cells = _figure_cells()
    assert len(cells) >= 15
    unchecked = [(cell, m.group()) for cell in cells for m in NUMBER.finditer(cell)
                 if not _covered(cell, *m.span(), checked)]
    assert unchecked == []


def test_the_scans_see_figures():
    assert [m.group() for m in README_FIGURE.finditer("19.4% of 448 trials, 10.9 minutes, +18.4 points")] == [
        "19.4%", "448 trials", "10.9 minutes", "18.4 points"]
    assert _covered("a 12.2 MB b", 2, 6, ["12.2 MB"]) and not _covered("a 12.2 MB b", 2, 6, ["12.3 MB"])
    assert [m.group() for m in NUMBER.finditer("perception_0 1,000 trials at 0.101 s")] == ["1,000", "0.101"]


def test_the_readme_is_a_short_guide():
    assert len((ROOT / README).read_text().splitlines()) <= 200


def test_no_profile_comment_quotes_a_duration():
    found = []
    for profile in sorted((ROOT / "config" / "profiles").glob("*.yaml")):
        for number, line in enumerate(profile.read_text().splitlines(), 1):
            comment = COMMENT.search(line)
            if comment and DURATION.search(comment.group(1)):
                found.append(f"{profile.name}:{number}: {comment.group(1).strip()}")
    assert found == []
    assert DURATION.search("one replicate in about 45 minutes") and DURATION.search("at 60-70 trials a minute")
    assert not DURATION.search("448 quasi-random trials (Saltelli, 14 per base sample)")


def test_the_results_page_indexes_every_result():
    page = (ROOT / "docs" / "results" / "README.md").read_text()
    folders = sorted(p.name for p in (ROOT / "docs" / "results").iterdir() if p.is_dir())
    assert [name for name in folders if f"]({name}/" not in page] == []
