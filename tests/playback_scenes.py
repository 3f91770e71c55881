"""Playback pages of real stations built from their files, without a workflow run: robot, tool, cell, a short motion.

:func:`station_scene` reads a station file (one robot of a file with several) as the check reads it and builds
its robot with its tool, its cell and its home, without inverse kinematics or configuration checks;
:func:`short_playback` writes the playback page and the MCAP of a station with every robot moving
:func:`rest_to_rest` from its home to a configuration ``offset`` away in every joint (within the joint's
limits) and back, through the playback job's own writer (:func:`ecomotion.steps.playback.render`).
:func:`placed` is a robot as the page draws it; :func:`decode_page` reads a page's scene and animations back
as the viewer decodes them (msgpack), :func:`read_mcap` an MCAP's messages with their schemas and
:func:`station_pose` a frame's pose composed from one /tf message.
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np

from ecomotion.dynamics.motion import Motion, joined, standing


def rest_to_rest(q0, q1, duration: float) -> Motion:
    """A straight joint-space move at rest at both ends: constant acceleration, then constant deceleration."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    h = duration / 2
    a = (q1 - q0) / h ** 2
    return Motion(np.array([0.0, h]), np.array([h, h]), np.array([q0, q0 + 0.5 * a * h * h]),
                  np.array([np.zeros_like(q0), a * h]), np.array([a, -a]))


def station_scene(path: Path, robot: str | None = None):
    """(robot, environment, home) of a station file (``robot``: one of a file with several robots)."""
    from ecomotion.robot.robot import build_robot, configuration
    from ecomotion.station.environment import build_environment
    from ecomotion.station.schema import read_station_file

    raw = read_station_file(path, robot)
    meshes: dict = {}
    r = build_robot(raw, meshes)
    env = tuple(build_environment(raw, meshes))
    return r, env, configuration(raw["_file"], "home.joints_deg", raw["home"]["joints_deg"], r)


def away(robot, home: np.ndarray, offset: float) -> np.ndarray:
    """``home`` moved by ``offset`` in every joint, towards the side with room (within the joint's limits)."""
    up = home + offset <= robot.q_upper
    return np.where(up, home + offset, home - offset)


def short_playback(path: Path, robots: list[str | None], html: Path, mcap: Path, offset: float = 0.3,
                   move_s: float = 1.0, fps: float = 25.0, rate_hz: float = 10.0) -> dict:
    """Write the playback page and MCAP of the station at ``path``: each robot of ``robots`` (None: the
    station's one robot) out from home by ``offset`` per joint in ``move_s``, a moment there, back in ``move_s``
    (the second robot starting later); returns the page's facts."""
    from ecomotion.export.playback import Variant
    from ecomotion.steps.coordinate import RobotInput
    from ecomotion.steps.playback import render

    inputs, motions, phases, env = [], {}, {}, None
    for k, name in enumerate(robots):
        robot, environment, home = station_scene(path, name)
        env = environment if env is None else env
        label = name or "robot"
        q1 = away(robot, home, offset)
        wait = 0.3 * k
        motions[label] = joined([standing(home, wait)] * bool(wait) + [
            rest_to_rest(home, q1, move_s), standing(q1, 0.2), rest_to_rest(q1, home, move_s)])
        phases[label] = [("move", "out", wait, wait + move_s), ("weld", "there", wait + move_s, wait + move_s + 0.2),
                         ("move", "back", wait + move_s + 0.2, wait + 2 * move_s + 0.2)]
        station = type("Home", (), {"home": home})()  # what render reads of a station: its home
        inputs.append(RobotInput(label, station, robot, []))
    variants = {"optimized": Variant(motions, phases)}
    return render(Path(path).name, inputs, env, variants, [], html, mcap, fps, rate_hz, {"station": Path(path).name})


def placed(name: str, robot):
    """The robot as the playback page draws it (:func:`ecomotion.export.shapes.drawn_bodies`)."""
    from ecomotion.export.playback import PlaybackRobot
    from ecomotion.export.shapes import drawn_bodies

    bodies = drawn_bodies(robot)
    return PlaybackRobot(name, robot, bodies.shapes, bodies.tools)


def decode_page(page: str) -> dict:
    """The page's data with its scene commands and animations decoded (msgpack), as the viewer reads them."""
    import umsgpack

    data = json.loads(re.search(r'<script id="playback-data" type="application/json">(.*?)</script>', page,
                                re.S).group(1))
    data["scene"] = [umsgpack.unpackb(base64.b64decode(p)) for p in data["scene"]]
    data["animations"] = {k: umsgpack.unpackb(base64.b64decode(v)) for k, v in data["animations"].items()}
    return data


def read_mcap(path) -> dict:
    """{"schemas": topic -> (schema name, schema), "topics": topic -> [(log time, message)]} of an MCAP file."""
    from mcap.reader import make_reader

    out = {"schemas": {}, "topics": {}}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            out["schemas"][channel.topic] = (schema.name, json.loads(schema.data))
            out["topics"].setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return out


def _matrix(translation: dict, rotation: dict) -> np.ndarray:
    import pinocchio as pin

    T = np.eye(4)
    T[:3, 3] = [translation[c] for c in "xyz"]
    T[:3, :3] = pin.Quaternion(rotation["w"], rotation["x"], rotation["y"], rotation["z"]).toRotationMatrix()
    return T


def pose_matrix(pose: dict) -> np.ndarray:
    """The 4 x 4 of a foxglove.Pose."""
    return _matrix(pose["position"], pose["orientation"])


def station_pose(transforms: list[dict], frame: str) -> np.ndarray:
    """The pose in the station frame of ``frame``: the chain of a foxglove.FrameTransforms message composed."""
    by_child = {x["child_frame_id"]: x for x in transforms}
    M = np.eye(4)
    while frame != "station":
        x = by_child[frame]
        M, frame = _matrix(x["translation"], x["rotation"]) @ M, x["parent_frame_id"]
    return M
