"""ROS 2 trajectory_msgs/JointTrajectory of the cycle and its pieces: YAML, MCAP (ros2msg), and readers.

Conventions, in one place:

* ``joint_names`` are the robot's URDF joint names, in the robot's order (a controller maps them by name);
  positions in rad (m for a prismatic joint), velocities per second, accelerations per second squared:
  the units of trajectory_msgs/JointTrajectoryPoint.msg.
* ``time_from_start`` is a builtin_interfaces/Duration ``{sec, nanosec}`` (nanosec in [0, 1e9)), from the
  start of the message's trajectory: 0 for the first point; the header's stamp 0 means "start now".
* Every point carries positions and velocities, and accelerations except where the planned
  acceleration steps (a node of the plan, the end of an approach where the dwell starts): ros2_control's
  joint_trajectory_controller interpolates an interval between two points with accelerations with a
  quintic polynomial and one with a point without them with a cubic (its trajectory.cpp decides per
  interval; a point's accelerations may be empty, validate_trajectory_msg), so that both are exact for the
  plan, which is quadratic between its nodes (:class:`.controllers.JointTrajectory`). A quintic across a
  step of the acceleration would overshoot it by up to 0.19 of the step (and a plan at its torque
  limit would leave it). The last point's velocity is zero (the controller rejects a goal whose last
  velocity is not, unless ``allow_nonzero_velocity_at_trajectory_end``).

The points are the planned motion sampled at ``rate_hz`` in each piece of the timeline (:mod:`.timeline`)
from its start, at its end and at every node of the planned motion (where its acceleration steps, a
point without accelerations); a robot standing (a weld's dwell, a wait) is its start and its end. The cycle's
message has every piece's points on one time axis (the weld dwells and waits are points that stand
still); each piece has its own message from 0.

Files: ``ros2/cycle.yaml`` and ``ros2/<NN>_<segment>_<kind>.yaml`` (the message in the YAML that
``ros2 topic pub <topic> trajectory_msgs/msg/JointTrajectory "$(cat <file>)"`` takes: Linux passes at most
128 kB in one argument, a piece's file fits, the cycle's usually not), and ``program.mcap``: the cycle's
message on ``/joint_trajectory_controller/joint_trajectory`` at log time 0 and every piece's on
``/ecomotion/piece_trajectory`` at its start (profile ros2, schema encoding ros2msg, CDR, written with
mcap-ros2-support's writer, which sets no ``offered_qos_profiles`` channel metadata).
"""

from __future__ import annotations

import numpy as np

TYPE = "trajectory_msgs/msg/JointTrajectory"
TOPIC = "/joint_trajectory_controller/joint_trajectory"
PIECE_TOPIC = "/ecomotion/piece_trajectory"
#: the message definition as the MCAP's ros2msg schema: the type, then each dependency after a line of
#: 80 '=' and 'MSG: <type>' (builtin_interfaces/Time and Duration are known to every reader)
SCHEMA = "\n".join([
    "std_msgs/Header header", "string[] joint_names", "JointTrajectoryPoint[] points",
    "=" * 80, "MSG: std_msgs/Header", "builtin_interfaces/Time stamp", "string frame_id",
    "=" * 80, "MSG: trajectory_msgs/JointTrajectoryPoint", "float64[] positions", "float64[] velocities",
    "float64[] accelerations", "float64[] effort", "builtin_interfaces/Duration time_from_start", ""])
DIGITS = {"positions": 10, "velocities": 9, "accelerations": 6}
STEP_TOL = 1e-6  # accelerations closer than this [rad/s^2] are one (no step)


def duration(t_s: float) -> dict:
    """builtin_interfaces/Duration of a time [s] (>= 0), rounded to the nanosecond."""
    ns = int(round(float(t_s) * 1e9))
    if ns < 0:
        raise ValueError(f"ROS 2: a negative time_from_start ({t_s} s)")
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def seconds(d: dict) -> float:
    """A builtin_interfaces/Duration {sec, nanosec} in seconds."""
    if not 0 <= int(d["nanosec"]) < 1_000_000_000:
        raise ValueError(f"ROS 2: nanosec {d['nanosec']} outside [0, 1e9)")
    return int(d["sec"]) + int(d["nanosec"]) * 1e-9


def sample_times(duration_s: float, rate_hz: float, nodes=()) -> np.ndarray:
    """0, 1/rate, 2/rate, ... and the end (a last step shorter than half a period is merged), with
    ``nodes`` (the planned motion's, where its acceleration steps) in place of the samples within half a
    period of them: no interval of the points spans a step of the plan's acceleration, and none is much
    shorter than a period (on a short one the written digits' rounding would show in the spline's
    acceleration: 1e-10 rad over 0.2 ms is 0.015 rad/s^2)."""
    dt = 1.0 / float(rate_hz)
    t = np.arange(int(np.floor(duration_s / dt + 1e-9)) + 1) * dt
    if duration_s - t[-1] < 0.5 * dt and len(t) > 1:
        t = t[:-1]
    t = np.append(t, duration_s)
    nodes = np.asarray([x for x in nodes if 0.0 < x < duration_s - 1e-12], float)
    if len(nodes):
        near = (np.abs(t[:, None] - nodes[None, :]) < 0.5 * dt).any(axis=1)
        near[[0, -1]] = False
        t = np.unique(np.concatenate([t[~near], nodes]))
    return t


def points(motion, times: np.ndarray) -> dict[str, np.ndarray]:
    """Positions, velocities and accelerations of a :class:`~ecomotion.dynamics.motion.Motion` at ``times``;
    at a node where its acceleration steps the acceleration is NaN (the point is written without
    accelerations), at the ends the one inside."""
    times = np.asarray(times, float)
    q, qd = motion.sample(times)
    right = motion.a[motion._k(times)]
    left = motion.a[motion._k(np.maximum(times - 1e-9, 0.0))]
    a = right.copy()
    steps = ~np.isclose(left, right, rtol=0.0, atol=STEP_TOL).all(axis=1)
    a[steps] = np.nan
    a[times <= 1e-12] = right[times <= 1e-12]
    end = times >= motion.duration - 1e-12
    a[end] = left[end]
    return {"time": times, "positions": q, "velocities": qd, "accelerations": a}


def joined_acceleration(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The acceleration of a point where one piece ends with ``a`` and the next starts with ``b``: theirs if
    they agree, else none (NaN: the point is written without accelerations)."""
    return a if np.allclose(a, b, rtol=0.0, atol=STEP_TOL) else np.full_like(a, np.nan)


def message(joint_names, pts: dict, t0: float = 0.0) -> dict:
    """The JointTrajectory as a plain dict (mcap-ros2-support's writer takes it as it is)."""
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}, "joint_names": list(joint_names),
            "points": [{"positions": [float(x) for x in pts["positions"][i]],
                        "velocities": [float(x) for x in pts["velocities"][i]],
                        "accelerations": [] if np.isnan(pts["accelerations"][i]).any() else
                        [float(x) for x in pts["accelerations"][i]], "effort": [],
                        "time_from_start": duration(pts["time"][i] - t0)} for i in range(len(pts["time"]))]}


def _row(values, digits: int) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def to_yaml(msg: dict, header: list[str]) -> str:
    """The message as YAML (flow style, one point per line), with ``header`` as comments."""
    out = [f"# {h}" for h in header]
    out += ["header: {stamp: {sec: 0, nanosec: 0}, frame_id: ''}",
            "joint_names: [" + ", ".join(msg["joint_names"]) + "]", "points:"]
    for p in msg["points"]:
        d = p["time_from_start"]
        fields = ", ".join(f"{k}: {_row(p[k], DIGITS[k])}" for k in ("positions", "velocities", "accelerations"))
        out.append(f"- {{{fields}, effort: [], time_from_start: {{sec: {d['sec']}, nanosec: {d['nanosec']}}}}}")
    return "\n".join(out) + "\n"


def _arrays(points_list, n: int, where: str) -> dict:
    """time [s], positions, velocities, accelerations (None where no point has them; a row of NaN for a point
    without them)."""
    out = {"time": np.array([seconds(p["time_from_start"]) for p in points_list])}
    for k in ("positions", "velocities", "accelerations"):
        rows = [list(p.get(k) or []) for p in points_list]
        if all(len(r) == 0 for r in rows) and k != "positions":
            out[k] = None
            continue
        if k != "positions":
            rows = [r if len(r) else [np.nan] * n for r in rows]
        if any(len(r) != n for r in rows):
            raise ValueError(f"{where}: a point's {k} do not have one value per joint ({n})")
        out[k] = np.array(rows, float)
    return out


def from_message(msg: dict, where: str) -> tuple[list[str], dict]:
    """(joint names, arrays) of a JointTrajectory dict."""
    names = [str(x) for x in msg["joint_names"]]
    if not msg.get("points"):
        raise ValueError(f"{where}: a trajectory without points")
    return names, _arrays(msg["points"], len(names), where)


def read_yaml(text: str, where: str) -> tuple[list[str], dict]:
    """(joint names, arrays) of a JointTrajectory YAML file."""
    import yaml

    msg = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    if not isinstance(msg, dict) or "joint_names" not in msg or "points" not in msg:
        raise ValueError(f"{where}: not a trajectory_msgs/msg/JointTrajectory (joint_names and points)")
    return from_message(msg, where)


def write_mcap(path, cycle: dict, pieces: list[tuple[float, dict]], metadata: dict) -> None:
    """The cycle's message at log time 0 and every piece's at its start [s], with the ros2msg schema."""
    from mcap_ros2.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        schema = w.register_msgdef(TYPE, SCHEMA)
        w.write_message(TOPIC, schema, cycle, log_time=0, publish_time=0)
        for seq, (t0, msg) in enumerate(pieces, 1):
            ns = int(round(t0 * 1e9))
            w.write_message(PIECE_TOPIC, schema, msg, log_time=ns, publish_time=ns, sequence=seq)
        w.add_metadata("ecomotion", {k: str(v) for k, v in metadata.items()})
        w.finish()


def _plain(obj):
    """A decoded ROS 2 message as plain dicts and lists."""
    if hasattr(obj, "__slots__") or hasattr(obj, "__dict__"):
        names = getattr(obj, "__slots__", None) or [k for k in vars(obj) if not k.startswith("_")]
        return {k: _plain(getattr(obj, k)) for k in names}
    if isinstance(obj, (list, tuple)):
        return [_plain(x) for x in obj]
    return obj


def read_mcap(path) -> dict[str, list[tuple[int, str, dict]]]:
    """topic -> [(log time [ns], schema name, message as plain dicts)] of an MCAP file of ROS 2 messages."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, schema.name, _plain(decoded)))
    return out
