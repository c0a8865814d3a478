"""numpy <-> sensor_msgs/Image round trips, the errors bad images give, depth in metres from either encoding."""

import numpy as np
import pytest
from sensor_msgs.msg import Image

from cassl_base.image_conversion import depth_metres, from_image_msg, to_image_msg


@pytest.mark.parametrize("encoding, array", [
    ("rgb8", np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)),
    ("mono8", np.arange(20, dtype=np.uint8).reshape(4, 5)),
    ("32FC1", np.linspace(0.3, 4.0, 20, dtype=np.float32).reshape(4, 5)),
    ("16UC1", np.arange(20, dtype=np.uint16).reshape(4, 5) * 1000),
])
def test_round_trip(encoding, array):
    msg = to_image_msg(array, encoding, "cam")
    assert (msg.height, msg.width, msg.encoding, msg.header.frame_id) == (4, 5, encoding, "cam")
    assert np.array_equal(from_image_msg(msg, encoding), array)


def test_padded_rows_are_cropped():
    msg = Image(height=2, width=2, encoding="mono8", step=4, data=bytes([1, 2, 0, 0, 3, 4, 0, 0]))
    assert from_image_msg(msg).tolist() == [[1, 2], [3, 4]]


@pytest.mark.parametrize("msg, message", [
    (Image(height=0, width=0, encoding="rgb8"), "empty image"),
    (Image(height=2, width=2, encoding="rgb8", step=6, data=bytes(5)), "does not match"),
    (Image(height=1, width=1, encoding="yuv422", step=2, data=bytes(2)), "unsupported image encoding"),
])
def test_bad_images_raise_clear_errors(msg, message):
    with pytest.raises(ValueError, match=message):
        from_image_msg(msg)


def test_wrong_encoding_is_rejected():
    with pytest.raises(ValueError, match="expected a rgb8 image, got '32FC1'"):
        from_image_msg(to_image_msg(np.zeros((2, 2), np.float32), "32FC1"), "rgb8")


def test_shape_must_fit_encoding():
    with pytest.raises(ValueError, match="does not fit encoding rgb8"):
        to_image_msg(np.zeros((2, 2), np.uint8), "rgb8")


def test_depth_comes_in_metres_from_float_metres_or_openni_millimetres():
    metres = np.array([[0.5, np.nan], [1.25, 2.0]], np.float32)
    assert np.array_equal(depth_metres(to_image_msg(metres, "32FC1")), metres, equal_nan=True)
    mm = np.array([[500, 0], [1250, 2000]], np.uint16)  # 0: no reading
    assert np.array_equal(depth_metres(to_image_msg(mm, "16UC1")), metres, equal_nan=True)
    with pytest.raises(ValueError, match="expected a 32FC1 image, got 'rgb8'"):
        depth_metres(to_image_msg(np.zeros((2, 2, 3), np.uint8), "rgb8"))
