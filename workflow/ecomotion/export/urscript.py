"""URScript for Universal Robots: the cycle streamed with servoj at the controller period, and its reader.

Conventions, in one place:

* A joint list is [base, shoulder, elbow, wrist 1, wrist 2, wrist 3], "joint angles in radians" (the
  URScript manual's servoj), which are the URDF joints :data:`JOINTS` of ur_description (the robot's own
  order is mapped by name). Zero and direction are the controller's: the UR ROS drivers pass the
  controller's ``actual_q`` to the joint states unchanged (and the built-in ``ur10`` is example-robot-data's
  ur_description UR10, CB series).
* The controller period: e-Series 0.002 s (500 Hz, the default), CB series 0.008 s (``period_s``). One
  ``servoj(q, t=period, lookahead_time, gain)`` per period: "the function is blocking for time t", so the
  n-th setpoint is commanded for the n-th period from the stream's start. Defaults lookahead_time 0.03 s,
  gain 2000 (Universal_Robots_Client_Library's servoj defaults); the servo's smoothing they set (a lag of
  about the lookahead time) is not part of the replay (:class:`.controllers.ServoStream`).

The program: ``movej`` to the cycle's start (not part of the checked cycle: the robot should stand there
already), then the whole cycle as one stream of setpoints, the planned motion at every period from 0
(a piece of the timeline, :mod:`.timeline`, gets the setpoints that fall in it; a weld's dwell or a wait,
where the robot stands, is a ``while`` loop holding its configuration), then ``stopj``.
"""

from __future__ import annotations

import re

import numpy as np

#: the UR joint names in URScript's order (base .. wrist 3)
JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
PERIOD_E_SERIES_S = 0.002
PERIOD_CB_S = 0.008
DIGITS = 8  # radians: 1e-8 rad
PROGRAM = "ecomotion_cycle"
START_SPEED = "a=0.5, v=0.5"  # the movej to the start [rad/s^2, rad/s]


def supports(joint_names) -> bool:
    """URScript is written for robots whose joints are the UR ones (any order)."""
    return sorted(joint_names) == sorted(JOINTS)


def to_ur(q: np.ndarray, joint_names) -> np.ndarray:
    """Rows of the robot's joints [rad] in URScript's order."""
    idx = [list(joint_names).index(j) for j in JOINTS]
    return np.atleast_2d(np.asarray(q, float))[:, idx]


def from_ur(q_ur: np.ndarray, joint_names) -> np.ndarray:
    """Rows in URScript's order back in the robot's joint order."""
    idx = [JOINTS.index(j) for j in joint_names]
    return np.atleast_2d(np.asarray(q_ur, float))[:, idx]


def stream_times(duration_s: float, period_s: float) -> np.ndarray:
    """The end of every period of a stream that covers ``duration_s``: period, 2 period, ..., >= duration."""
    n = int(np.ceil(duration_s / period_s - 1e-9))
    return (np.arange(n) + 1) * period_s


def _list(q) -> str:
    return "[" + ", ".join(f"{x:.{DIGITS}f}" for x in q) + "]"


def write(header: list[str], start: np.ndarray, pieces: list[tuple], period_s: float, lookahead_s: float,
          gain: float) -> str:
    """The script. ``start`` in URScript order; ``pieces``: (index, description, setpoints (k, 6) in URScript
    order, standing) in cycle order; a standing piece's setpoints are all its one configuration."""
    servo = f"t={period_s:g}, lookahead_time={lookahead_s:g}, gain={gain:g}"
    out = [f"# {h}" for h in header] + [f"def {PROGRAM}():",
                                        "  # the cycle's start: the robot moves there first (not part of the checked cycle)",
                                        f"  movej({_list(start)}, {START_SPEED})"]
    for index, what, sp, standing in pieces:
        out.append(f"  # piece {index}: {what} ({len(sp)} periods)")
        if standing and len(sp):
            out += ["  i = 0", f"  while i < {len(sp)}:", f"    servoj({_list(sp[0])}, {servo})", "    i = i + 1",
                    "  end"]
        else:
            out += [f"  servoj({_list(q)}, {servo})" for q in sp]
    out += ["  stopj(2.0)", "end", f"{PROGRAM}()", ""]
    return "\n".join(out)


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_LIST = rf"\[\s*((?:{_NUM}\s*,\s*){{5}}{_NUM})\s*\]"
_SERVO = re.compile(rf"^servoj\({_LIST}\s*,\s*t\s*=\s*({_NUM})\s*,\s*lookahead_time\s*=\s*({_NUM})\s*,"
                    rf"\s*gain\s*=\s*({_NUM})\s*\)$")
_MOVEJ = re.compile(rf"^movej\({_LIST}\s*,.*\)$")
_WHILE = re.compile(r"^while\s+i\s*<\s*(\d+)\s*:$")
_PIECE = re.compile(r"^#\s*piece\s+(\d+):")
_SKIP = re.compile(rf"^(i\s*=\s*0|i\s*=\s*i\s*\+\s*1|end|stopj\({_NUM}\)|def\s+\w+\(\):|\w+\(\))$")


def read(text: str, where: str = "cycle.script") -> tuple[np.ndarray, list[tuple[int, np.ndarray, np.ndarray]], dict]:
    """(start, [(piece index, setpoints (k, 6), periods (k,))], servo settings) of a script this writer
    wrote, in URScript's joint order; a line it does not know is an error (one line, naming it)."""
    start, pieces, loop, settings = None, [], None, {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if m := _PIECE.match(line):
            pieces.append((int(m.group(1)), [], []))
            continue
        if line.startswith("#"):
            continue
        if m := _MOVEJ.match(line):
            if start is not None:
                raise ValueError(f"{where}: line {n}: a second movej (ecomotion streams the cycle with servoj)")
            start = np.array([float(x) for x in m.group(1).split(",")])
        elif m := _SERVO.match(line):
            if not pieces:
                raise ValueError(f"{where}: line {n}: servoj before the first piece")
            q = np.array([float(x) for x in m.group(1).split(",")])
            settings = {"period_s": float(m.group(2)), "lookahead_time_s": float(m.group(3)), "gain": float(m.group(4))}
            count = loop if loop is not None else 1
            pieces[-1][1].extend([q] * count)
            pieces[-1][2].extend([float(m.group(2))] * count)
            loop = None
        elif m := _WHILE.match(line):
            loop = int(m.group(1))
        elif _SKIP.match(line):
            continue
        else:
            raise ValueError(f"{where}: line {n}: not a line of ecomotion's programs: {line[:60]}")
    if start is None:
        raise ValueError(f"{where}: no movej to the cycle's start")
    return start, [(i, np.array(q, float).reshape(-1, 6), np.array(t, float)) for i, q, t in pieces], settings
