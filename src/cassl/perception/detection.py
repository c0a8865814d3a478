"""Objects from a foreground mask: connected components (parts within `merge_gap` px joined), their 3-D
points in base_link, centroid, H_pc, and H_table from a plane fitted to the background (ROS-free).

H_table: the learned background's points above `table_min_z` are binned by height; the fullest bin seeds
a least-squares plane z = a x + b y + c over the points within `table_band` of it (refitted once), and
each object's H_table is that plane at its centroid. H_pc is the `top_percentile` of the heights of the
object's points, taken inside the mask eroded by `edge_erode` px (where depth edges are least reliable),
so a few noisy points do not set it.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from cassl_base.camera import Camera


@dataclass
class DetectionConfig:
    min_area: int = 150  # px
    min_points: int = 30  # valid depth readings an object needs
    merge_gap: int = 4  # px: mask parts this close are one object (thin parts can break a mask apart)
    top_percentile: float = 97.0
    edge_erode: int = 2  # px
    table_min_z: float = 0.3  # m, the table is above the floor by at least this
    table_band: float = 0.015  # m
    table_bin: float = 0.005  # m

    def check(self) -> str:
        if self.min_area < 1 or self.min_points < 1 or self.merge_gap < 0 or self.edge_erode < 0 \
                or not 50 <= self.top_percentile <= 100 or self.table_band <= 0 or self.table_bin <= 0:
            return ("min_area, min_points >= 1; merge_gap, edge_erode >= 0; top_percentile in [50, 100]; "
                    "table_band, table_bin > 0")
        return ""


@dataclass
class Detection:
    """One object: bbox (x, y, width, height) [px], mask area [px], centroid and heights in base_link [m]."""

    bbox: tuple[int, int, int, int]
    mask_area: int
    centroid: tuple[float, float, float]
    height_pc: float
    table_height: float
    mask: np.ndarray  # HxW bool


@dataclass(frozen=True)
class TablePlane:
    """z = a x + b y + c in base_link, with its inlier count."""

    a: float
    b: float
    c: float
    inliers: int

    def height_at(self, x: float, y: float) -> float:
        return self.a * x + self.b * y + self.c


def fit_table(points: np.ndarray, config: DetectionConfig) -> TablePlane | None:
    """The dominant horizontal surface among base_link points (N x 3, NaN rows ignored), or None."""
    p = points[np.isfinite(points).all(axis=1)]
    p = p[p[:, 2] > config.table_min_z]
    if len(p) < 100:
        return None
    edges = np.arange(p[:, 2].min(), p[:, 2].max() + 2 * config.table_bin, config.table_bin)
    counts, edges = np.histogram(p[:, 2], edges)
    k = int(np.argmax(counts))
    level = (edges[k] + edges[k + 1]) / 2
    plane = np.array([0.0, 0.0, level])
    for _ in range(2):
        predicted = p[:, :2] @ plane[:2] + plane[2]
        inliers = p[np.abs(p[:, 2] - predicted) < config.table_band]
        if len(inliers) < 100:
            return None
        design = np.column_stack([inliers[:, 0], inliers[:, 1], np.ones(len(inliers))])
        plane = np.linalg.lstsq(design, inliers[:, 2], rcond=None)[0]
    return TablePlane(float(plane[0]), float(plane[1]), float(plane[2]), len(inliers))


def detect(mask: np.ndarray, depth: np.ndarray, camera: Camera, table: TablePlane | None,
           config: DetectionConfig) -> list[Detection]:
    """Detections of a foreground mask, largest first (table_height NaN without a table plane)."""
    mask = mask.astype(np.uint8)
    grown = cv2.dilate(mask, _disc(config.merge_gap)) if config.merge_gap else mask
    count, labels = cv2.connectedComponents(grown, connectivity=8)
    labels[mask == 0] = 0
    out = []
    kernel = _disc(config.edge_erode)
    for label in range(1, count):
        component = labels == label
        area = int(component.sum())
        if area < config.min_area:
            continue
        x, y, w, h = cv2.boundingRect(component.astype(np.uint8))
        inner = cv2.erode(component.astype(np.uint8), kernel).astype(bool) if config.edge_erode else component
        if inner.sum() < config.min_points:
            inner = component
        points = _points(component, depth, camera)
        inner_points = _points(inner, depth, camera)
        if len(points) < config.min_points or len(inner_points) == 0:
            continue
        centroid = points.mean(axis=0)
        height_pc = float(np.percentile(inner_points[:, 2], config.top_percentile))
        table_height = table.height_at(centroid[0], centroid[1]) if table is not None else float("nan")
        out.append(Detection((x, y, w, h), area, tuple(float(v) for v in centroid), height_pc, table_height,
                             component))
    out.sort(key=lambda d: -d.mask_area)
    return out


def _disc(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def _points(mask: np.ndarray, depth: np.ndarray, camera: Camera) -> np.ndarray:
    vs, us = np.nonzero(mask & np.isfinite(depth))
    return camera.points(us.astype(np.float64), vs.astype(np.float64), depth[vs, us].astype(np.float64))
