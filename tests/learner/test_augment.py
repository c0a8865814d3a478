import math

import cv2
import numpy as np

from cassl.report.image_dependence import closing_yaw
from cassl_base.camera import Intrinsics
from cassl_base.description import camera_pose
from cassl_learner.augment import ALPHA, BETA, THETA, rotate_theta
from cassl_learner.controls import K


def bar_angle(image: np.ndarray) -> float:
    """Orientation of the bright bar in an image, counter-clockwise as displayed, modulo pi (second moments)."""
    ys, xs = np.nonzero(image[:, :, 0] > 128)
    x, y = xs - xs.mean(), -(ys - ys.mean())  # y up
    return 0.5 * math.atan2(2 * (x * y).mean(), (x * x).mean() - (y * y).mean()) % math.pi


def axial_gap(a: float, b: float) -> float:
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


def test_a_turned_patch_turns_its_content_and_theta_with_it():
    image = np.zeros((1, 64, 64, 3), dtype=np.uint8)
    cv2.line(image[0], (12, 32), (52, 32), (255, 255, 255), 5)  # horizontal: angle 0
    bins = np.array([[7, 3, 4, 2, 1, 9]])
    rng = np.random.default_rng(3)
    for _ in range(10):
        turned, shifted, mask = rotate_theta(image, bins, rng)
        k = (bins[0, THETA] - shifted[0, THETA]) % 20
        assert axial_gap(bar_angle(turned[0]), math.radians(18 * k)) < math.radians(4)
        # the closing direction turns by the same angle, the same way: the grasp keeps its place on the object
        assert axial_gap(closing_yaw([shifted[0, THETA]])[0] - closing_yaw([bins[0, THETA]])[0],
                         math.radians(18 * k)) < 1e-9
        assert (shifted[0, [i for i in range(K) if i != THETA]] == bins[0, [i for i in range(K) if i != THETA]]).all()
        assert mask[0, ALPHA] == mask[0, BETA] == (1.0 if k == 0 else 0.0)
        assert mask[0].sum() == (6 if k == 0 else 4)


def test_a_turn_about_the_vertical_is_counter_clockwise_in_the_head_cameras_image():
    """The augmentation's premise: an object turned by +phi about base_link z (counter-clockwise from above) looks
    turned counter-clockwise in the image as displayed."""
    position, rotation = camera_pose()
    camera = Intrinsics()
    centre = np.array([0.75, 0.0, 0.75])

    def image_angle(yaw: float) -> float:
        ends = centre + 0.05 * np.array([[math.cos(yaw), math.sin(yaw), 0.0], [-math.cos(yaw), -math.sin(yaw), 0.0]])
        (u0, v0), (u1, v1) = camera.project((ends - position) @ rotation)
        return math.atan2(-(v1 - v0), u1 - u0)

    for yaw in np.linspace(0.0, 2 * math.pi, 9)[:-1]:
        turn = (image_angle(yaw + 0.1) - image_angle(yaw) + math.pi) % (2 * math.pi) - math.pi
        assert 0.05 < turn < 0.25, (yaw, turn)
