"""numpy <-> sensor_msgs/Image for the encodings the graph uses (no cv_bridge: its PyPI port breaks on numpy 2),
and CameraInfo from intrinsics."""

from __future__ import annotations

import numpy as np

ENCODINGS: dict[str, tuple[np.dtype, int]] = {
    "rgb8": (np.dtype(np.uint8), 3),
    "bgr8": (np.dtype(np.uint8), 3),
    "mono8": (np.dtype(np.uint8), 1),
    "32FC1": (np.dtype("<f4"), 1),
    "16UC1": (np.dtype("<u2"), 1),
}


def to_image_msg(array: np.ndarray, encoding: str, frame_id: str = "", stamp=None):
    """Build a sensor_msgs/Image from an HxW or HxWxC array."""
    from sensor_msgs.msg import Image

    dtype, channels = _encoding(encoding)
    array = np.ascontiguousarray(array, dtype=dtype)
    if array.ndim != (2 if channels == 1 else 3) or (channels > 1 and array.shape[2] != channels):
        raise ValueError(f"array of shape {array.shape} does not fit encoding {encoding}")
    msg = Image()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(array.shape[0]), int(array.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = int(array.shape[1] * channels * dtype.itemsize)
    msg.data = array.tobytes()
    return msg


def from_image_msg(msg, expected_encoding: str | None = None) -> np.ndarray:
    """Return an Image message's pixels as an array (HxW for one channel, HxWxC otherwise).

    Works on rclpy messages and on rosbags-decoded ones. Raises ValueError for an empty image, an
    unexpected encoding, or a data size that does not match height, width and step.
    """
    if expected_encoding is not None and msg.encoding != expected_encoding:
        raise ValueError(f"expected a {expected_encoding} image, got '{msg.encoding}'")
    dtype, channels = _encoding(msg.encoding)
    if msg.height == 0 or msg.width == 0:
        raise ValueError("empty image (height or width is 0)")
    row = msg.width * channels * dtype.itemsize
    if msg.step < row or len(msg.data) != msg.step * msg.height:
        raise ValueError(
            f"image data of {len(msg.data)} bytes does not match {msg.height}x{msg.width} {msg.encoding}"
            f" with step {msg.step}"
        )
    if msg.is_bigendian:
        dtype = dtype.newbyteorder(">")
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    rows = buf.reshape(msg.height, msg.step)[:, :row]
    pixels = np.ascontiguousarray(rows).view(dtype).reshape(msg.height, msg.width, channels)
    return pixels[:, :, 0] if channels == 1 else pixels


def depth_metres(msg) -> np.ndarray:
    """A depth image in metres (float32, NaN where there is no reading): 32FC1 as the sim and Gazebo send it,
    or 16UC1 millimetres (0: no reading) as an OpenNI2 camera's depth_registered/image_raw (the Fetch's)."""
    if msg.encoding == "16UC1":
        mm = from_image_msg(msg)
        return np.where(mm > 0, mm.astype(np.float32) / 1000.0, np.float32(np.nan))
    return from_image_msg(msg, "32FC1")


def camera_info_msg(k: np.ndarray, width: int, height: int, frame_id: str, stamp=None):
    """sensor_msgs/CameraInfo of an undistorted pinhole camera with intrinsics K (3x3)."""
    from sensor_msgs.msg import CameraInfo

    info = CameraInfo(width=int(width), height=int(height), distortion_model="plumb_bob")
    if stamp is not None:
        info.header.stamp = stamp
    info.header.frame_id = frame_id
    info.d = [0.0] * 5
    info.k = [float(v) for v in np.asarray(k).flatten()]
    info.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    info.p = [info.k[0], 0.0, info.k[2], 0.0, 0.0, info.k[4], info.k[5], 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


def _encoding(encoding: str) -> tuple[np.dtype, int]:
    try:
        return ENCODINGS[encoding]
    except KeyError:
        raise ValueError(f"unsupported image encoding '{encoding}' (supported: {', '.join(ENCODINGS)})") from None
