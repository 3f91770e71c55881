"""The robot's and the cell's bodies as drawable shapes, for the playback page and the MCAP scene.

Each body is a :class:`Shape` (a box, cylinder, sphere, capsule or triangle mesh, with its placement in its
parent's frame and, where its source gives one, its colour). A robot is drawn as its URDF shows it
(:func:`drawn_bodies`): every link from its URDF visuals (:mod:`ecomotion.robot.visuals`, with their
materials' colours and meshes), a link without visuals (or whose visual cannot be read) from its collision
bodies, and the tool, which the URDF does not have, from the tool's collision bodies. The cell (the
station's environment) is drawn from its collision bodies (:func:`cell_shapes`), :func:`robot_shapes`
gives a robot's collision bodies, what the planner checks. A robot's shapes hang on its joints:
:func:`joint_poses` gives the joints' poses in the station frame at a configuration by pinocchio's forward
kinematics, and :func:`link_frames` names the URDF links (the model's body frames) with the parent each
hangs on, for the link transforms of the MCAP.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache

import coal
import numpy as np
import pinocchio as pin

from ..robot.hulls import mesh_arrays


@dataclass(frozen=True)
class Shape:
    """A drawable body: ``kind`` box (``dims`` = full size x, y, z), cylinder or capsule (radius, length of
    the straight part; the axis is z), sphere (radius,) or mesh (``mesh`` = vertices, triangles), at
    ``placement`` (4 x 4) in its parent's frame; ``rgba`` its own colour (a URDF material) or None."""

    name: str
    kind: str
    dims: tuple
    placement: np.ndarray
    mesh: tuple | None = None
    rgba: tuple | None = None


@dataclass(frozen=True)
class RobotBodies:
    """What is drawn of a robot: (joint index, shape in the joint's frame) of every body, the names of the
    tool's shapes, the links drawn from their URDF visuals and those drawn from their collision bodies, and
    why a link's visuals could not be read."""

    shapes: list
    tools: frozenset
    visual_links: tuple
    collision_links: tuple
    notes: tuple = ()


def _matrix(M: pin.SE3) -> np.ndarray:
    return np.asarray(M.homogeneous, float)


def _convex_mesh(g: coal.ConvexBase) -> tuple[np.ndarray, np.ndarray]:
    from scipy.spatial import ConvexHull

    pts = np.array([np.asarray(g.point(i), float) for i in range(g.num_points)])
    hull = ConvexHull(pts)
    return pts, np.asarray(hull.simplices, np.int64)


def shape_of(name: str, g: coal.CollisionGeometry, placement: pin.SE3, mesh=None) -> Shape:
    """The shape of one coal geometry (``mesh``: its vertices and triangles where known)."""
    M = _matrix(placement)
    if isinstance(g, coal.Box):
        return Shape(name, "box", tuple(2.0 * np.asarray(g.halfSide, float)), M)
    if isinstance(g, coal.Capsule):
        return Shape(name, "capsule", (float(g.radius), 2.0 * float(g.halfLength)), M)
    if isinstance(g, coal.Cylinder):
        return Shape(name, "cylinder", (float(g.radius), 2.0 * float(g.halfLength)), M)
    if isinstance(g, coal.Sphere):
        return Shape(name, "sphere", (float(g.radius),), M)
    if mesh is not None:
        return Shape(name, "mesh", (), M, (np.asarray(mesh[0], float), np.asarray(mesh[1], np.int64)))
    if isinstance(g, coal.BVHModelBase):
        return Shape(name, "mesh", (), M, mesh_arrays(g))
    if isinstance(g, coal.ConvexBase):
        return Shape(name, "mesh", (), M, _convex_mesh(g))
    raise ValueError(f"cannot draw the body {name}: unknown coal shape {type(g).__name__}")


def robot_shapes(robot) -> list[tuple[int, Shape]]:
    """(joint index, shape in the joint's frame) of every collision body of the robot and its tool."""
    return [(int(g.parentJoint), shape_of(g.name, g.geometry, g.placement))
            for g in robot.geometry.geometryObjects]


def drawn_bodies(robot) -> RobotBodies:
    """The robot as its URDF shows it: every link's visuals, the collision bodies of a link without any that
    can be read, and the tool's collision bodies."""
    from ..robot.robot import TOOL_LINK
    from ..robot.visuals import robot_visuals

    visuals, failed = robot_visuals(robot.model, robot.urdf, dict(robot.packages))
    shown = {v.link for v in visuals}
    shapes = [(v.joint, Shape(v.name, v.kind, v.dims, v.placement, v.mesh, v.rgba)) for v in visuals]
    tools, fallback = set(), []
    for g, link in zip(robot.geometry.geometryObjects, robot.link_of):
        if link == TOOL_LINK or link not in shown:
            shapes.append((int(g.parentJoint), shape_of(g.name, g.geometry, g.placement)))
            if link == TOOL_LINK:
                tools.add(g.name)
            elif link not in fallback:
                fallback.append(link)
    notes = tuple(f"{link} drawn from its collision bodies: its visual cannot be read ({why})"
                  for link, why in failed.items())
    return RobotBodies(shapes, frozenset(tools), tuple(sorted(shown)), tuple(fallback), notes)


def cell_shapes(environment) -> list[Shape]:
    """The cell's bodies (a station's ``environment``) in the station frame."""
    return [shape_of(b.name, b.geometry, b.placement, b.mesh) for b in environment]


def joint_poses(robot, q: np.ndarray) -> np.ndarray:
    """(njoints, 4, 4): every joint's pose in the station frame at q (joint 0, the universe, is the identity)."""
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, float))
    return np.array([_matrix(data.oMi[i]) for i in range(model.njoints)])


@cache
def urdf_parents(urdf: str) -> dict[str, str]:
    """Child link -> parent link of every joint of a URDF file (fixed joints included)."""
    root = ET.parse(urdf).getroot()
    out = {}
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            out[child.get("link")] = parent.get("link")
    return out


def link_frames(robot) -> list[tuple[int, str, str]]:
    """(frame index, link, parent link or "" for the station) of every body frame of the model (the URDF's
    links) and the TCP frame (on the flange), parents before children. The parents are the URDF's: a
    reduced model's frames (locked joints) do not always name theirs."""
    model = robot.model
    parents = urdf_parents(str(robot.urdf))
    names = {model.frames[i].name: i for i in range(len(model.frames)) if model.frames[i].type == pin.FrameType.BODY}
    tcp = model.frames[int(robot.tcp_frame)].name
    parent_of = {n: parents.get(n, "") for n in names} | {tcp: robot.flange}
    out, done = [], set()

    def add(name):
        if name in done:
            return
        p = parent_of[name] if parent_of[name] in parent_of else ""
        if p:
            add(p)
        done.add(name)
        out.append((names.get(name, int(robot.tcp_frame)), name, p))

    for n in sorted(parent_of, key=lambda n: names.get(n, int(robot.tcp_frame))):
        add(n)
    return out


def frame_poses(robot, q: np.ndarray, frames: list[int]) -> np.ndarray:
    """(len(frames), 4, 4): the frames' poses in the station frame at q."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    return np.array([_matrix(data.oMf[i]) for i in frames])
