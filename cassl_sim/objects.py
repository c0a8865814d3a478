"""Object library with fixed splits: training pool, Set A (seen), Set B and Set C (novel) (ROS-free).

Sources install offline with pybullet: pybullet_data's 1000 procedurally generated objects
(`random_urdfs/NNN`, ids "rand_NNN") and a few primitive shapes of our own ("box_*", "cyl_*").
Every object gets deterministic physical properties from its id (never from a run's seed): a scale that
brings its largest extent to 5-13 cm (what a 3-finger hand with a ~16 cm opening grasps), a mass from its
bounding volume, and a friction coefficient in 0.4-1.0. Objects whose smallest scaled extent is under
2.5 cm (flat sheets the hand cannot pick up) are left out of the library.

Splits (fixed; see docs/sim.md):
- Set A (10, seen in training): the first 10 eligible of rand_000, rand_010, rand_020, ..., rand_890.
- Set B (10, novel): the first 10 eligible of rand_900..rand_949.
- Set C (20, novel): the first 20 eligible of rand_950..rand_999.
- Training pool: every eligible rand_000..rand_899 (it contains Set A) plus the primitives.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pybullet_data

RANDOM_DIR = Path(pybullet_data.getDataPath()) / "random_urdfs"
URDF_MESH_SCALE = 0.015  # the scale every random_urdfs file applies to its mesh
SIZE_RANGE = (0.05, 0.13)  # largest extent after scaling [m]
MIN_THICKNESS = 0.025
FRICTION_RANGE = (0.4, 1.0)
DENSITY = 700.0  # kg/m^3 applied to half the bounding-box volume
MASS_RANGE = (0.05, 0.8)
SPINNING_FRICTION = 0.02


@dataclass(frozen=True)
class ObjectSpec:
    """One object: where its shape comes from and its physical properties."""

    object_id: str
    kind: str  # "mesh", "box" or "cylinder"
    extents: tuple[float, float, float]  # scaled bounding box [m]
    mass: float  # kg
    friction: float  # lateral friction coefficient (the fingers' is 1, bullet multiplies them)
    urdf: str = ""  # mesh objects: the URDF to load
    scale: float = 1.0  # globalScaling applied to the URDF
    rgba: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)


def _props(object_id: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(object_id.encode()))


def _mass(extents: tuple[float, float, float]) -> float:
    return float(np.clip(DENSITY * 0.5 * extents[0] * extents[1] * extents[2], *MASS_RANGE))


@lru_cache(maxsize=None)
def _mesh_vertices(index: int) -> np.ndarray:
    """Vertices of random object `index` in its link frame at the URDF's own scale [m]."""
    path = RANDOM_DIR / f"{index:03d}" / f"{index:03d}.obj"
    with open(path) as fh:
        verts = np.array([line.split()[1:4] for line in fh if line.startswith("v ")], dtype=float)
    return verts.reshape(-1, 3) * URDF_MESH_SCALE


def _mesh_extents(index: int) -> tuple[float, float, float] | None:
    verts = _mesh_vertices(index)
    if verts.size == 0 or not np.isfinite(verts).all():
        return None
    ext = verts.max(0) - verts.min(0)
    return float(ext[0]), float(ext[1]), float(ext[2])


def vertices(spec: ObjectSpec) -> np.ndarray:
    """Points on the object's hull in its body frame (n x 3) [m], for tight bounding boxes."""
    if spec.kind == "mesh":
        return _mesh_vertices(int(spec.object_id[5:])) * spec.scale
    x, y, z = (e / 2 for e in spec.extents)
    if spec.kind == "box":
        return np.array([[sx * x, sy * y, sz * z] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ring = np.stack([x * np.cos(a), x * np.sin(a)], 1)
    return np.vstack([np.column_stack([ring, np.full(24, -z)]), np.column_stack([ring, np.full(24, z)])])


@lru_cache(maxsize=None)
def random_object(index: int) -> ObjectSpec | None:
    """Spec of pybullet_data's random object `index`, or None when it is not eligible."""
    ext = _mesh_extents(index)
    if ext is None or max(ext) <= 0:
        return None
    object_id = f"rand_{index:03d}"
    rng = _props(object_id)
    scale = float(rng.uniform(*SIZE_RANGE)) / max(ext)
    scaled = tuple(e * scale for e in ext)
    if min(scaled) < MIN_THICKNESS:
        return None
    rgba = (*(float(c) for c in rng.uniform(0.15, 0.95, 3)), 1.0)
    return ObjectSpec(object_id, "mesh", scaled, _mass(scaled), float(rng.uniform(*FRICTION_RANGE)),
                      str(RANDOM_DIR / f"{index:03d}" / f"{index:03d}.urdf"), scale, rgba)


def primitive(object_id: str, kind: str, extents: tuple[float, float, float], mass: float | None = None,
              friction: float | None = None, rgba: tuple[float, float, float, float] = (0.85, 0.55, 0.15, 1.0)
              ) -> ObjectSpec:
    """A box (extents x, y, z) or an upright cylinder (extents diameter, diameter, height)."""
    rng = _props(object_id)
    return ObjectSpec(object_id, kind, extents, _mass(extents) if mass is None else mass,
                      float(rng.uniform(*FRICTION_RANGE)) if friction is None else friction, rgba=rgba)


PRIMITIVES: tuple[ObjectSpec, ...] = (
    primitive("box_06x04x08", "box", (0.06, 0.04, 0.08)),
    primitive("box_10x05x05", "box", (0.10, 0.05, 0.05)),
    primitive("box_05x05x05", "box", (0.05, 0.05, 0.05)),
    primitive("box_12x03x03", "box", (0.12, 0.03, 0.03)),
    primitive("cyl_06x10", "cylinder", (0.06, 0.06, 0.10)),
    primitive("cyl_04x08", "cylinder", (0.04, 0.04, 0.08)),
    primitive("cyl_08x05", "cylinder", (0.08, 0.08, 0.05)),
)


def _first_eligible(indices: range, count: int) -> tuple[str, ...]:
    out = [s.object_id for s in (random_object(i) for i in indices) if s is not None]
    if len(out) < count:
        raise RuntimeError(f"only {len(out)} eligible objects in {indices}")
    return tuple(out[:count])


@lru_cache(maxsize=None)
def splits() -> dict[str, tuple[str, ...]]:
    """The fixed splits: 'train', 'set_a', 'set_b', 'set_c' (object ids)."""
    train = tuple(s.object_id for s in (random_object(i) for i in range(900)) if s is not None)
    return {
        "train": train + tuple(p.object_id for p in PRIMITIVES),
        "set_a": _first_eligible(range(0, 900, 10), 10),
        "set_b": _first_eligible(range(900, 950), 10),
        "set_c": _first_eligible(range(950, 1000), 20),
    }


def get(object_id: str) -> ObjectSpec:
    """The spec of a library object by id (KeyError for an unknown or ineligible one)."""
    for prim in PRIMITIVES:
        if prim.object_id == object_id:
            return prim
    if object_id.startswith("rand_") and object_id[5:].isdigit():
        spec = random_object(int(object_id[5:]))
        if spec is not None:
            return spec
    raise KeyError(f"unknown object '{object_id}'")


def spawn(pb, spec: ObjectSpec, position, orientation) -> int:
    """Create the object in the pybullet client `pb` at a pose; returns the body id."""
    if spec.kind == "mesh":
        body = pb.loadURDF(spec.urdf, position, orientation, globalScaling=spec.scale)
    else:
        if spec.kind == "box":
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[e / 2 for e in spec.extents])
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[e / 2 for e in spec.extents], rgbaColor=spec.rgba)
        elif spec.kind == "cylinder":
            r, h = spec.extents[0] / 2, spec.extents[2]
            col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=h)
            vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=h, rgbaColor=spec.rgba)
        else:
            raise ValueError(f"unknown object kind '{spec.kind}'")
        body = pb.createMultiBody(spec.mass, col, vis, position, orientation)
    x, y, z = spec.extents
    inertia = [spec.mass * (y * y + z * z) / 12, spec.mass * (x * x + z * z) / 12, spec.mass * (x * x + y * y) / 12]
    pb.changeDynamics(body, -1, mass=spec.mass, localInertiaDiagonal=inertia, lateralFriction=spec.friction,
                      spinningFriction=SPINNING_FRICTION, rollingFriction=0.0)
    if spec.kind == "mesh":
        pb.changeVisualShape(body, -1, rgbaColor=spec.rgba)
    return body
