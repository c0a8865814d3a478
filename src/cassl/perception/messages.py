"""Perception's detections as cassl_msgs/DetectedObjects (messages as data; the node publishes them, the
in-process robot hands them to the trial)."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from sensor_msgs.msg import RegionOfInterest

from cassl.perception.detection import Detection
from cassl_msgs.msg import DetectedObject, DetectedObjects


def detected_objects(detections: list[Detection], stamp: Time) -> DetectedObjects:
    """One frame's detections (header: the frame's stamp, frame base_link; bboxes in image pixels)."""
    out = DetectedObjects()
    out.header.stamp, out.header.frame_id = stamp, "base_link"
    for i, d in enumerate(detections):
        x, y, w, h = d.bbox
        obj = DetectedObject(id=i, mask_area=d.mask_area, height_pc=d.height_pc, table_height=d.table_height)
        obj.bbox = RegionOfInterest(x_offset=x, y_offset=y, width=w, height=h)
        obj.centroid.x, obj.centroid.y, obj.centroid.z = d.centroid
        out.objects.append(obj)
    return out
