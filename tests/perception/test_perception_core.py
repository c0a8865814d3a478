"""Perception core against the sim's ground truth (segmentation and clean depth), depth noise on."""

import numpy as np
import pytest
from scenes import background_frames, iou, place_scene, sim_camera, truths

from cassl.perception.pipeline import Perception, draw
from cassl_base.workcell import TABLE_HEIGHT
from cassl_sim.world import SimWorld

SCENES = 20


@pytest.fixture(scope="module")
def world():
    w = SimWorld(seed=7)
    yield w
    w.close()


@pytest.fixture(scope="module")
def perception(world):
    world.clear_objects()
    p = Perception(sim_camera(world))
    for frame in background_frames(world):
        p.learn(frame.rgb, frame.depth)
    assert p.ready
    return p


def _scene(world, seed: int, count: int = 1):
    bodies = place_scene(world, np.random.default_rng(seed), count)
    noisy = world.render(noise=True)
    return noisy, truths(world, world.render(noise=False, with_segmentation=True), bodies)


def test_table_plane_is_found(perception):
    assert perception.table is not None
    assert abs(perception.table.height_at(0.65, 0.0) - TABLE_HEIGHT) < 0.002
    assert abs(perception.table.a) < 0.01 and abs(perception.table.b) < 0.01


def test_bbox_and_height_match_ground_truth_over_seeded_scenes(world, perception):
    ious, height_errors = [], []
    for seed in range(SCENES):
        frame, (truth,) = _scene(world, seed)
        detections = perception.process(frame.rgb, frame.depth)
        assert len(detections) == 1, f"scene {seed}: {len(detections)} detections"
        d = detections[0]
        ious.append(iou(d.bbox, truth.bbox))
        height_errors.append(abs(d.height_pc - truth.top))
        assert abs(d.table_height - TABLE_HEIGHT) < 0.003
        assert abs(d.mask_area - truth.area) < 0.3 * truth.area
        assert d.centroid[2] < d.height_pc and d.table_height < d.height_pc
    assert np.median(ious) >= 0.8 and np.mean(np.array(ious) >= 0.8) >= 0.8, ious
    assert np.median(height_errors) <= 0.015, height_errors


def test_no_detection_on_the_empty_table_under_noise_and_lighting(world, perception):
    world.clear_objects()
    for gain in (1.0, 0.6, 1.4):
        frame = world.render(noise=True)
        rgb = np.clip(frame.rgb * gain, 0, 255).astype(np.uint8)
        assert perception.process(rgb, frame.depth) == []


def test_two_separated_objects_give_two_detections(world, perception):
    for seed in range(100, 105):
        frame, gt = _scene(world, seed, count=2)
        detections = perception.process(frame.rgb, frame.depth)
        assert len(detections) == 2, f"scene {seed}"
        for truth in gt:
            assert max(iou(d.bbox, truth.bbox) for d in detections) >= 0.8


def test_lighting_changes_keep_the_detection(world, perception):
    frame, (truth,) = _scene(world, 200)
    ramp = np.linspace(0.8, 1.2, frame.rgb.shape[1])[None, :, None]
    for rgb in (frame.rgb * 0.65, frame.rgb * 1.35, frame.rgb * ramp):
        detections = perception.process(np.clip(rgb, 0, 255).astype(np.uint8), frame.depth)
        assert len(detections) == 1 and iou(detections[0].bbox, truth.bbox) >= 0.8


def test_moved_camera_needs_relearning_and_relearning_works(world):
    world.clear_objects()
    p = Perception(sim_camera(world))
    for frame in background_frames(world):
        p.learn(frame.rgb, frame.depth)

    def moved(frame):  # the view shifted by 25 px, as after a head or base move
        return np.roll(frame.rgb, 25, axis=0), np.roll(frame.depth, 25, axis=0)

    rgb, depth = moved(world.render(noise=True))
    assert len(p.process(rgb, depth)) > 0  # the old background no longer fits
    p.relearn()
    assert not p.ready
    for frame in background_frames(world):
        p.learn(*moved(frame))
    rgb, depth = moved(world.render(noise=True))
    assert p.process(rgb, depth) == []


def test_debug_drawing_marks_detections(world, perception):
    frame, _ = _scene(world, 300)
    detections = perception.process(frame.rgb, frame.depth)
    image = draw(frame.rgb, detections)
    assert image.shape == frame.rgb.shape and image.dtype == np.uint8
    x, y, w, h = detections[0].bbox
    assert not np.array_equal(image[y:y + h, x:x + w], frame.rgb[y:y + h, x:x + w])
