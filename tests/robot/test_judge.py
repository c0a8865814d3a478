"""The judge without a simulator (cassl_base.judge) on depth images: an object lifted, one left in place
with a finger still on it, one hidden behind the raised hand, noise, no valid readings, bad input; the
object's pixels from its box over the head camera's view of the table."""

import numpy as np
import pytest

from cassl_base import description as rd
from cassl_base.camera import Camera, Intrinsics
from cassl_base.judge import JudgeConfig, judge, moved_share, object_mask

TABLE, TOP = 1.00, 0.94  # m from the camera: the table, and the top of a 6 cm object on it


def _scene(object_there: bool, occluder: float | None = None, noise: float = 0.0, seed: int = 0):
    """The object's mask and the depth before and after: the object still there or gone (the table shows),
    and optionally something (the lifted object, the hand) in front of half the mask at `occluder` m."""
    rng = np.random.default_rng(seed)
    mask = np.zeros((40, 40), bool)
    mask[10:30, 10:30] = True
    before = np.full(mask.shape, TABLE)
    before[mask] = TOP
    after = before.copy() if object_there else np.full(mask.shape, TABLE)
    if occluder is not None:
        after[10:20, :] = occluder
    return mask, before + rng.normal(0, noise, mask.shape), after + rng.normal(0, noise, mask.shape)


def test_an_object_held_and_gone_from_its_place_is_a_success():
    mask, before, after = _scene(object_there=False, noise=0.002)
    verdict = judge(2, moved_share(mask, before, after))
    assert verdict.success and verdict.moved == 1.0 and "2 finger" in verdict.detail


def test_an_object_still_in_place_is_a_failure_even_with_a_finger_on_it():
    mask, before, after = _scene(object_there=True, noise=0.002)  # sensor noise alone changes almost nothing
    moved = moved_share(mask, before, after)
    assert moved < 0.02 and not judge(1, moved).success


def test_no_finger_on_anything_is_a_failure_whatever_the_camera_sees():
    mask, before, after = _scene(object_there=False)
    verdict = judge(0, moved_share(mask, before, after))
    assert not verdict.success and verdict.detail == "no finger stopped on anything after the lift"


def test_the_lifted_object_in_front_of_its_place_counts_as_moved():
    mask, before, after = _scene(object_there=False, occluder=0.80)
    assert moved_share(mask, before, after) == 1.0
    mask, before, after = _scene(object_there=True, occluder=0.80)  # half hidden, half still the object
    assert moved_share(mask, before, after) == pytest.approx(0.5)
    assert judge(1, 0.5).success and not judge(1, 0.49).success  # the default moved_share is 0.5


def test_a_place_with_no_valid_reading_leaves_the_verdict_to_the_hand():
    mask, before, after = _scene(object_there=False)
    after[mask] = np.nan
    moved = moved_share(mask, before, after)
    assert np.isnan(moved) and judge(1, moved).success and not judge(0, moved).success


def test_bad_input_is_refused():
    mask, before, after = _scene(object_there=False)
    with pytest.raises(ValueError, match="differ"):
        moved_share(mask[:10], before, after)
    assert JudgeConfig(min_fingers=0).check() and JudgeConfig(moved_share=1.5).check() and not JudgeConfig().check()


def test_the_objects_pixels_are_those_of_its_box_standing_above_the_table():
    """The head camera over a table at 0.70 m with a 4 cm box on it: the mask is the box's top and sides, not
    the table around it in the detection's box, nor pixels without a reading."""
    i = Intrinsics()
    position, rotation = rd.camera_pose()
    camera = Camera(i.fx, i.fy, i.cx, i.cy, position, rotation)
    vs, us = np.indices((i.height, i.width), dtype=float)
    rays = np.stack([(us - i.cx) / i.fx, (vs - i.cy) / i.fy, np.ones_like(us)], axis=-1) @ rotation.T
    table = (0.70 - position[2]) / rays[..., 2]  # z-depth of the table plane along each pixel's ray
    top = (0.74 - position[2]) / rays[..., 2]
    on_table = camera.points(us, vs, table)
    inside = (np.abs(on_table[..., 0] - 0.65) < 0.03) & (np.abs(on_table[..., 1]) < 0.03)  # the box's footprint
    depth = np.where(inside, top, table).astype(np.float32)
    ys, xs = np.nonzero(inside)
    bbox = (xs.min() - 10, ys.min() - 10, xs.max() - xs.min() + 21, ys.max() - ys.min() + 21)  # with table around
    depth[ys[0], xs[0]] = np.nan
    mask = object_mask(depth, bbox, camera, 0.70)
    assert mask.sum() == inside.sum() - 1 and not (mask & ~inside).any()
