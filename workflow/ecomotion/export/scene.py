"""The whole cycle in 3D as an MCAP file for Foxglove: robot descriptions, cell scene, link transforms.

Messages are JSON with JSON schemas. Foxglove's types are its published JSON schemas, copied unchanged into
``foxglove_schemas/`` (github.com/foxglove/schemas, ``schemas/jsonschema``, MIT licence): the file's
schemas are those files. Channels (``<p>`` is a robot's frame prefix: empty for a station's one robot,
``<robot>/`` for each robot of a cell):

* ``/robot_description`` (``/<robot>/robot_description`` in a cell): ``std_msgs/String``, the robot's URDF
  with its links renamed ``<p><link>`` (one message at time 0; what Foxglove's URDF layer reads);
* ``/cell``: ``foxglove.SceneUpdate``, one entity per cell body in frame ``station`` (boxes as cubes,
  cylinders, spheres, capsules as a cylinder and two spheres, meshes as triangle lists);
* ``/robot_bodies``: ``foxglove.SceneUpdate``, one entity per link of every robot in its link frame
  (``frame_locked``): the robot as the playback page draws it (:func:`ecomotion.export.shapes.drawn_bodies`:
  the URDF's visuals in their materials' colours, meshes as indexed triangle lists, a link without visuals
  from its collision bodies) and the tool's collision bodies (the URDF has no tool);
* ``/tf``: ``foxglove.FrameTransforms``, at every sample the transform of every link of every robot from
  its parent link (``station`` for the base), from pinocchio's forward kinematics of the planned q(t);
* ``/joint_states`` (``/<robot>/joint_states``): ``foxglove.JointStates`` as in :mod:`ecomotion.export.cycle`.

:func:`write_scene_mcap` writes it (atomically), :func:`prefixed_urdf` renames the links.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..results.io import atomic_output
from .cycle import SCHEMAS as CYCLE_SCHEMAS, STATION_FRAME, _stamp
from .shapes import Shape, frame_poses, link_frames

SCHEMA_DIR = Path(__file__).with_name("foxglove_schemas")
STRING_SCHEMA = {"title": "std_msgs/String", "type": "object", "properties": {"data": {"type": "string"}}}
ZERO = {"sec": 0, "nsec": 0}
CELL_RGBA = (0.60, 0.65, 0.69, 0.6)
ROBOT_RGBA = ((0.91, 0.64, 0.24, 1.0), (0.31, 0.53, 0.78, 1.0), (0.42, 0.67, 0.39, 1.0), (0.71, 0.40, 0.65, 1.0))
TOOL_RGBA = (0.33, 0.33, 0.33, 1.0)


@cache
def foxglove_schema(name: str) -> dict:
    """Foxglove's JSON schema of ``foxglove.<name>`` (a copied file of foxglove_schemas/)."""
    return json.loads((SCHEMA_DIR / f"{name}.json").read_text())


def schemas() -> dict[str, dict]:
    """Schema name -> JSON schema of every channel of the file."""
    return {"foxglove.SceneUpdate": foxglove_schema("SceneUpdate"),
            "foxglove.FrameTransforms": foxglove_schema("FrameTransforms"),
            "foxglove.JointStates": CYCLE_SCHEMAS["foxglove.JointStates"], "std_msgs/String": STRING_SCHEMA}


def prefixed_urdf(text: str, prefix: str) -> str:
    """The URDF with every link renamed ``prefix + name`` (and the joints' parent and child links with it)."""
    if not prefix:
        return text
    root = ET.fromstring(text)
    for link in root.iter("link"):
        link.set("name", prefix + link.get("name"))
    for joint in root.iter("joint"):
        for tag in ("parent", "child"):
            e = joint.find(tag)
            if e is not None and e.get("link") is not None:
                e.set("link", prefix + e.get("link"))
    return ET.tostring(root, encoding="unicode")


def _vec(p) -> dict:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


def _pose(T: np.ndarray) -> dict:
    q = pin.Quaternion(np.asarray(T[:3, :3], float)).coeffs()
    return {"position": _vec(T[:3, 3]), "orientation": {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]),
                                                          "w": float(q[3])}}


def _color(rgba) -> dict:
    return dict(zip("rgba", map(float, rgba)))


def primitives(shape: Shape, rgba, at: np.ndarray | None = None) -> dict[str, list]:
    """The shape as SceneEntity primitives (cubes, cylinders, spheres, triangles), posed at ``at @ placement``."""
    T = shape.placement if at is None else at @ shape.placement
    out = {"cubes": [], "cylinders": [], "spheres": [], "triangles": []}
    c = _color(rgba)
    if shape.kind == "box":
        out["cubes"].append({"pose": _pose(T), "size": _vec(shape.dims), "color": c})
    elif shape.kind == "sphere":
        d = 2 * shape.dims[0]
        out["spheres"].append({"pose": _pose(T), "size": _vec((d, d, d)), "color": c})
    elif shape.kind in ("cylinder", "capsule"):
        r, length = shape.dims
        if length > 0:
            out["cylinders"].append({"pose": _pose(T), "size": _vec((2 * r, 2 * r, length)), "bottom_scale": 1.0,
                                     "top_scale": 1.0, "color": c})
        if shape.kind == "capsule":
            for s in (-1.0, 1.0):
                E = np.eye(4)
                E[2, 3] = s * length / 2
                out["spheres"].append({"pose": _pose(T @ E), "size": _vec((2 * r,) * 3), "color": c})
    elif shape.kind == "mesh":
        v, f = shape.mesh
        out["triangles"].append({"pose": _pose(T), "points": [_vec(p) for p in v], "color": c, "colors": [],
                                 "indices": [int(i) for i in np.asarray(f).ravel()]})
    else:
        raise ValueError(f"cannot draw {shape.name}: unknown kind {shape.kind}")
    return out


def entity(frame_id: str, id_: str, parts: list[dict], frame_locked: bool) -> dict:
    """A foxglove.SceneEntity with every field of the schema (lifetime 0: until replaced)."""
    e = {"timestamp": ZERO, "frame_id": frame_id, "id": id_, "lifetime": ZERO, "frame_locked": frame_locked,
         "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [], "triangles": [],
         "texts": [], "models": []}
    for p in parts:
        for k, v in p.items():
            e[k] += v
    return e


def cell_update(cell: list[Shape]) -> dict:
    return {"deletions": [], "entities": [entity(STATION_FRAME, f"cell/{s.name}", [primitives(s, CELL_RGBA)], False)
                                          for s in cell]}


def robot_update(robots: list[tuple[str, object, list, frozenset]]) -> dict:
    """One entity per link of every robot ((prefix, robot, (joint, shape) list, tool body names)), in the link's
    frame: each joint's bodies are placed from the joint to the link's body frame."""
    ents = []
    for i, (prefix, robot, shapes, tools) in enumerate(robots):
        model = robot.model
        link_of_joint = {}
        for f, name, _ in link_frames(robot):
            fr = model.frames[f]
            if fr.type == pin.FrameType.BODY:
                link_of_joint.setdefault(int(fr.parentJoint), (f, name))
        by_link: dict[str, list] = {}
        for j, s in shapes:
            f, name = link_of_joint[j]
            at = np.asarray(model.frames[f].placement.inverse().homogeneous)  # joint frame in the link frame
            rgba = TOOL_RGBA if s.name in tools else s.rgba if s.rgba is not None else ROBOT_RGBA[i % len(ROBOT_RGBA)]
            by_link.setdefault(name, []).append(primitives(s, rgba, at))
        ents += [entity(prefix + name, f"{prefix}{name}/bodies", parts, True) for name, parts in by_link.items()]
    return {"deletions": [], "entities": ents}


def transforms(prefix: str, robot, q: np.ndarray, stamp: dict) -> list[dict]:
    """foxglove.FrameTransform of every link from its parent link (``station`` for the first) at q."""
    frames = link_frames(robot)
    poses = frame_poses(robot, q, [f for f, _, _ in frames])
    index = {name: k for k, (_, name, _) in enumerate(frames)}
    out = []
    for k, (_, name, parent) in enumerate(frames):
        T = poses[k] if not parent else np.linalg.solve(poses[index[parent]], poses[k])
        p = _pose(T)
        out.append({"timestamp": stamp, "parent_frame_id": prefix + parent if parent else STATION_FRAME,
                    "child_frame_id": prefix + name, "translation": p["position"], "rotation": p["orientation"]})
    return out


def write_scene_mcap(path: str | Path, robots: list[dict], cell: list[Shape], times: np.ndarray,
                     metadata: dict | None = None) -> None:
    """Write the MCAP. ``robots``: per robot {"name", "prefix", "robot", "shapes", "tools", "q" (len(times), nq),
    "qd"}; ``times`` [s] the samples' times."""
    from mcap.writer import Writer

    sch = schemas()
    single = len(robots) == 1
    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="ecomotion")
        sid = {n: w.register_schema(name=n, encoding="jsonschema", data=json.dumps(s).encode()) for n, s in sch.items()}
        ch = {}

        def channel(topic, schema):
            ch[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid[schema])

        for r in robots:
            base = "" if single else f"/{r['name']}"
            channel(f"{base}/robot_description", "std_msgs/String")
            channel(f"{base}/joint_states", "foxglove.JointStates")
        channel("/cell", "foxglove.SceneUpdate")
        channel("/robot_bodies", "foxglove.SceneUpdate")
        channel("/tf", "foxglove.FrameTransforms")
        seq = 0

        def put(topic, ns, msg):
            nonlocal seq
            w.add_message(ch[topic], log_time=ns, publish_time=ns, sequence=seq, data=json.dumps(msg).encode())
            seq += 1

        for r in robots:
            base = "" if single else f"/{r['name']}"
            put(f"{base}/robot_description", 0, {"data": prefixed_urdf(Path(r["robot"].urdf).read_text(), r["prefix"])})
        put("/cell", 0, cell_update(cell))
        put("/robot_bodies", 0, robot_update([(r["prefix"], r["robot"], r["shapes"], r["tools"]) for r in robots]))
        for i, t in enumerate(np.asarray(times, float)):
            st = _stamp(t)
            ns = st["sec"] * 1_000_000_000 + st["nsec"]
            tf = []
            for r in robots:
                tf += transforms(r["prefix"], r["robot"], r["q"][i], st)
                base = "" if single else f"/{r['name']}"
                put(f"{base}/joint_states", ns, {"timestamp": st, "joints": [
                    {"name": n, "position": float(r["q"][i, j]), "velocity": float(r["qd"][i, j])}
                    for j, n in enumerate(r["robot"].joint_names)]})
            put("/tf", ns, {"transforms": tf})
        if metadata:
            w.add_metadata("ecomotion", {k: v if isinstance(v, str) else json.dumps(v) for k, v in metadata.items()})
        w.finish()
