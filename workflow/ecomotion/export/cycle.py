"""The whole cycle's motion sampled at a fixed rate, as a table and as an MCAP file for Foxglove.

:func:`cycle_samples` puts the segments back to back in the order of the
cycle (home -> weld 1 -> ... -> home; the welding dwell time is not
included, so segment k starts when segment k-1 ends) and samples the motion
every 1/rate seconds from 0: q and qd as the trajectory reads them (constant
acceleration per interval, :meth:`MidpointTrajectory.sample`), the torques
by pinocchio's RNEA at the sample (tool included), and the TCP pose in the
station frame. A segment without a trajectory (failed) is left out and
named in the metadata; the motion then jumps over it.

:func:`write_mcap` writes the samples as JSON messages with the JSON
schemas of Foxglove's built-in types, so that Foxglove's plot, 3D and raw
message panels read them directly:

* ``/joint_states``: ``foxglove.JointStates`` (name, position [rad],
  velocity [rad/s], acceleration [rad/s^2], effort [Nm] per joint);
* ``/tcp_pose``: ``foxglove.PoseInFrame`` (TCP in frame ``station``);
* ``/tf``: ``foxglove.FrameTransform`` (``station`` -> ``tcp``).

Log and publish times are the sample times in nanoseconds from 0. Every
write goes to a temporary file in the target folder that is renamed into
place, as :mod:`ecomotion.results.io` does.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin

from ..dynamics.friction import rnea, sample_directions
from ..dynamics.trajectory import MidpointTrajectory
from ..results.io import atomic_output, joint_cols
from ..results.statuses import OPTIMIZED_VALID
from ..robot.robot import Robot
from .rates import SAMPLE_RATE_HZ

STATION_FRAME = "station"
TCP_FRAME = "tcp"
TCP_COLS = ["tcp_x_m", "tcp_y_m", "tcp_z_m", "tcp_qx", "tcp_qy", "tcp_qz", "tcp_qw"]

# The JSON schemas of Foxglove's message types (foxglove-sdk schemas/jsonschema), the fields used here.
_TIME = {"type": "object", "title": "time",
         "properties": {"sec": {"type": "integer", "minimum": 0},
                        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}}
_VECTOR3 = {"title": "foxglove.Vector3", "type": "object", "required": ["x", "y", "z"],
            "properties": {k: {"type": "number"} for k in "xyz"}}
_QUATERNION = {"title": "foxglove.Quaternion", "type": "object", "required": ["x", "y", "z", "w"],
               "properties": {k: {"type": "number"} for k in "xyzw"}}
SCHEMAS = {
    "foxglove.JointStates": {
        "title": "foxglove.JointStates", "description": "The state of a set of joints at a given time.",
        "type": "object", "required": ["timestamp", "joints"],
        "properties": {
            "timestamp": _TIME,
            "joints": {"type": "array", "items": {
                "title": "foxglove.JointState", "type": "object", "required": ["name"],
                "properties": {"name": {"type": "string"}, "position": {"type": "number"},
                               "velocity": {"type": "number"}, "acceleration": {"type": "number"},
                               "effort": {"type": "number"}}}}}},
    "foxglove.PoseInFrame": {
        "title": "foxglove.PoseInFrame", "description": "A timestamped pose for an object or reference frame in 3D space",
        "type": "object", "required": ["timestamp", "frame_id", "pose"],
        "properties": {"timestamp": _TIME, "frame_id": {"type": "string"},
                       "pose": {"title": "foxglove.Pose", "type": "object", "required": ["position", "orientation"],
                                "properties": {"position": _VECTOR3, "orientation": _QUATERNION}}}},
    "foxglove.FrameTransform": {
        "title": "foxglove.FrameTransform", "description": "A transform between two reference frames in 3D space",
        "type": "object", "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
        "properties": {"timestamp": _TIME, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
                       "translation": _VECTOR3, "rotation": _QUATERNION}},
}
TOPICS = {"/joint_states": "foxglove.JointStates", "/tcp_pose": "foxglove.PoseInFrame", "/tf": "foxglove.FrameTransform"}




def cycle_parts(optimized: list[tuple[MidpointTrajectory | None, dict]],
                tuned: list[tuple[MidpointTrajectory | None, dict]]) -> list[tuple[int, str, MidpointTrajectory | None]]:
    """The motion of every segment, in cycle order: the optimised one, else the velocity-tuned one, else None.

    ``optimized`` and ``tuned`` are (trajectory, metadata) per segment as :func:`ecomotion.results.io.read_trajectory`
    gives them. A ``fallback`` result of the optimisation is the velocity-tuned motion and is labelled so.
    """
    out = []
    for k, ((to, mo), (tv, mv)) in enumerate(zip(optimized, tuned)):
        if to is not None and mo.get("status") in OPTIMIZED_VALID:
            out.append((k, "optimized", to))
        elif to is not None and mo.get("status") == "fallback":
            out.append((k, "velocity_tuned", to))
        elif tv is not None and mv.get("status") == "ok":
            out.append((k, "velocity_tuned", tv))
        else:
            out.append((k, "none", None))
    return out


def sample_motion(robot: Robot, traj: MidpointTrajectory, times: np.ndarray) -> dict[str, np.ndarray]:
    """q, qd, qdd, RNEA torque u and the TCP pose (position, quaternion x y z w) at ``times`` [s]."""
    times = np.asarray(times, float)
    q, qd, qdd = traj.sample(times)
    model, data = robot.model, robot.model.createData()
    direction = sample_directions(traj, times) if robot.friction is not None else np.zeros_like(q)
    u = np.empty_like(q)
    pos = np.empty((len(times), 3))
    quat = np.empty((len(times), 4))
    for i in range(len(times)):
        u[i] = rnea(model, data, q[i], qd[i], qdd[i], robot.friction, direction[i])
        pin.framesForwardKinematics(model, data, q[i])
        M = data.oMf[robot.tcp_frame]
        pos[i] = M.translation
        quat[i] = pin.Quaternion(M.rotation).coeffs()  # x, y, z, w
    return {"q": q, "qd": qd, "qdd": qdd, "u": u, "tcp_position": pos, "tcp_quaternion": quat}


def cycle_samples(robot: Robot, parts: list[tuple[int, str, MidpointTrajectory | None]],
                  rate_hz: float = SAMPLE_RATE_HZ) -> tuple[pd.DataFrame, dict]:
    """The cycle sampled at ``rate_hz``: one row per sample, and metadata (segment start times, missing ones).

    ``parts`` lists (segment index, method, trajectory or None) in the order of the cycle. Columns:
    ``t_s``, ``segment``, ``method``, ``q*_rad``, ``qd*_rad_s``, ``qdd*_rad_s2``, ``u*_nm``, ``tcp_*``.
    """
    n = robot.nq
    present = [(k, m, tr) for k, m, tr in parts if tr is not None]
    missing = [int(k) for k, _, tr in parts if tr is None]
    starts = np.concatenate([[0.0], np.cumsum([tr.duration for _, _, tr in present])])
    total = float(starts[-1])
    times = np.arange(int(np.floor(total * rate_hz + 1e-9)) + 1) / rate_hz
    which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, max(len(present) - 1, 0))
    cols = {"t_s": times, "segment": np.zeros(len(times), np.int64), "method": np.empty(len(times), object)}
    arrays = {k: np.full((len(times), w), np.nan) for k, w in
              (("q", n), ("qd", n), ("qdd", n), ("u", n), ("tcp_position", 3), ("tcp_quaternion", 4))}
    for p, (k, m, tr) in enumerate(present):
        sel = which == p
        if not sel.any():
            continue
        s = sample_motion(robot, tr, times[sel] - starts[p])
        for key in arrays:
            arrays[key][sel] = s[key]
        cols["segment"][sel] = k
        cols["method"][sel] = m
    df = _with_state(pd.DataFrame({"t_s": times, "segment": cols["segment"], "method": cols["method"].astype(str)}),
                     arrays, n)
    meta = {"rate_hz": rate_hz, "duration_s": total, "joint_names": list(robot.joint_names),
            "segment_start_s": {str(k): float(starts[p]) for p, (k, _, _) in enumerate(present)},
            "methods": {str(k): m for k, m, _ in present}, "missing_segments": missing}
    return df, meta


def _with_state(df: pd.DataFrame, arrays: dict, n: int) -> pd.DataFrame:
    """The sample columns q, qd, qdd, u per joint and the TCP pose, from :func:`sample_motion`'s arrays."""
    for name, unit, key in (("q", "rad", "q"), ("qd", "rad_s", "qd"), ("qdd", "rad_s2", "qdd"), ("u", "nm", "u")):
        for j, c in enumerate(joint_cols(name, unit, n)):
            df[c] = arrays[key][:, j]
    tcp = np.hstack([arrays["tcp_position"], arrays["tcp_quaternion"]])
    for j, c in enumerate(TCP_COLS):
        df[c] = tcp[:, j]
    return df


def _stamp(t: float) -> dict:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def messages(samples: pd.DataFrame, joint_names) -> list[tuple[str, int, dict]]:
    """(topic, log time [ns], message) for every sample and topic, in time order."""
    n = len(joint_names)
    cols = {k: samples[joint_cols(k, u, n)].to_numpy(float) for k, u in
            (("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2"), ("u", "nm"))}
    tcp = samples[TCP_COLS].to_numpy(float)
    out = []
    for i, t in enumerate(samples["t_s"].to_numpy(float)):
        ts = _stamp(t)
        ns = ts["sec"] * 1_000_000_000 + ts["nsec"]
        joints = [{"name": name, "position": cols["q"][i, j], "velocity": cols["qd"][i, j],
                   "acceleration": cols["qdd"][i, j], "effort": cols["u"][i, j]} for j, name in enumerate(joint_names)]
        pos = dict(zip("xyz", tcp[i, :3]))
        rot = dict(zip("xyzw", tcp[i, 3:]))
        out.append(("/joint_states", ns, {"timestamp": ts, "joints": joints}))
        out.append(("/tcp_pose", ns, {"timestamp": ts, "frame_id": STATION_FRAME,
                                      "pose": {"position": pos, "orientation": rot}}))
        out.append(("/tf", ns, {"timestamp": ts, "parent_frame_id": STATION_FRAME, "child_frame_id": TCP_FRAME,
                                "translation": pos, "rotation": rot}))
    return out


def write_mcap(samples: pd.DataFrame, joint_names, path: str | Path, metadata: dict | None = None) -> None:
    """Write the samples as an MCAP file (JSON messages, Foxglove JSON schemas), atomically."""
    from mcap.writer import Writer

    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="ecomotion")
        channel = {}
        for topic, schema in TOPICS.items():
            sid = w.register_schema(name=schema, encoding="jsonschema", data=json.dumps(SCHEMAS[schema]).encode())
            channel[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        for seq, (topic, ns, msg) in enumerate(messages(samples, list(joint_names))):
            w.add_message(channel[topic], log_time=ns, data=json.dumps(msg).encode(), publish_time=ns, sequence=seq)
        if metadata:
            w.add_metadata("ecomotion", {k: v if isinstance(v, str) else json.dumps(v) for k, v in metadata.items()})
        w.finish()


def read_mcap(path: str | Path) -> dict[str, list[tuple[int, dict]]]:
    """Topic -> [(log time [ns], decoded JSON message)], for tests and quick looks."""
    from mcap.reader import make_reader

    out: dict[str, list] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return out


def sample_timeline(robot: Robot, motion, times: np.ndarray) -> dict[str, np.ndarray]:
    """As :func:`sample_motion`, for a robot's motion over a coordinated cell's cycle
    (:class:`ecomotion.dynamics.motion.Motion`: constant acceleration per interval)."""
    times = np.asarray(times, float)
    q, qd = motion.sample(times)
    qdd = motion.a[motion._k(times)]
    model, data = robot.model, robot.model.createData()
    u = np.empty_like(q)
    pos, quat = np.empty((len(times), 3)), np.empty((len(times), 4))
    for i in range(len(times)):
        direction = np.sign(qd[i])
        u[i] = rnea(model, data, q[i], qd[i], qdd[i], robot.friction, direction)
        pin.framesForwardKinematics(model, data, q[i])
        M = data.oMf[robot.tcp_frame]
        pos[i] = M.translation
        quat[i] = pin.Quaternion(M.rotation).coeffs()
    return {"q": q, "qd": qd, "qdd": qdd, "u": u, "tcp_position": pos, "tcp_quaternion": quat}


def timeline_samples(robot: Robot, motion, rate_hz: float = SAMPLE_RATE_HZ) -> pd.DataFrame:
    """A robot's coordinated motion sampled from 0 to its end at ``rate_hz``: the columns of
    :func:`cycle_samples` (``segment`` and ``method`` left out: the schedule says what happens when)."""
    times = np.arange(int(np.floor(motion.duration * rate_hz + 1e-9)) + 1) / rate_hz
    s = sample_timeline(robot, motion, times)
    return _with_state(pd.DataFrame({"t_s": times}), s, robot.nq)


def write_cell_mcap(samples: dict[str, pd.DataFrame], joint_names: dict[str, list], path: str | Path,
                    metadata: dict | None = None) -> None:
    """Several robots in one MCAP file: per robot ``/<robot>/joint_states`` and ``/<robot>/tcp_pose``,
    and ``/tf`` with the transform ``station`` -> ``<robot>/tcp`` of each (so a viewer plays the cell)."""
    from mcap.writer import Writer

    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="ecomotion")
        sids = {name: w.register_schema(name=name, encoding="jsonschema", data=json.dumps(SCHEMAS[name]).encode())
                for name in SCHEMAS}
        channel = {}
        for r in samples:
            for topic, schema in (("joint_states", "foxglove.JointStates"), ("tcp_pose", "foxglove.PoseInFrame")):
                channel[f"/{r}/{topic}"] = w.register_channel(topic=f"/{r}/{topic}", message_encoding="json",
                                                              schema_id=sids[schema])
        channel["/tf"] = w.register_channel(topic="/tf", message_encoding="json", schema_id=sids["foxglove.FrameTransform"])
        out = []
        for r, df in samples.items():
            for topic, ns, msg in messages(df, list(joint_names[r])):
                if topic == "/tf":
                    msg = {**msg, "child_frame_id": f"{r}/{TCP_FRAME}"}
                    out.append(("/tf", ns, msg))
                else:
                    out.append((f"/{r}{topic}", ns, msg))
        out.sort(key=lambda m: m[1])
        for seq, (topic, ns, msg) in enumerate(out):
            w.add_message(channel[topic], log_time=ns, data=json.dumps(msg).encode(), publish_time=ns, sequence=seq)
        if metadata:
            w.add_metadata("ecomotion", {k: v if isinstance(v, str) else json.dumps(v) for k, v in metadata.items()})
        w.finish()
