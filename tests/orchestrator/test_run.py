"""`cassl run --profile smoke` through the multi-process graph: killed mid-stage (SIGKILL to the launcher's
process group), run again and stopped by SIGINT as a training starts, run again to the end; then its bags,
indices, curriculum, checkpoints and evaluation; and against it, a study on two robots with every kind of
node killed in turn, whose batch trials must each do what the one robot did.

One run serves both tests: the smoke experiment takes minutes here, and an uninterrupted run would only
repeat what the resumed one shows (every output is checked after the resume).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rosbags.highlevel import AnyReader  # noqa: E402

from cassl.bag.diff import diff_trials  # noqa: E402
from cassl.bag.typestore import cassl_typestore  # noqa: E402
from cassl.experiment.objects import object_splits  # noqa: E402
from cassl.experiment.plan import experiment_plan  # noqa: E402
from cassl.experiment.profile import load_profile  # noqa: E402
from cassl.experiment.study import Study, session_name  # noqa: E402
from cassl.launch.faults import FaultInjector  # noqa: E402
from cassl.launch.launcher import die_with_parent  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402
from cassl.ros_env import claim_domain_id, ros_environment  # noqa: E402
from cassl_base.codes import Phase  # noqa: E402
from cassl_learner.checkpoints import load_checkpoint  # noqa: E402

RUN_TIMEOUT = 900  # s for each launch
KILL_AT = re.compile(r"stage 2 \(\w+\): 1/\d+ trials")  # the first trial of stage 2 is done: kill mid-stage
TRAINING_STARTED = re.compile(r"training M(\d) on \d+ trials: started")


def _cassl_run(run_dir: Path, domain: int, env: dict, log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cassl.cli", "run", "--profile", "smoke", "--run-dir", str(run_dir),
                             "--domain-id", str(domain), "--robots", "1"], env=env, stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True, preexec_fn=die_with_parent)


class Launches(NamedTuple):
    """The smoke run's three launches: SIGKILLed in stage 2, SIGINTed in a training, run to the end."""
    run_dir: Path
    killed: str  # the first launch's output
    interrupted: str  # the second's
    interrupted_code: int
    last: str  # the third's
    code: int  # the third's exit code


def _wait_for_line(process: subprocess.Popen, log: Path, pattern: re.Pattern, timeout: float,
                   every: float = 0.5) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        if pattern.search(log.read_text()):
            return True
        time.sleep(every)
    return False


def _finish(process: subprocess.Popen) -> int:
    try:
        return process.wait(RUN_TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        return process.wait(30)


@pytest.fixture(scope="module")
def resumed_run(tmp_path_factory) -> Launches:
    """Killed (SIGKILL to the process group) in stage 2; run again and stopped with SIGINT (a Ctrl-C) as soon as
    a model's training starts; run again to the end."""
    root = tmp_path_factory.mktemp("orchestrator")
    run_dir = root / "smoke"
    domain, lock = claim_domain_id()
    env = ros_environment(domain, "LOCALHOST", root / "ros_logs")
    logs = [root / f"launch{i}.log" for i in range(3)]
    try:
        first = _cassl_run(run_dir, domain, env, logs[0])
        reached = _wait_for_line(first, logs[0], KILL_AT, RUN_TIMEOUT)
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
        first.wait(30)
        assert reached, logs[0].read_text()[-3000:]
        time.sleep(2)  # the nodes die with the launcher (PR_SET_PDEATHSIG)
        second = _cassl_run(run_dir, domain, env, logs[1])
        reached = _wait_for_line(second, logs[1], TRAINING_STARTED, RUN_TIMEOUT, every=0.02)
        if second.poll() is None:
            os.killpg(second.pid, signal.SIGINT)
        interrupted_code = _finish(second)
        assert reached, logs[1].read_text()[-3000:]
        code = _finish(_cassl_run(run_dir, domain, env, logs[2]))
        yield Launches(run_dir, logs[0].read_text(), logs[1].read_text(), interrupted_code, logs[2].read_text(), code)
    finally:
        lock.close()


def _trial_ids(bags: list[Path]) -> list[int]:
    ids = []
    for bag in bags:  # bag by bag, in recording order
        with AnyReader([bag], default_typestore=cassl_typestore()) as reader:
            connections = [c for c in reader.connections if c.topic == "/cassl/trials"]
            ids += [reader.deserialize(raw, c.msgtype).trial_id for c, _, raw in reader.messages(connections)]
    return ids


def test_run_records_every_trial_and_analyze_reproduces_its_indices(resumed_run, tmp_path):
    run_dir, log, code = resumed_run.run_dir, resumed_run.last, resumed_run.code
    assert code == 0, log[-4000:]
    profile = load_profile("smoke")
    plan = experiment_plan(profile, object_splits)
    bags = closed_bags(run_dir / "bags")
    assert _trial_ids(bags) == list(range(len(plan)))  # every trial, in order, none twice
    online = json.loads((run_dir / "indices.json").read_text())
    curriculum = json.loads((run_dir / "curriculum.json").read_text())
    assert sorted(curriculum["order"]) == sorted(online["trials"]["S1"])
    for stage in range(7):
        assert (run_dir / "checkpoints" / f"stage_{stage}.pt").is_file()
    evaluation = json.loads((run_dir / "evaluation.json").read_text())
    assert set(evaluation) == {"M0", "M6"}
    out = tmp_path / "offline.json"
    analyzed = subprocess.run([sys.executable, "-m", "cassl.cli", "analyze", *map(str, bags), "--design-n",
                               str(profile.sobol_n), "--seed", str(profile.seed), "--out", str(out)],
                              capture_output=True, text=True, timeout=300)
    assert analyzed.returncode == 0, analyzed.stderr
    offline = json.loads(out.read_text())
    assert {k: offline[k] for k in online["trials"]} == online["trials"]
    assert offline["curriculum"]["order"] == curriculum["order"]


def test_killed_run_resumes_without_losing_or_repeating_a_trial(resumed_run):
    run_dir, second, code = resumed_run.run_dir, resumed_run.interrupted, resumed_run.code
    assert code == 0, second[-4000:]
    assert (run_dir / "bags" / "run-recovered" / "metadata.yaml").is_file()  # the killed recorder's bag
    done = int(re.search(r"(\d+) already in the bags", second).group(1))
    profile = load_profile("smoke")
    plan = experiment_plan(profile, object_splits)
    stage2 = [t.trial_id for t in plan if t.phase == Phase.CURRICULUM and t.stage == 2]
    # killed in stage 2: its first trial was done, though its record may not have reached the disk, and on a fast
    # machine its last trial (of two) may be done and recorded before the SIGKILL lands (done counts records)
    assert stage2[0] <= done <= stage2[-1] + 1
    ids = _trial_ids(closed_bags(run_dir / "bags"))
    assert len(ids) == len(plan) and len(set(ids)) == len(ids)
    assert "training M1" not in second  # stage 1's model was reused, not trained again


def test_a_sigint_in_a_training_closes_the_bag_and_the_same_command_resumes(resumed_run):
    """Ctrl-C as a model's training starts: every node stops cleanly (exit 0), the bag is closed, no checkpoint
    is half written, and the next launch trains that model again if its training was cut, else goes on."""
    run = resumed_run
    assert run.interrupted_code == 0, run.interrupted[-4000:]
    stopped = re.findall(r"\[launch\] stopped (\w+) \(exit code (-?\d+)\)", run.interrupted)
    assert {name for name, _ in stopped} >= {"orchestrator", "recorder"} and {c for _, c in stopped} == {"0"}, stopped
    bag = run.run_dir / "bags" / re.search(r", bag bags/(\S+),", run.interrupted).group(1)
    assert (bag / "metadata.yaml").is_file() and not bag.with_name(f"{bag.name}-recovered").exists()  # closed
    stage = TRAINING_STARTED.search(run.interrupted).group(1)
    cut = not re.search(rf"training M{stage} on \d+ trials: done", run.interrupted)
    assert bool(re.search(rf"training M{stage} on \d+ trials: started", run.last)) == cut
    assert not list((run.run_dir / "checkpoints").glob("*.tmp"))
    for k in range(7):
        load_checkpoint(run.run_dir / "checkpoints" / f"stage_{k}.pt")  # whole: it loads


def test_evaluate_runs_a_checkpoint_on_the_profile_test_sets(resumed_run, tmp_path):
    run_dir, code = resumed_run.run_dir, resumed_run.code
    assert code == 0
    out = tmp_path / "evaluate"
    domain, lock = claim_domain_id()
    try:
        checkpoint = run_dir / "checkpoints" / "stage_6.pt"
        done = subprocess.run([sys.executable, "-m", "cassl.cli", "evaluate", str(checkpoint),
                               "--profile", "smoke", "--run-dir", str(out), "--domain-id", str(domain),
                               "--robots", "1"],
                              env=ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs"), capture_output=True,
                              text=True, timeout=RUN_TIMEOUT, start_new_session=True, preexec_fn=die_with_parent)
    finally:
        lock.close()
    assert done.returncode == 0, done.stdout[-3000:]
    profile = load_profile("smoke")
    plan = experiment_plan(profile, object_splits, eval_stages=(6,))
    expected = [t.trial_id for t in plan if t.phase == Phase.EVALUATION]
    assert _trial_ids(closed_bags(out / "bags")) == expected  # Set B: 10 objects x 1 trial, greedy with M6
    evaluation = json.loads((out / "evaluation.json").read_text())
    assert set(evaluation) == {"M6"} and evaluation["M6"]["B"]["trials"] == len(expected)


VIEW_SCHEMAS = {"/robot_description": "std_msgs/msg/String", "/tf_static": "tf2_msgs/msg/TFMessage",
                "/tf": "tf2_msgs/msg/TFMessage", "/cassl/view/image": "sensor_msgs/msg/CompressedImage",
                "/cassl/view/image_markers": "visualization_msgs/msg/ImageMarker",
                "/cassl/view/markers": "visualization_msgs/msg/MarkerArray",
                "/head_camera/rgb/camera_info": "sensor_msgs/msg/CameraInfo"}


def test_its_bag_opens_in_foxglove_with_the_camera_the_robot_and_the_grasp(resumed_run):
    """Read with mcap's own reader and decoder (not rosbags): the schemas Foxglove's panels take, a /tf tree
    rooted at base_link that holds every link of /robot_description, and per trial that saw the object its
    frame (a 640x480 JPEG) with the box drawn on it at the frame's stamp, and its grasp markers; the layout in
    docs/foxglove names only topics the bag has."""
    import xml.etree.ElementTree as ET

    import cv2
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (path,) = closed_bags(resumed_run.run_dir / "bags", [])[-1].glob("*.mcap")
    schemas, got = {}, {topic: [] for topic in [*VIEW_SCHEMAS, "/cassl/trials"]}
    with path.open("rb") as f:
        for schema, channel, _, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            schemas[channel.topic] = schema.name
            if channel.topic in got:
                got[channel.topic].append(msg)
    assert {t: schemas.get(t) for t in VIEW_SCHEMAS} == VIEW_SCHEMAS
    links = {el.get("name") for el in ET.fromstring(got["/robot_description"][0].data).iter("link")}
    parent = {t.child_frame_id: t.header.frame_id for m in got["/tf_static"] + got["/tf"] for t in m.transforms}
    assert set(parent) | {"base_link"} == links
    for link in links:  # every link reaches the root
        for _ in range(len(links)):
            link = parent.get(link, link)
        assert link == "base_link"
    seen = [t for t in got["/cassl/trials"] if t.object_crop.width > 1]
    images, annotations = got["/cassl/view/image"], got["/cassl/view/image_markers"]
    assert len(images) == len(annotations) == len(seen) > 0 and len(got["/cassl/view/markers"]) == \
        len(got["/cassl/trials"])
    frame = cv2.imdecode(np.frombuffer(bytes(images[0].data), np.uint8), cv2.IMREAD_COLOR)
    assert images[0].format == "jpeg" and frame.shape == (480, 640, 3)
    assert [(a.header.stamp.sec, a.header.stamp.nanosec) for a in annotations] == \
        [(i.header.stamp.sec, i.header.stamp.nanosec) for i in images]
    box = seen[0].detection.bbox
    assert (annotations[0].points[0].x, annotations[0].points[0].y) == (box.x_offset, box.y_offset)
    last = got["/cassl/view/markers"][-1].markers
    assert {m.header.frame_id for m in last if m.action == 0} == {"base_link"}  # ADD (a DELETE names no frame)
    assert f"trial {got['/cassl/trials'][-1].trial_id}:" in last[-1].text
    layout = json.loads((Path(__file__).parents[2] / "docs" / "foxglove" / "cassl_layout.json").read_text())
    named = set(re.findall(r'"(/[a-z_/]+)', json.dumps(layout)))
    assert named <= set(schemas), named - set(schemas)


def _records(bags: list[Path]) -> list:
    with AnyReader(bags, default_typestore=cassl_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == "/cassl/trials"]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections)]


def _same(a, b) -> bool:
    """Whether two records of a trial saw and did the same: the same object, detection box, patch, controls,
    outcome (and the judge's rise for a slip); heights and the grasp pose equal to 10 micrometres (a
    respawned perception's table fit can differ in the seventh digit)."""
    return not _differences(a, b)


def _differences(a, b) -> list[str]:
    """What differs between two records of a trial (see _same), as 'field: a != b'."""
    def exact(m) -> dict:
        box, c = m.detection.bbox, m.controls
        return {"object": m.object_id, "bbox": (box.x_offset, box.y_offset, box.width, box.height),
                "patch": (m.patch_x, m.patch_y), "controls": (c.theta, c.alpha, c.beta, c.height, c.mode, c.force),
                "outcome": m.outcome, "slip": m.failure_detail if m.outcome == 2 else ""}

    def metric(m) -> dict:
        g = m.grasp_pose.position
        return {"height_pc": m.detection.height_pc, "table_height": m.detection.table_height,
                "grasp": np.array([g.x, g.y, g.z])}

    ea, eb, ma, mb = exact(a), exact(b), metric(a), metric(b)
    return ([f"{k}: {ea[k]} != {eb[k]}" for k in ea if ea[k] != eb[k]] +
            [f"{k}: {ma[k]} != {mb[k]}" for k in ma if not np.allclose(ma[k], mb[k], rtol=0, atol=1e-5)])


FAULT_VICTIMS = ("sim_world_0", "perception_1", "planner_0", "policy_server", "recorder", "orchestrator")  # each kind


def test_the_in_process_engine_runs_the_graphs_trials_field_by_field(resumed_run, tmp_path):
    """`cassl run --profile smoke --engine local --workers 2`: every trial of the (killed and resumed) graph run,
    training included, does the same in-process (`cassl bag diff`: every field but times, stamps, session and
    robot)."""
    assert resumed_run.code == 0
    log = tmp_path / "local.log"
    with log.open("w") as out:
        code = subprocess.run([sys.executable, "-m", "cassl.cli", "run", "--profile", "smoke", "--engine", "local",
                               "--workers", "2", "--run-dir", str(tmp_path / "local")], stdout=out,
                              stderr=subprocess.STDOUT, timeout=RUN_TIMEOUT).returncode
    assert code == 0, log.read_text()[-3000:]
    assert diff_trials(closed_bags(resumed_run.run_dir / "bags"), closed_bags(tmp_path / "local" / "bags")) == []


def test_a_study_with_a_node_killed_every_few_trials_records_every_trial_once_as_undisturbed(resumed_run, tmp_path):
    """`cassl study --profile smoke --methods cassl --robots 2` while every kind of node is SIGKILLed in turn,
    one every 14 trials: it finishes with exit 0, every planned trial of each session is in the bags exactly
    once, each batch trial did what it did in the undisturbed one-robot run, on whichever robot and after
    whichever kill (a trial depends on its plan entry alone; so the indices and the curriculum are the same),
    every model is evaluated on the same placements and the study's report is written."""
    run_dir, code = resumed_run.run_dir, resumed_run.code
    assert code == 0
    folder, log = tmp_path / "study", tmp_path / "study.log"
    domain, lock = claim_domain_id()
    env = ros_environment(domain, "LOCALHOST", tmp_path / "ros_logs")
    command = [sys.executable, "-m", "cassl.cli", "study", "--profile", "smoke", "--methods", "cassl", "--seeds", "0",
               "--engine", "graph", "--robots", "2", "--run-dir", str(folder), "--domain-id", str(domain)]
    try:
        with FaultInjector(log, FAULT_VICTIMS, every=14, kills=len(FAULT_VICTIMS)) as faults:
            process = subprocess.Popen(command, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT,
                                       start_new_session=True, preexec_fn=die_with_parent)
            try:
                code = process.wait(RUN_TIMEOUT)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                code = process.wait(30)
    finally:
        lock.close()
    text = log.read_text()
    assert code == 0, text[-4000:]
    assert [k[0] for k in faults.killed] == list(FAULT_VICTIMS), faults.killed
    assert text.count("launching the graph again to resume") == 2  # the recorder's and the orchestrator's kill
    assert "restarted during it; running it again" in text
    study = Study(load_profile("smoke"), ("cassl",), (0,), folder, None, {}, lambda *a: None, object_splits)
    plan = study.plans[0]
    records = _records(closed_bags(folder / "bags"))
    keys = Counter((m.session, m.trial_id) for m in records)
    assert max(keys.values()) == 1
    assert Counter(s for s, _ in keys) == {session_name(0, u): plan.trials(u) for u in ("batch", "cassl")}
    undisturbed = {m.trial_id: m for m in _records(closed_bags(run_dir / "bags")) if m.phase == Phase.SENSITIVITY}
    batch = [m for m in records if m.session == session_name(0, "batch") and m.phase == Phase.SENSITIVITY]
    assert len(batch) == len(undisturbed)
    assert {m.robot for m in batch} == {"/robot_0", "/robot_1"} and {m.robot for m in undisturbed.values()} == {""}
    differ = {(m.trial_id, m.robot): _differences(m, undisturbed[m.trial_id]) for m in batch
              if not _same(m, undisturbed[m.trial_id])}
    assert not differ, (differ, faults.killed)
    indices = json.loads((folder / "seed_0" / "indices.json").read_text())
    assert indices["trials"] == json.loads((run_dir / "indices.json").read_text())["trials"]
    assert (json.loads((folder / "seed_0" / "cassl" / "curriculum.json").read_text())["order"] ==
            json.loads((run_dir / "curriculum.json").read_text())["order"])
    out = tmp_path / "offline.json"  # `cassl analyze` on the study's bags gives the replicate's indices
    analyzed = subprocess.run([sys.executable, "-m", "cassl.cli", "analyze", *map(str, closed_bags(folder / "bags")),
                               "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert analyzed.returncode == 0, analyzed.stderr
    assert "session seed_0/batch" in analyzed.stdout
    offline = json.loads(out.read_text())
    assert {k: offline[k] for k in indices["trials"]} == indices["trials"]
    results = json.loads((folder / "seed_0" / "results.json").read_text())
    final = results["methods"]["cassl"]["models"]["M6"]["sets"]
    assert {s: v["index"] for s, v in final.items()} == {s: v["index"] for s, v in results["M0"]["sets"].items()}
    assert "Table III analogue" in (folder / "report" / "report.md").read_text()
