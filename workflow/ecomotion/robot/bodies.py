"""Collision bodies of the tool and the cell: coal shapes and meshes from station-file entries.

The station's meshes share one triangle budget (:data:`MAX_MESH_TRIANGLES`); the cell's bodies as a
whole, and their sizes against the robot's reach, are :mod:`ecomotion.station.environment`'s."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ..errors import StationError
from ..messages import one_line

MAX_MESH_TRIANGLES = 20_000  # in all meshes of a station together: a query costs ~2 us per triangle


def se3_from(xyz, rpy_deg) -> pin.SE3:
    R = pin.rpy.rpyToMatrix(*np.radians(np.asarray(rpy_deg, float)))
    return pin.SE3(R, np.asarray(xyz, float))


@dataclass(frozen=True)
class Body:
    """One collision body: a coal geometry at a placement in its parent's frame."""

    name: str
    geometry: coal.CollisionGeometry
    placement: pin.SE3
    # a mesh's vertices [m] (scaled) and triangles, in the body's frame; None for primitives
    mesh: tuple[np.ndarray, np.ndarray] | None = field(default=None, compare=False, repr=False)

    def extent(self) -> tuple[np.ndarray, float]:
        """Centre (in the parent's frame) and diagonal [m] of the body's bounding box."""
        self.geometry.computeLocalAABB()
        lo, hi = np.asarray(self.geometry.aabb_local.min_), np.asarray(self.geometry.aabb_local.max_)
        return self.placement.act(0.5 * (lo + hi)), float(np.linalg.norm(hi - lo))


def _positive(file, field, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise StationError(file, field, f"must be a positive length, got {value!r}")
    return float(value)


def _read_mesh(file, field, mesh_path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of an STL/OBJ file as trimesh reads it (unprocessed), kept in the store
    (:mod:`ecomotion.robot.store`) by the file's bytes, trimesh's version and this module's source: trimesh
    and the SciPy it imports take about 0.5 s to import, which a segment job would pay for each mesh station."""
    from importlib import metadata

    from . import store

    key = store.key_of("collision mesh", store.source_digest("robot/bodies.py"), metadata.version("trimesh"),
                       store.file_digest(mesh_path))
    cached = store.load_arrays("collision_meshes", key)
    if cached is not None:
        return cached[0], cached[1]
    import trimesh

    quiet = logging.getLogger("trimesh")
    level = quiet.level
    quiet.setLevel(logging.ERROR)  # missing materials and the like are no concern of a collision mesh
    try:
        mesh = trimesh.load(str(mesh_path), force="mesh", process=False)
    except Exception as e:  # trimesh raises many types
        raise StationError(file, field, f"mesh file {mesh_path.name} cannot be read: {one_line(e, 200)}") from None
    finally:
        quiet.setLevel(level)
    vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), float)
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), np.int64)
    if 0 < faces.shape[0] <= MAX_MESH_TRIANGLES:  # one that is refused is not kept
        store.save_arrays("collision_meshes", key, [vertices, faces])
    return vertices, faces


def _load_mesh(file, field, mesh_path: Path, scale: float, meshes: dict) -> tuple:
    """A coal BVH of an STL/OBJ file with its (scaled) vertices and triangles, read once per file and
    scale (``meshes`` caches them per station); refuses empty, degenerate, non-finite meshes and more
    than :data:`MAX_MESH_TRIANGLES` triangles in all the station's meshes together."""
    key = (str(mesh_path.resolve()), scale)
    if key in meshes:
        return meshes[key]
    if not mesh_path.is_file():
        raise StationError(file, field, f"mesh file not found: {mesh_path}")
    vertices, faces = _read_mesh(file, field, mesh_path)
    if faces.shape[0] == 0:
        raise StationError(file, field, f"mesh file {mesh_path.name} has no triangles (empty, or not an STL/OBJ mesh)")
    total = faces.shape[0] + sum(len(m[2]) for m in meshes.values())
    if total > MAX_MESH_TRIANGLES:
        what = f"has {faces.shape[0]:,} triangles" if not meshes else \
            f"brings the station's meshes to {total:,} triangles"
        raise StationError(file, field, f"mesh file {mesh_path.name} {what}, more than the {MAX_MESH_TRIANGLES:,} "
                                        "supported",
                           "decimate the meshes: every clearance query measures each robot body against them")
    if not np.isfinite(vertices).all():
        k = int(np.nonzero(~np.isfinite(vertices).all(axis=1))[0][0])
        raise StationError(file, field, f"mesh file {mesh_path.name}: vertex {k} is not finite ({vertices[k]})")
    vertices = vertices * scale
    tri = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    if not area > 0:
        raise StationError(file, field, f"mesh file {mesh_path.name}: all {faces.shape[0]} triangles are "
                                        "degenerate (zero area)")
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(int(faces.shape[0]), int(vertices.shape[0]))
    bvh.addVertices(np.ascontiguousarray(vertices, dtype=float))
    bvh.addTriangles(np.ascontiguousarray(faces, dtype=np.int64))
    bvh.endModel()
    meshes[key] = (bvh, vertices, faces)
    return meshes[key]


def make_body(spec: dict, index: int, file: str, field: str, meshes: dict | None = None) -> Body:
    """A coal geometry from one ``shape`` entry of the station file (``meshes``: see _load_mesh)."""
    kind = spec["type"]
    need = {"box": ["size"], "cylinder": ["radius", "length"], "sphere": ["radius"],
            "capsule": ["radius", "length"], "mesh": ["file"]}[kind]
    for key in need:
        if key not in spec:
            raise StationError(file, f"{field}.{key}", f"required for a {kind}")
    mesh = None
    if kind == "box":
        sx, sy, sz = (_positive(file, f"{field}.size[{i}]", v) for i, v in enumerate(spec["size"]))
        geom = coal.Box(sx, sy, sz)
    elif kind == "cylinder":
        geom = coal.Cylinder(_positive(file, f"{field}.radius", spec["radius"]),
                             _positive(file, f"{field}.length", spec["length"]))
    elif kind == "capsule":
        geom = coal.Capsule(_positive(file, f"{field}.radius", spec["radius"]),
                            _positive(file, f"{field}.length", spec["length"]))
    elif kind == "sphere":
        geom = coal.Sphere(_positive(file, f"{field}.radius", spec["radius"]))
    else:
        scale = _positive(file, f"{field}.scale", spec.get("scale", 1.0))
        geom, *mesh = _load_mesh(file, f"{field}.file", Path(file).parent / spec["file"], scale,
                                 {} if meshes is None else meshes)
    name = spec.get("name", f"{kind}_{index}")
    return Body(name, geom, se3_from(spec["xyz"], spec["rpy_deg"]), tuple(mesh) if mesh else None)
