"""The approach and depart moves at a weld: straight TCP lines, their joint paths, timed and verified.

The lines run along the weld normal; the timing is step ii at c_e = 0, and the verification exempts
the tip only in the last stretch at the weld.

The approach points themselves, the tool's tip and the exempt collision models are
:mod:`ecomotion.station.approach`'s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..acceptance.verdict import judge
from ..dynamics.objective import Objective
from ..dynamics.trajectory import MidpointTrajectory
from ..errors import EcomotionError
from ..geometry.certificate import certify_trajectory
from ..geometry.collision import CollisionModel
from ..geometry.kinematics import solve_ik
from ..robot.robot import Robot
from ..station.approach import (LINE_TOL_M, LINE_TOL_RAD, MAX_PIECES, MOVES, SAMPLE_SPACING_M, WeldApproach,
                                approach_pose, exempt_length, exempt_models, weld_height)
from ..timing import ConvexSolveError, TimingSettings, tune_velocity


def line_deviation(robot: Robot, path: np.ndarray, T_weld: pin.SE3, distance: float,
                   spacing: float = SAMPLE_SPACING_M) -> tuple[float, float, np.ndarray]:
    """(largest TCP distance from the line [m], largest orientation error [rad], per piece max distance)
    of a joint path sampled on each straight joint-space piece at most ``spacing`` apart in TCP travel."""
    data = robot.model.createData()
    p0 = T_weld.translation
    axis = -T_weld.rotation[:, 2]  # outward normal: the line is p0 + h axis, 0 <= h <= distance
    R0 = T_weld.rotation
    worst_p, worst_r, per = 0.0, 0.0, []
    for a, b in zip(path[:-1], path[1:]):
        ha, hb = weld_height(robot, data, a, T_weld), weld_height(robot, data, b, T_weld)
        n = max(16, int(math.ceil(abs(ha - hb) / spacing)))
        piece = 0.0
        for s in np.linspace(0.0, 1.0, n + 1):
            pin.framesForwardKinematics(robot.model, data, a + s * (b - a))
            M = data.oMf[robot.tcp_frame]
            r = M.translation - p0
            h = float(np.clip(axis @ r, 0.0, distance))
            dp = float(np.linalg.norm(r - h * axis))
            dr = float(np.linalg.norm(pin.log3(R0.T @ M.rotation)))
            piece = max(piece, dp)
            worst_r = max(worst_r, dr)
        per.append(piece)
        worst_p = max(worst_p, piece)
    return worst_p, worst_r, np.array(per)


def line_path(robot: Robot, q_approach: np.ndarray, q_weld: np.ndarray, T_weld: pin.SE3, distance: float,
              tol_m: float = LINE_TOL_M, tol_rad: float = LINE_TOL_RAD) -> tuple[np.ndarray, float, float]:
    """Joint path (approach -> weld) whose straight pieces keep the TCP on the line within tolerance.

    Pieces are bisected where they leave it: the new vertex is the IK solution (from the pieces'
    joint midpoint, no other seed) of the line's pose halfway between their ends. Returns (vertices,
    largest position deviation [m], largest orientation deviation [rad])."""
    data = robot.model.createData()
    verts = [np.asarray(q_approach, float), np.asarray(q_weld, float)]
    while True:
        dev_p, dev_r, per = line_deviation(robot, np.array(verts), T_weld, distance)
        if dev_p <= tol_m and dev_r <= tol_rad:
            return np.array(verts), dev_p, dev_r
        if len(verts) - 1 >= MAX_PIECES:
            raise EcomotionError(f"the TCP leaves the straight line by {dev_p * 1000:.3f} mm "
                                 f"({math.degrees(dev_r):.3f} deg) with {MAX_PIECES} pieces (a singularity?)")
        out = [verts[0]]
        for k, (a, b) in enumerate(zip(verts[:-1], verts[1:])):
            if per[k] > tol_m or dev_r > tol_rad:
                h = 0.5 * (weld_height(robot, data, a, T_weld) + weld_height(robot, data, b, T_weld))
                res = solve_ik(robot, approach_pose(T_weld, h), 0.5 * (a + b), 0.5 * (a + b), n_random=0)
                if res.q is None:
                    raise EcomotionError(f"inverse kinematics failed on the line {h * 1000:.1f} mm from the weld: "
                                         f"{res.reason}")
                out.append(res.q)
            out.append(b)
        verts = out


# -- time windows of a trajectory ----------------------------------------------------------
def window(robot: Robot, traj: MidpointTrajectory, t0: float, t1: float) -> MidpointTrajectory | None:
    """The part of ``traj`` between times t0 and t1 as a trajectory of one-interval phases (the same
    continuous motion; torques recomputed at the new midpoints). None if the window is empty."""
    t = traj.t
    h_all = traj.interval_h
    data = robot.model.createData()
    hs, q, qd, qdd = [], [], [], []
    for k in range(len(traj.qdd)):
        a_, b_ = max(t0, t[k]) - t[k], min(t1, t[k + 1]) - t[k]
        if b_ - a_ <= 1e-12 * max(1.0, float(h_all[k])):
            continue
        v, acc, q0 = traj.qd[k], traj.qdd[k], traj.q[k]
        if not q:
            q.append(q0 + v * a_ + 0.5 * acc * a_ * a_)
            qd.append(v + acc * a_)
        q.append(q0 + v * b_ + 0.5 * acc * b_ * b_)
        qd.append(v + acc * b_)
        qdd.append(acc)
        hs.append(b_ - a_)
    if not hs:
        return None
    q, qd, qdd = np.array(q), np.array(qd), np.array(qdd)
    qm, vm = 0.5 * (q[1:] + q[:-1]), 0.5 * (qd[1:] + qd[:-1])
    u = np.array([pin.rnea(robot.model, data, qm[i], vm[i], qdd[i]) for i in range(len(qdd))])
    return MidpointTrajectory(np.array(hs), 1, q, qd, qdd, u)


def exempt_start(robot: Robot, traj: MidpointTrajectory, T_weld: pin.SE3, length: float,
                 towards: bool) -> float:
    """Time at which the TCP crosses ``length`` from the weld along the normal.

    towards (approach): the first time the height drops below ``length``; otherwise (depart) the last
    time it is below. Sampled every 1 ms, then bisected to 1e-9 s on the crossing interval."""
    data = robot.model.createData()
    T = traj.duration
    times = np.append(np.arange(0.0, T, 1e-3), T)
    q, _, _ = traj.sample(times)
    h = np.array([weld_height(robot, data, x, T_weld) for x in q])
    below = h < length
    if not below.any():
        return T if towards else 0.0
    i = int(np.argmax(below)) if towards else int(len(below) - 1 - np.argmax(below[::-1]))
    if towards and i == 0:
        return 0.0
    if not towards and i == len(below) - 1:
        return T
    lo, hi = (times[i - 1], times[i]) if towards else (times[i], times[i + 1])

    def above(tt):
        return weld_height(robot, data, traj.sample(np.array([tt]))[0][0], T_weld) >= length

    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if above(mid) == towards:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-9:
            break
    return hi if towards else lo


# -- the moves -----------------------------------------------------------------------------
@dataclass(frozen=True)
class MoveResult:
    """One approach or depart move of one weld."""

    weld: str
    move: str  # "approach" (approach point -> weld) or "depart" (weld -> depart point)
    status: str  # "ok" or "failed"
    reason: str
    trajectory: MidpointTrajectory | None
    distance_m: float
    exempt_m: float  # length of the stretch at the weld with the tip exempt against the touched bodies
    touched: tuple[str, ...]
    pieces: int = 0
    line_deviation_m: float = np.nan
    line_rotation_rad: float = np.nan
    travel_time_s: float = np.nan
    exempt_time_s: float = np.nan  # time spent in the exempt stretch
    min_clearance_m: float = np.nan  # outside the exempt stretch, the whole robot and tool (certified)
    min_clearance_exempt_m: float = np.nan  # in the exempt stretch, every pair but tip x touched (certified)
    peak_velocity_ratio: float = np.nan
    peak_torque_ratio: float = np.nan
    peak_torque_rate_ratio: float = np.nan
    solver_status: str = "not_solved"

    def row(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "trajectory"}
        d["touched"] = ",".join(self.touched)
        return d


def _move(robot, environment, d_c, tips, weld: str, move: str, path: np.ndarray, T_weld: pin.SE3,
          ap: WeldApproach, dev: tuple[float, float], N: int) -> MoveResult:
    base = dict(weld=weld, move=move, distance_m=ap.distance_m, exempt_m=exempt_length(d_c) if ap.touched else 0.0,
                touched=ap.touched)
    base |= dict(pieces=len(path) - 1, line_deviation_m=dev[0], line_rotation_rad=dev[1])
    try:
        res = tune_velocity(robot.model, path, robot.qd_max, robot.u_max, Objective(c_e=0.0), TimingSettings(N=N),
                            friction=robot.friction, rate=robot.torque_rate)
    except ConvexSolveError as e:
        return MoveResult(status="failed", reason=str(e), trajectory=None, solver_status=e.status, **base)
    traj = res.trajectory
    v = judge(robot, traj, None)  # limits densely; clearance below, per window
    full = CollisionModel(robot, list(environment), d_c)
    T = traj.duration
    if ap.touched:
        ts = exempt_start(robot, traj, T_weld, exempt_length(d_c), towards=(move == "approach"))
        free, contact = ((0.0, ts), (ts, T)) if move == "approach" else ((ts, T), (0.0, ts))
    else:
        free, contact = (0.0, T), (T, T)
    problems = [v.reason] if not v.ok else []
    lo_free, lo_contact = np.nan, np.nan
    w = window(robot, traj, *free)
    if w is not None:
        c = certify_trajectory(full, w)
        lo_free = c.min_clearance_m
        if not c.ok:
            problems.append(f"clearance certificate fails outside the exempt stretch: {' and '.join(c.failed_pairs[0])} "
                            f"(smallest {c.min_clearance_m * 1000:.2f} mm, d_c {d_c * 1000:.1f} mm)")
    w = window(robot, traj, *contact)
    if w is not None:
        lows = []
        for m in exempt_models(robot, environment, d_c, tips, ap.touched):
            c = certify_trajectory(m, w)
            lows.append(c.min_clearance_m)
            if not c.ok:
                problems.append(f"clearance certificate fails in the exempt stretch: {' and '.join(c.failed_pairs[0])} "
                                f"(smallest {c.min_clearance_m * 1000:.2f} mm, d_c {d_c * 1000:.1f} mm)")
        lo_contact = min(lows)
    ok = not problems
    return MoveResult(status="ok" if ok else "failed", reason="; ".join(problems), trajectory=traj if ok else None,
                      travel_time_s=T, exempt_time_s=contact[1] - contact[0], min_clearance_m=lo_free,
                      min_clearance_exempt_m=lo_contact, peak_velocity_ratio=v.velocity_ratio,
                      peak_torque_ratio=v.torque_ratio, peak_torque_rate_ratio=v.checks["rate_ratio"],
                      solver_status=res.status, **base)


def weld_moves(robot: Robot, environment, d_c: float, tips: tuple[str, ...], weld: str, q_weld: np.ndarray,
               ap: WeldApproach, N: int) -> list[MoveResult]:
    """The approach and depart moves of one weld; a fault gives failed rows, never an exception."""
    base = dict(weld=weld, distance_m=ap.distance_m, exempt_m=exempt_length(d_c) if ap.touched else 0.0,
                touched=ap.touched, trajectory=None, status="failed")
    if ap.distance_m <= 0:
        return []
    T_weld = pin.SE3(ap.T_weld)
    try:
        path, dp, dr = line_path(robot, ap.q, q_weld, T_weld, ap.distance_m)
    except EcomotionError as e:
        return [MoveResult(move=m, reason=f"straight line: {e}", **base) for m in MOVES]
    out = []
    for m, p in (("approach", path), ("depart", path[::-1].copy())):
        try:
            out.append(_move(robot, environment, d_c, tips, weld, m, p, T_weld, ap, (dp, dr), N))
        except EcomotionError as e:
            out.append(MoveResult(move=m, reason=str(e), **base))
    return out


def station_moves(st) -> list[MoveResult]:
    """Every weld's approach and depart moves of a loaded :class:`~ecomotion.station.station.Station` (none for
    a weld with a zero approach); one weld's fault never loses the others'."""
    out = []
    for name, q, ap in zip(st.weld_names, st.welds, st.approaches):
        out += weld_moves(st.robot, st.environment, st.settings.clearance_m, st.tips, name, q, ap, st.settings.N)
    return out
