"""The sample run of bags/tiny_run: its bag reads, holds what the Foxglove layout shows, analyses to the run's own
indices and curriculum, and trains; the folder stays small."""
import json
import re
from collections import Counter
from pathlib import Path

import numpy as np
import torch
from rosbags.highlevel import AnyReader

from cassl.bag.trials import load_trials
from cassl.bag.typestore import cassl_typestore
from cassl.cli import main
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.image_conversion import from_image_msg
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.network import NetworkConfig

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "bags" / "tiny_run"
LAYOUT = ROOT / "docs" / "foxglove" / "cassl_layout.json"
MAX_BYTES = 20_000_000  # the committed run folder: bags and its small JSON and YAML files
BAG = RUN / "bags" / "run"


def test_the_bag_holds_every_trial_of_the_tiny_run():
    records = load_trials([BAG])
    assert {r.session for r in records} == {"tiny_run"} and len(records) == 112
    assert Counter(r.phase for r in records) == {0: 56, 1: 36, 3: 20}  # batch, 6 stages of 6, M0 and M6 on set B
    assert sorted(r.design_row for r in records if r.phase == 0) == list(range(56))
    assert all(r.crop.ndim == 3 and r.crop.size and r.bbox[2] > 0 for r in records)  # what the policy saw
    assert sum(r.success for r in records) == 33


def layout_topics(layout: dict) -> set[str]:
    """Every topic a Foxglove layout names: as a key (a panel's `topics`, an image's `annotations`) or a value
    (`imageTopic`, `topicPath`, a plot's message path `/topic.field`)."""
    found: set[str] = set()

    def walk(node) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                walk(key)
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)
        elif isinstance(node, str) and (match := re.match(r"/[A-Za-z_][\w/]*", node)):
            found.add(match.group().rstrip("/"))

    walk(layout)
    return found


def test_the_bag_holds_every_topic_the_foxglove_layout_shows():
    """Opened in Foxglove with docs/foxglove/cassl_layout.json every panel has messages: the robot model, its
    transforms (every frame the view's messages name among them), per trial the decision's image, its box and
    patch and the grasp's markers, and the trial records."""
    topics = layout_topics(json.loads(LAYOUT.read_text()))
    assert {"/robot_description", "/cassl/view/markers", "/cassl/view/image", "/cassl/view/image_markers",
            "/cassl/trials"} <= topics
    with AnyReader([BAG], default_typestore=cassl_typestore()) as reader:
        counts = Counter({c.topic: c.msgcount for c in reader.connections})
        assert all(counts[t] > 0 for t in topics | {"/tf", "/tf_static", "/robot_description"}), counts
        assert counts["/cassl/view/image"] == counts["/cassl/view/markers"] == counts[TRIALS_TOPIC] == 112
        frames, named = set(), set()
        wanted = ["/tf", "/tf_static", "/robot_description", "/cassl/view/image", "/cassl/view/markers"]
        for conn, _, raw in reader.messages(connections=[c for c in reader.connections if c.topic in wanted]):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic in ("/tf", "/tf_static"):
                frames |= {f for t in msg.transforms for f in (t.header.frame_id, t.child_frame_id)}
            elif conn.topic == "/robot_description":
                assert msg.data.lstrip().startswith("<?xml") and "<robot" in msg.data
            elif conn.topic == "/cassl/view/image":
                named.add(msg.header.frame_id)
            else:
                named |= {m.header.frame_id for m in msg.markers if m.header.frame_id}
    assert "base_link" in frames and named <= frames  # the layout follows base_link


def test_the_sample_folder_is_small_and_holds_no_checkpoints():
    files = [p for p in RUN.rglob("*") if p.is_file()]
    assert sum(p.stat().st_size for p in files) <= MAX_BYTES
    assert {p.suffix for p in files} <= {".mcap", ".yaml", ".json"}


def _bag_before_probabilities(path: Path, messages) -> str:
    """A bag of the given GraspTrial messages as a recorder of before GraspTrial.probabilities wrote them: the
    message definition without the field, each message serialized to it. Returns the definition it holds."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from cassl.bag.typestore import cassl_types, msg_dir

    text = (msg_dir() / "GraspTrial.msg").read_text()
    before = "\n".join(line for line in text.splitlines() if not line.startswith("float32[] probabilities"))
    assert before != text
    types = cassl_types()
    types.update(get_types_from_msg(before, "cassl_msgs/msg/GraspTrial"))
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(types)
    old = store.types["cassl_msgs/msg/GraspTrial"]
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(TRIALS_TOPIC, old.__msgtype__, typestore=store)
        for stamp, msg in messages:
            fields = {name: getattr(msg, name) for name in old.__dataclass_fields__}
            writer.write(conn, stamp, store.serialize_cdr(old(**fields), old.__msgtype__))
    return conn.msgdef.data


def test_bags_recorded_before_and_after_a_message_change_read_together(tmp_path):
    """A bag of GraspTrial as it was before its `probabilities` field beside the sample's (today's GraspTrial,
    with the policy's probabilities), as a run resumed after an upgrade leaves them: they read together, each
    with its own definition, in either order."""
    with AnyReader([BAG], default_typestore=cassl_typestore()) as reader:
        trials = [c for c in reader.connections if c.topic == TRIALS_TOPIC]
        assert "probabilities" in trials[0].msgdef.data
        chosen = []
        for conn, stamp, raw in reader.messages(connections=trials):
            msg = reader.deserialize(raw, conn.msgtype)
            if msg.phase == 3 and len(chosen) < 3:  # chosen by a model: today's records hold its probabilities
                msg.trial_id += 500
                chosen.append((stamp, msg))
    definition = _bag_before_probabilities(tmp_path / "old", chosen)
    assert "probabilities" not in definition
    for bags in ([BAG, tmp_path / "old"], [tmp_path / "old", BAG]):
        records = {r.trial_id: r for r in load_trials(bags)}
        assert len(records) == 115
        assert all(records[msg.trial_id].probabilities.size == 0 for _, msg in chosen)  # the old bag's
        assert all(records[msg.trial_id - 500].probabilities.size == 68 for _, msg in chosen)  # the sample's
        assert all(np.array_equal(records[msg.trial_id].crop, records[msg.trial_id - 500].crop) for _, msg in chosen)


def test_records_hold_their_crops_packed_and_give_back_the_bags_pixels():
    """A run keeps every record in memory (its data D): real crops are held in under a fifth of their bytes."""
    records = load_trials([BAG])
    raw = sum(r.crop.nbytes for r in records)
    packed = sum(len(vars(r)["_crop_packed"][1]) for r in records)
    assert packed < raw / 5
    with AnyReader([BAG], default_typestore=cassl_typestore()) as reader:
        first = next(reader.messages(connections=[c for c in reader.connections if c.topic == TRIALS_TOPIC]))
        msg = reader.deserialize(first[2], first[0].msgtype)
    mine = next(r for r in records if r.trial_id == msg.trial_id)
    assert np.array_equal(mine.crop, from_image_msg(msg.object_crop))


def test_analyze_gives_the_runs_indices_and_curriculum(tmp_path, capsys):
    out = tmp_path / "indices.json"
    assert main(["analyze", str(BAG), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"settings of run {RUN} (profile tiny): seed 0, design-n 4, source trials, session tiny_run" in printed
    report, indices = json.loads(out.read_text()), json.loads((RUN / "indices.json").read_text())
    curriculum = json.loads((RUN / "curriculum.json").read_text())
    assert report["trials"] == indices["design_rows"] == 56 and report["labelled"] == indices["labelled"]
    assert report["success_rate"] == indices["success_rate"]
    assert {k: report[k] for k in indices["trials"]} == indices["trials"]
    assert report["curriculum"]["order"] == curriculum["order"] == ["beta", "force", "alpha", "height", "mode", "theta"]
    assert report["curriculum"]["steps"] == curriculum["steps"]


def test_train_one_epoch_on_the_sample(tmp_path, capsys):
    torch.set_num_threads(2)
    out = tmp_path / "m6.pt"
    assert main(["train", str(BAG), "--out", str(out), "--epochs", "1", "--input-size", "32"]) == 0
    assert "training stage 6 on 92 labelled trials of 10 objects" in capsys.readouterr().out
    assert load_checkpoint(out, expect=NetworkConfig("compact", 32)).stage == 6
