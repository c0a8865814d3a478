import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from cassl.bag.trials import read_records
from cassl.bag.typestore import cassl_typestore
from cassl_base.codes import LABELLED, TRIALS_TOPIC
from cassl_learner.datasets import (
    DatasetError,
    TrialDataset,
    build_dataset,
    concatenate,
    deduplicate,
    design_outcomes,
    record_from_message,
)

MSG = Path(__file__).resolve().parents[2] / "cassl_msgs" / "msg" / "GraspTrial.msg"
CROP = np.random.default_rng(0).integers(0, 255, (40, 50, 3), dtype=np.uint8)


def trial(store, session="s1", trial_id=0, success=True, outcome=0, design_row=-1, bins=(-1,) * 6, crop=CROP,
          yaw=0.0, probabilities=()):
    """A GraspTrial built with the typestore's classes, as a decoded bag message is."""
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=1, nanosec=0)
    header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="base_link")
    point = t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0)
    quaternion = t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
    pose = t["geometry_msgs/msg/Pose"](position=point, orientation=quaternion)
    roi = t["sensor_msgs/msg/RegionOfInterest"]
    image = t["sensor_msgs/msg/Image"](header=header, height=crop.shape[0], width=crop.shape[1], encoding="rgb8",
                                       is_bigendian=0, step=crop.shape[1] * 3, data=crop.ravel().copy())
    bbox = roi(x_offset=110, y_offset=210, height=20, width=30, do_rectify=False)
    detection = t["cassl_msgs/msg/DetectedObject"](id=0, bbox=bbox, mask_area=500, centroid=point, height_pc=0.8,
                                                   table_height=0.7)
    controls = t["cassl_msgs/msg/GraspControls"](theta=0.5, alpha=0.0, beta=0.1, height=0.5, mode=1, force=30.0,
                                                bins=np.array(bins, dtype=np.int16))
    return t["cassl_msgs/msg/GraspTrial"](
        header=header, session=session, trial_id=trial_id, phase=0, stage=0, dimension="", design_row=design_row,
        seed=7, object_id=f"obj{trial_id % 3}", object_pose=pose, detection=detection, object_crop=image,
        crop_roi=roi(x_offset=100, y_offset=200, height=40, width=50, do_rectify=False), patch_x=125, patch_y=220,
        controls=controls, sampling_rules=np.zeros(6, dtype=np.uint8), grasp_pose=pose, model_id="",
        probabilities=np.asarray(probabilities, dtype=np.float32),
        success=success, outcome=outcome, failure_detail="", perception_time=0.0, policy_time=0.0,
        planning_time=0.0, execution_time=0.0, total_time=0.0, robot="",
    )


def write_bag(path, messages, store):
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(TRIALS_TOPIC, "cassl_msgs/msg/GraspTrial", typestore=store)
        for i, m in enumerate(messages):
            writer.write(conn, 1_000 + i, store.serialize_cdr(m, "cassl_msgs/msg/GraspTrial"))


def test_record_from_message():
    store = cassl_typestore()
    r = record_from_message(trial(store, trial_id=4))
    assert r.key == ("s1", 4) and r.object_id == "obj1" and r.labelled
    np.testing.assert_array_equal(r.crop, CROP)
    assert r.crop_roi == (100, 200, 50, 40) and r.bbox == (110, 210, 30, 20) and r.patch == (125, 220)
    np.testing.assert_array_equal(r.bins, [11, 5, 5, 2, 1, 6])  # BIN_NONE filled from the values
    np.testing.assert_array_equal(record_from_message(trial(store, bins=(1, 2, 3, 4, 0, 5))).bins, [1, 2, 3, 4, 0, 5])
    audited = record_from_message(trial(store, yaw=-2.5, probabilities=np.linspace(0, 1, 68)))
    assert audited.object_yaw == pytest.approx(-2.5) and r.object_yaw == 0.0
    np.testing.assert_allclose(audited.probabilities, np.linspace(0, 1, 68), rtol=1e-6)
    assert len(r.probabilities) == 0


def test_bgr_and_bad_crops():
    store = cassl_typestore()
    m = trial(store)
    m.object_crop.encoding = "bgr8"
    np.testing.assert_array_equal(record_from_message(m).crop, CROP[:, :, ::-1])
    m.object_crop.encoding = "mono8"
    with pytest.raises(DatasetError, match="trial s1/0"):
        record_from_message(m)
    m = trial(store)
    m.object_crop.data = m.object_crop.data[:-3]
    with pytest.raises(DatasetError, match="does not match"):
        record_from_message(m)
    m = trial(store)
    m.controls.force = 80.0
    with pytest.raises(DatasetError, match="force: value 80.0 outside"):
        record_from_message(m)


def test_any_object_with_the_fields():
    store = cassl_typestore()
    m = trial(store)
    plain = SimpleNamespace(**{k: getattr(m, k) for k in m.__dataclass_fields__ if not k.isupper()})
    assert record_from_message(plain).same_as(record_from_message(m))


def test_overlapping_bags_lose_and_duplicate_nothing(tmp_path):
    store = cassl_typestore()
    write_bag(tmp_path / "a", [trial(store, trial_id=i, success=i % 2 == 0) for i in range(0, 6)], store)
    write_bag(tmp_path / "b", [trial(store, trial_id=i, success=i % 2 == 0) for i in range(4, 9)], store)
    write_bag(tmp_path / "c", [trial(store, session="s2", trial_id=0)], store)
    records = read_records([tmp_path / "b", tmp_path / "a", tmp_path / "c"])
    assert [r.key for r in records] == [("s1", i) for i in range(9)] + [("s2", 0)]
    assert [r.success for r in records[:9]] == [i % 2 == 0 for i in range(9)]
    assert len(read_records([tmp_path / "a"], typestore=store)) == 6


def test_conflicting_duplicates(tmp_path):
    store = cassl_typestore()
    write_bag(tmp_path / "a", [trial(store, trial_id=3, success=True)], store)
    write_bag(tmp_path / "b", [trial(store, trial_id=3, success=False, outcome=1)], store)
    with pytest.raises(DatasetError, match="trial s1/3 appears twice with different contents"):
        read_records([tmp_path / "a", tmp_path / "b"])


def test_design_outcomes_mark_unlabelled_rows():
    store = cassl_typestore()
    records = [record_from_message(trial(store, trial_id=i, design_row=i, success=i == 1, outcome=o))
               for i, o in enumerate([1, 0, 7, 3])]
    y = design_outcomes(records, 6)
    np.testing.assert_array_equal(y, [0.0, 1.0, np.nan, 0.0, np.nan, np.nan])  # 2 timed out, 4-5 missing
    with pytest.raises(DatasetError, match="design row 1 has more than one trial"):
        design_outcomes(records + records[1:2], 6)
    codes = {k: int(v) for k, v in re.findall(r"uint8 OUTCOME_(\w+)=(\d+)", MSG.read_text())}
    assert LABELLED == {codes[k] for k in ("SUCCESS", "MISSED", "SLIPPED", "COLLISION", "UNREACHABLE")}


def test_unreachable_trials_are_labelled_failures():
    store = cassl_typestore()
    records = [record_from_message(trial(store, trial_id=i, design_row=i, success=i == 0, outcome=o))
               for i, o in enumerate([0, 4, 5])]  # success, unreachable, plan failed
    assert [r.labelled for r in records] == [True, True, False]
    np.testing.assert_array_equal(design_outcomes(records, 3), [1.0, 0.0, np.nan])
    data = build_dataset(records, input_size=32)
    assert data.objects.tolist() == ["obj0", "obj1"]
    np.testing.assert_array_equal(data.success, [1.0, 0.0])


def test_build_dataset():
    store = cassl_typestore()
    records = deduplicate(record_from_message(trial(store, trial_id=i, success=i % 2 == 0, outcome=[0, 1, 5][i % 3]))
                          for i in range(6))
    data = build_dataset(records, input_size=32)
    assert len(data) == 4 and data.images.shape == (4, 32, 32, 3)  # plan failures left out
    # patch at (125, 220) is crop pixel (25, 20); side = max(30, 20) = 30 px, so crop pixels 10..39 x 5..34
    np.testing.assert_array_equal(build_dataset(records[:1], input_size=30).images[0], CROP[5:35, 10:40])
    assert data.digest() == build_dataset(records, input_size=32).digest() != data.subset(np.arange(3)).digest()
    both = concatenate([data, data])
    assert isinstance(both, TrialDataset) and len(both) == 8
    with pytest.raises(DatasetError, match="no labelled trials"):
        build_dataset([r for r in records if not r.labelled], input_size=32)
