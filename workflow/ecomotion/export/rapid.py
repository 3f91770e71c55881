"""ABB RAPID for the IRB 6640: a module of MoveAbsJ \\T moves through the cycle, its reader and units.

Conventions, in one place:

* Joint values are ``jointtarget`` s: ``robax`` = ``rax_1`` .. ``rax_6``, "the position of robot axis 1-6
  in degrees from the calibration position" (ABB; abb_rapid_msgs/RobJoint.msg mirrors it), and
  ``extax`` 9E9 for every external axis that is not there.
* rax_i [deg] = joint_i of the built-in URDF [rad] x 180/pi: no offsets, no sign changes. The built-in
  ``irb6640.urdf`` has ROS-Industrial's zero pose and axis directions (abb_irb6640_support,
  ``irb6640_185_280_macro.xacro``; tests/unit/test_programs.py compares the flange poses of the two chains),
  and ROS-Industrial's ABB driver converts with rad * 180 / pi alone (abb_driver ROS_messages.sys
  ``rad2deg_robjoint``); its axis 2/3 coupling is off for the IRB 6640 (``J23_coupled`` false): the
  axes are independent. Locked joints of a station (``robot.locked_joints_deg``) are written at their
  locked values.
* Times in seconds (``\\T``, ``WaitTime``), lengths of the tool data in mm, its load in kg, kg m^2.

The program: ``MoveAbsJ ... \\NoEOffs, v1000 \\T:=T, zone, tool`` per target; each piece of the timeline
(:mod:`.timeline`) is a run of moves from rest to rest, ``fine`` at its last target and ``z200`` before
(a zone that the controller cuts to half the distance to the closest target: the corner paths reach
from the middle of one move to the middle of the next, the model of :class:`.controllers.BlendedMoves`);
a weld's process time and a cell's wait are ``WaitTime``. ``\\T`` is the time of that one move (not
cumulative, as ROS-Industrial's driver uses it). The targets are spaced evenly in time per piece and
placed so that the controller's motion (the blends cut the corners between the targets) runs through
the planned one: :func:`place_targets` solves for them. Why not EGM (streaming joint targets at 4 ms):
it is a paid RobotWare option (Externally Guided Motion, 689-1) and needs a computer in the loop; a
module of MoveAbsJ moves runs on any IRC5/OmniCore controller as it is.
"""

from __future__ import annotations

import math
import re

import numpy as np

#: RAPID's names of the IRB 6640's axes and the built-in URDF's joints they are, in order
AXES = ("rax_1", "rax_2", "rax_3", "rax_4", "rax_5", "rax_6")
JOINTS = ("joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6")
#: rax_i = SIGN_i * joint_i * 180/pi + OFFSET_DEG_i (checked against ROS-Industrial's chain, module doc)
SIGN = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
OFFSET_DEG = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
EXTAX_UNUSED = 9e9
SPEED = "v1000"  # the speed data MoveAbsJ requires; \T overrides it
ZONE = "z200"  # fly-by: the controller cuts it to half the distance to the closest target
DEG_DIGITS = 4  # 1e-4 deg = 1.7e-6 rad
TIME_DIGITS = 6
MODULE = "EcoCycle"
#: the fit of the targets: the weight of the line velocities' distance from the planned velocities at the
#: moves' midpoints against the positions' (per sample); it keeps the blends' accelerations (each
#: window's: the planned mean there) and so the torques near the plan's
FIT_VELOCITY_WEIGHT = 0.1


def supports(model: str | None, joint_names) -> bool:
    """RAPID is written for the built-in IRB 6640 (its joints, some perhaps locked)."""
    return model == "irb6640" and set(joint_names) <= set(JOINTS)


def to_degrees(q_rad: np.ndarray, joint_names, locked_deg: dict | None = None) -> np.ndarray:
    """rax_1 .. rax_6 [deg] of configurations of the robot's joints ``joint_names`` [rad] (rows), the
    locked joints at their locked values [deg]."""
    q = np.atleast_2d(np.asarray(q_rad, float))
    out = np.empty((len(q), 6))
    locked = dict(locked_deg or {})
    for i, j in enumerate(JOINTS):
        if j in joint_names:
            out[:, i] = SIGN[i] * np.degrees(q[:, list(joint_names).index(j)]) + OFFSET_DEG[i]
        elif j in locked:
            out[:, i] = float(locked[j])
        else:
            raise ValueError(f"RAPID: {j} is neither a joint of the robot nor locked")
    return out


def from_degrees(deg: np.ndarray, joint_names) -> np.ndarray:
    """The robot's joints [rad] of rax_1 .. rax_6 [deg] (rows)."""
    d = np.atleast_2d(np.asarray(deg, float))
    idx = [JOINTS.index(j) for j in joint_names]
    return np.radians((d[:, idx] - np.asarray(OFFSET_DEG)[idx]) / np.asarray(SIGN)[idx])


def _integrals(knots: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(len(times), len(knots)): the integral from knots[0] to each time of the piecewise linear function
    that is 1 at one knot and 0 at the others (a hat), per knot."""
    K = len(knots)
    d = np.diff(knots)
    cum = np.zeros((K, K))  # integral up to knot i of hat j
    for i in range(1, K):
        cum[i] = cum[i - 1]
        cum[i, i - 1] += 0.5 * d[i - 1]
        cum[i, i] += 0.5 * d[i - 1]
    i = np.clip(np.searchsorted(knots, times, side="right") - 1, 0, K - 2)
    x = np.clip(times - knots[i], 0.0, d[i])
    out = cum[i].copy()
    r = np.arange(len(times))
    s = x / d[i]
    out[r, i] += x - 0.5 * s * x  # the hat at knot i falls from 1 to 1 - s
    out[r, i + 1] += 0.5 * s * x  # the hat at knot i + 1 rises from 0 to s
    return out


def _envelopes(m, knots: np.ndarray, T: float, moves: int) -> tuple[np.ndarray, ...]:
    """The planned motion's range near each unknown of :func:`place_targets`: (velocity low, high) over each
    move (moves, n), (acceleration low, high) over each blend window (moves + 1, n)."""
    t_nodes = np.append(m.t0, m.duration)
    qd_nodes = np.vstack([m.v0, (m.v0[-1] + m.a[-1] * m.h[-1])[None, :]])

    def vel(a, b):
        inside = (t_nodes > a) & (t_nodes < b)
        _, ends = m.sample(np.array([a, min(b, m.duration)]))
        vals = np.vstack([ends, qd_nodes[inside]])
        return vals.min(axis=0), vals.max(axis=0)

    def acc(a, b):
        k0, k1 = int(m._k(a + 1e-12)), int(m._k(max(b - 1e-12, 0.0)))
        vals = m.a[k0:k1 + 1]
        return vals.min(axis=0), vals.max(axis=0)

    v = [vel(k * T, (k + 1) * T) for k in range(moves)]
    w = [acc(knots[j], knots[j + 1]) for j in range(moves + 1)]
    return (np.array([x[0] for x in v]), np.array([x[1] for x in v]), np.array([x[0] for x in w]),
            np.array([x[1] for x in w]))


def place_targets(traj, moves: int, within_plan: bool = False) -> tuple[np.ndarray, float]:
    """Targets (moves + 1, n) [rad] and the move time [s] of one rest-to-rest piece, evenly spaced in time,
    so that :class:`.controllers.BlendedMoves` runs through the planned motion. Its velocity is linear
    between the moves' midpoints, where it takes the line velocities c_k, from rest at the start to rest at
    the end; the targets follow from them (P_k+1 - P_k = T c_k, the first and last lines 4/3 steeper
    than their chords, Craig's end segments). The c_k are the least-squares fit of the positions on a 1 ms
    grid and the plan's nodes, with the last target the planned end exactly and a light pull
    (:data:`FIT_VELOCITY_WEIGHT`) towards the planned velocities at the midpoints. ``within_plan``: also
    within the plan's own range, each c_k within the planned velocities over its move and each blend's
    acceleration within the planned accelerations over its window (so that the replay keeps the plan's
    velocity limits and its torques stay near the plan's, at some cost in deviation; a quadratic
    programme per joint, :func:`_fit_joint`)."""
    if moves < 2:
        raise ValueError("RAPID: a piece needs at least two moves")
    from ..dynamics.motion import of_trajectory

    D = traj.duration
    T = round(D / moves, TIME_DIGITS)
    m = of_trajectory(traj)
    knots = np.concatenate([[0.0], (np.arange(moves) + 0.5) * T, [moves * T]])
    times = np.unique(np.concatenate([np.arange(0.0, moves * T, 1e-3), m.t0, [moves * T]]))
    q_plan, _ = m.sample(np.minimum(times, D))
    q0, q1 = traj.q[0], traj.q[-1]
    B = _integrals(knots, times)[:, 1:-1]  # the velocities at the knots between: the unknowns
    coef = np.ones(moves)
    coef[0] = coef[-1] = 0.75
    e = T * coef  # the end constraint: q0 + T sum(coef c) = q1
    _, w = m.sample(np.minimum(knots[1:-1], D))  # the planned velocities there
    mu = FIT_VELOCITY_WEIGHT * len(times) / moves * T ** 2
    H = B.T @ B + mu * np.eye(moves)
    K = np.block([[H, e[:, None]], [e[None, :], np.zeros((1, 1))]])
    rhs = np.vstack([B.T @ (q_plan - q0) + mu * w, (q1 - q0)[None, :]])
    c = np.linalg.solve(K, rhs)[:moves]
    if within_plan:
        _within(c, m, knots, T, moves, H, rhs[:moves], e, q1 - q0)
    P = np.vstack([q0[None, :], q0[None, :] + T * np.cumsum(coef[:, None] * c, axis=0)])
    P[-1] = q1
    return P, T


#: Clarabel's settings for :func:`_fit_joint`: the targets are written to 1e-4 deg (1.7e-6 rad), the fit is
#: solved far below that
QP_SETTINGS = {"verbose": False, "tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12,
               "tol_ktratio": 1e-10, "max_iter": 200}


def _within(c, m, knots, T, moves, H, rhs, e, dq) -> None:
    """c (moves, n) moved, joint by joint, into the plan's range (:func:`place_targets`), in place."""
    v_lo, v_hi, a_lo, a_hi = _envelopes(m, knots, T, moves)
    # blend window j's acceleration: (c_j - c_j-1) / width_j, with c_-1 = c_M = 0
    width = np.diff(knots)
    G = np.zeros((moves + 1, moves))
    for j in range(moves + 1):
        if j < moves:
            G[j, j] = 1.0 / width[j]
        if j > 0:
            G[j, j - 1] = -1.0 / width[j]
    tol = 1e-9
    for i in range(c.shape[1]):
        acc = G @ c[:, i]
        if np.all(c[:, i] >= v_lo[:, i] - tol) and np.all(c[:, i] <= v_hi[:, i] + tol) and \
                np.all(acc >= a_lo[:, i] - tol) and np.all(acc <= a_hi[:, i] + tol):
            continue
        c[:, i] = _fit_joint(H, rhs[:, i], e, dq[i], (v_lo[:, i], v_hi[:, i]), G, (a_lo[:, i], a_hi[:, i]),
                             c[:, i])


def _fit_joint(H, b, e, dq, v, G, a, start) -> np.ndarray:
    """The quadratic programme of one joint's line velocities x: min x'Hx/2 - b'x with e'x = dq, v[0] <= x <=
    v[1] and a[0] <= G x <= a[1], by Clarabel (an interior-point method; the optimum to about 1e-12). Where the
    ranges leave no x (the planned accelerations over the blend windows and the end position together; 3 % of
    stud_welding's fits), the acceleration rows are dropped, and where the velocity range alone leaves none,
    ``start`` (the free fit) is kept: the replay's check decides either way (scipy's SLSQP, used before, ended
    such a programme at its iteration cap, at a point of no meaning)."""
    n = len(b)
    A = np.vstack([e[None, :], -np.eye(n), np.eye(n), -G, G])  # the end row, the velocities', the accelerations'
    rhs = np.concatenate([[dq], -v[0], v[1], -a[0], a[1]])
    for rows in (len(rhs), 1 + 2 * n):  # every row; without the accelerations'
        x = _qp(H, b, A[:rows], rhs[:rows])
        if x is not None:
            return x
    return np.asarray(start, float)


def _qp(H, b, A, rhs) -> np.ndarray | None:
    """min x'Hx/2 - b'x with the first row of A x = rhs an equality, the others A x <= rhs; None if Clarabel does
    not report it solved (infeasible, or its iterations ran out)."""
    import clarabel

    from ..timing.rows import CscMatrix

    settings = clarabel.DefaultSettings()
    for key, value in QP_SETTINGS.items():
        setattr(settings, key, value)
    cones = [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(len(rhs) - 1)]
    sol = clarabel.DefaultSolver(CscMatrix.of_dense(np.triu(H)), -np.asarray(b, float), CscMatrix.of_dense(A),
                                 np.asarray(rhs, float), cones, settings).solve()
    return np.asarray(sol.x, float) if str(sol.status) in ("Solved", "AlmostSolved") else None


def interpolation_bound(traj, move_times) -> np.ndarray:
    """Per joint, the deviation [rad] the blended moves of ``move_times`` [s] (one rest-to-rest run) may have
    from the planned motion ``traj``: the interpolation error of the controller model, the tolerance of
    its replay. The model's acceleration is one constant over each blend window (from the middle of one
    move to the middle of the next, the first and last from the run's ends), the plan's varies there
    over [a_lo, a_hi]: a constant-acceleration arc that has the plan's position and velocity at the
    window's centre leaves it by at most (a_hi - a_lo) w^2 / 8 over a window of width w. The bound is
    the largest of that over the run's windows (the fit couples neighbouring windows), plus one unit of
    the written digits (:data:`DEG_DIGITS`). A plan whose acceleration switches only where the model's
    windows meet is followed exactly (its bound is the rounding), one that switches inside a window by
    about half the bound (a switch at a target: (a_hi - a_lo) w^2 / 16); moves of the same time T in a
    run give windows of T (the ends T / 2)."""
    from ..dynamics.motion import of_trajectory

    T = np.asarray(move_times, float)
    ends = np.concatenate([[0.0], np.cumsum(T)])
    scale = traj.duration / ends[-1]  # a run stretched in time: the same path, its plan on the same scale
    knots = np.concatenate([[0.0], 0.5 * (ends[:-1] + ends[1:]), [ends[-1]]]) * scale
    m = of_trajectory(traj)
    out = np.zeros(traj.q.shape[1])
    for a, b in zip(knots[:-1], knots[1:]):
        k0, k1 = int(m._k(a + 1e-12)), int(m._k(max(b - 1e-12, 0.0)))
        acc = m.a[k0:k1 + 1]
        out = np.maximum(out, (acc.max(axis=0) - acc.min(axis=0)) * (b - a) ** 2 / 8.0)
    return out + math.radians(10.0 ** -DEG_DIGITS)


# -- the program text -------------------------------------------------------------------------
def _jointtarget(deg: np.ndarray) -> str:
    ax = ",".join(f"{x:.{DEG_DIGITS}f}" for x in deg)
    return f"[[{ax}],[9E9,9E9,9E9,9E9,9E9,9E9]]"


def tooldata(tcp_mm: np.ndarray, tcp_quat_wxyz: np.ndarray, load: dict | None) -> str:
    """A ``tooldata`` of the station's tool: its TCP in the flange frame (tool0), and its load (mass,
    centre of mass, principal inertias and their axes), robhold TRUE (the robot holds the gun)."""
    if load and float(load.get("mass_kg", 0.0)) > 0:
        ixx, iyy, izz, ixy, ixz, iyz = (float(x) for x in load.get("inertia_kgm2", [0.0] * 6))
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        ev, vec = np.linalg.eigh(I)
        if np.linalg.det(vec) < 0:
            vec[:, 2] *= -1
        aom = _quaternion_wxyz(vec)
        cog = 1000.0 * np.asarray(load.get("com", [0.0, 0.0, 0.0]), float)
        tload = (f"[{float(load['mass_kg']):g},[{cog[0]:.1f},{cog[1]:.1f},{cog[2]:.1f}],"
                 f"[{','.join(f'{x:.6f}' for x in aom)}],{ev[0]:.4f},{ev[1]:.4f},{ev[2]:.4f}]")
    else:
        tload = "[0.001,[0,0,0.001],[1,0,0,0],0,0,0]"
    t = ",".join(f"{x:.1f}" for x in tcp_mm)
    r = ",".join(f"{x:.6f}" for x in tcp_quat_wxyz)
    return f"[TRUE,[[{t}],[{r}]],{tload}]"


def _quaternion_wxyz(R: np.ndarray) -> np.ndarray:
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    if w > 1e-6:
        q = np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(max(0.0, 1.0 + R[i, i] - R[j, j] - R[k, k])) * 2.0
        q = np.zeros(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = s / 4.0
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    return q / np.linalg.norm(q)


def write(header: list[str], home_deg: np.ndarray, pieces: list[tuple], tool: str) -> str:
    """The module's text. ``pieces``: (index, description, ("moves", targets [deg] (M + 1, 6), T [s]) or
    ("wait", seconds)) in cycle order; each run of moves starts where the robot stands."""
    out = [f"MODULE {MODULE}"] + [f"  ! {h}" for h in header]
    out += [f"  PERS tooldata eco_tool := {tool};", f"  CONST jointtarget eco_start := {_jointtarget(home_deg)};",
            "", "  PROC main()",
            f"    MoveAbsJ eco_start\\NoEOffs, v100, fine, eco_tool;  ! to the cycle's start (not part of the cycle)"]
    for index, what, body in pieces:
        out.append(f"    ! piece {index}: {what}")
        if body[0] == "wait":
            out.append(f"    WaitTime {body[1]:.{TIME_DIGITS}f};")
            continue
        _, P, T = body
        for k in range(1, len(P)):
            zone = "fine" if k == len(P) - 1 else ZONE
            out.append(f"    MoveAbsJ {_jointtarget(P[k])}\\NoEOffs, {SPEED}\\T:={T:.{TIME_DIGITS}f}, {zone}, eco_tool;")
    out += ["  ENDPROC", "ENDMODULE", ""]
    return "\n".join(out)


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TARGET = rf"\[\[((?:{_NUM},){{5}}{_NUM})\],\[((?:{_NUM},){{5}}{_NUM})\]\]"
_MOVE = re.compile(rf"^MoveAbsJ\s+(?:{_TARGET}|(\w+))\s*(?:\\NoEOffs)?\s*,\s*v\w+\s*(?:\\T:=({_NUM}))?\s*,"
                   rf"\s*(fine|z\d+)\s*,\s*\w+\s*;")
_CONST = re.compile(rf"^CONST\s+jointtarget\s+(\w+)\s*:=\s*{_TARGET}\s*;")
_WAIT = re.compile(rf"^WaitTime\s+({_NUM})\s*;")
_PIECE = re.compile(r"^!\s*piece\s+(\d+):")


def read(text: str, where: str = "cycle.mod") -> tuple[np.ndarray, list[tuple[int, list]]]:
    """(the start [deg], [(piece index, steps)]) of a module this writer wrote: steps are ("move", rax
    [deg], T, fine) and ("wait", seconds), as :class:`.controllers.BlendedMoves` takes them (in degrees).
    The first move (to the start) gives the start; a line it does not know inside PROC main is an error."""
    consts, start, pieces, in_main = {}, None, [], False
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if m := _CONST.match(line):
            consts[m.group(1).lower()] = _axes(m.group(2), m.group(3), where, n)
            continue
        if line.upper().startswith("PROC MAIN"):
            in_main = True
            continue
        if not in_main or line.startswith("!") and not _PIECE.match(line):
            continue
        if line.upper() == "ENDPROC":
            break
        if m := _PIECE.match(line):
            pieces.append((int(m.group(1)), []))
        elif m := _MOVE.match(line):
            deg = _axes(m.group(1), m.group(2), where, n) if m.group(1) else consts.get(m.group(3).lower())
            if deg is None:
                raise ValueError(f"{where}: line {n}: unknown jointtarget {m.group(3)}")
            if start is None:
                start = deg
                continue
            if m.group(4) is None:
                raise ValueError(f"{where}: line {n}: MoveAbsJ without \\T (ecomotion's moves are timed)")
            if not pieces:
                raise ValueError(f"{where}: line {n}: a move before the first piece")
            pieces[-1][1].append(("move", deg, float(m.group(4)), m.group(5) == "fine"))
        elif m := _WAIT.match(line):
            if not pieces:
                raise ValueError(f"{where}: line {n}: WaitTime before the first piece")
            pieces[-1][1].append(("wait", float(m.group(1))))
        else:
            raise ValueError(f"{where}: line {n}: not a line of ecomotion's programs: {line[:60]}")
    if start is None:
        raise ValueError(f"{where}: no MoveAbsJ in PROC main")
    return start, pieces


def _axes(robax: str, extax: str, where: str, n: int) -> np.ndarray:
    ext = [float(x) for x in extax.split(",")]
    if any(abs(e - EXTAX_UNUSED) > 1.0 for e in ext):
        raise ValueError(f"{where}: line {n}: external axes {ext}: ecomotion's robots have none (9E9)")
    return np.array([float(x) for x in robax.split(",")])
