"""A program replayed against the planned cycle: deviation, clearance, limits and cycle time per piece.

A format's reader reads its file back and its controller model (:mod:`.controllers`) rebuilds the
motion the controller executes; :func:`check_piece` compares it, piece by piece of the timeline
(:mod:`.timeline`), with the planned motion, on samples every millisecond and at every time the
program fixes (its knots):

* the joint deviation from the planned motion, largest over joints and samples [rad] (at the knots
  only for a model that is defined there alone: servoj's setpoints), and the TCP's [m];
* the clearance, sampled so that no robot point moves more than ``step_m`` (1 mm) between two samples
  (the lever arms of :class:`~ecomotion.geometry.collision.CollisionModel`; a dense check as
  tests/dense_clearance.py's, not a certificate): at least d_c (less :data:`CLEARANCE_TOL_M`) with the
  whole robot and tool, except where the tip may touch the part (as the approach and depart moves were
  verified, :mod:`ecomotion.station.approach`): at a weld and in the last d_c + 5 mm along its normal,
  every pair but (tip, touched body);
* the joint position, velocity and torque limits (pinocchio's RNEA with the drive model's rotor inertia
  and friction, :mod:`ecomotion.dynamics.friction`), within the verdict's tolerance (0.5 %) of the limit
  or of the planned motion's own largest ratio on the same samples, whichever is higher (a plan holds
  its limits at its collocation points; between them its dense torque can exceed them by about 1 %,
  which a program that replays it exactly is not refused for), and the
  torque-rate limit on the gearbox torque (:mod:`ecomotion.dynamics.torque_rate`), on the plan's own
  profile coarsened to the program's resolution: the replay's link-side torque averaged over windows of
  the plan's intervals that last at least twice the program's knot spacing (a servo period, a point
  spacing, a move) and span no rest, and g(q) at the rests, slope by slope (a profile finer than the program resolves
  would measure how the model differentiates, not the motion), within :data:`RATE_TOL`;
* the piece's duration against the planned one.

A piece whose replay breaks any of them is ``refused``, with every reason in one line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..acceptance.verdict import LIMIT_TOL
from ..dynamics.friction import rnea_rows
from ..dynamics.torque_rate import gravity_rows, profile_parts, slopes
from ..geometry.collision import CollisionModel
from ..geometry.kinematics import tcp_positions
from ..station.approach import exempt_length, exempt_models, weld_height

GRID_S = 1e-3  # the time samples of every check [s]
STEP_M = 1e-3  # robot motion between two clearance samples, at most [m]
CLEARANCE_TOL_M = 1e-6  # a replay may come this much closer than d_c (rounding of the written values)
POSITION_TOL_RAD = 1e-6  # beyond the joint limits
#: a joint moves (its Coulomb friction opposes its velocity) above this; below it, at a rest, the friction's
#: direction is its acceleration's: the written velocities are rounded (ROS 2 to 1e-9 rad/s), and a rounded
#: zero must not flip the Coulomb term
MOVING_RAD_S = 1e-6
RATE_WINDOW_S = 0.02  # the torque-rate profile of a replay: windows of at least this [s]
#: a replay's torque rate may exceed the limit by this: the plan sits at the limit, and a controller's smoothing
#: of its acceleration steps moves the slopes of a 20 ms profile by a few per cent even for a replay within
#: 1e-8 rad of it (docs/programs.md: ROS 2 at 1 kHz 1.008, servoj 1.024 on ur10_cell)
RATE_TOL = 0.05


@dataclass
class Context:
    """The station's robot, collision models and the welds' contacts, built once for every replay."""

    robot: object  # ecomotion.robot.robot.Robot
    cm: CollisionModel  # the whole robot and tool against the cell
    welds: dict  # weld name -> (T_weld pin.SE3, exempt collision models)
    d_c: float
    limit_tol: float = LIMIT_TOL
    step_m: float = STEP_M

    @classmethod
    def of_station(cls, st) -> "Context":
        d_c = st.settings.clearance_m
        welds = {}
        for name, ap in zip(st.weld_names, st.approaches):
            welds[name] = (pin.SE3(np.asarray(ap.T_weld, float)),
                           exempt_models(st.robot, st.environment, d_c, st.tips, ap.touched))
        return cls(st.robot, st.collision_model(), welds, d_c)


class Window:
    """A controller model seen from ``offset`` [s] for ``duration`` [s] (a piece of a whole-cycle stream)."""

    def __init__(self, model, offset: float, duration: float):
        self.model, self.offset, self.duration = model, float(offset), float(duration)
        k = np.asarray(model.knots, float) - self.offset
        self.knots = k[(k >= -1e-12) & (k <= self.duration + 1e-12)]

    def sample(self, times):
        return self.model.sample(self.offset + np.clip(np.asarray(times, float), 0.0, self.duration))


def _grid(duration: float, knots) -> np.ndarray:
    t = np.append(np.arange(0.0, duration, GRID_S), duration)
    return np.unique(np.concatenate([t, np.clip(np.asarray(knots, float), 0.0, duration)]))


def _clearance(ctx: Context, piece, sample, times: np.ndarray) -> tuple[float, tuple[str, str], float, int]:
    """(smallest clearance, its pair, its time, samples) of the replayed piece (module docstring)."""
    cm, robot = ctx.cm, ctx.robot
    weld = ctx.welds.get(piece.label) if piece.kind in ("approach", "weld", "depart") else None
    data = robot.model.createData()
    best = [np.inf, ("", ""), 0.0, 0]
    track = cm.tracker()

    def query(t, q, moved):
        """Query at q (``moved``: bound since the tracker's last query, None: fresh); True if the whole model
        was queried (the tracker's bound starts again)."""
        best[3] += 1
        exempt = weld is not None and piece.kind == "weld"
        if weld is not None and not exempt:
            exempt = weld_height(robot, data, q, weld[0]) < exempt_length(ctx.d_c)
        c = min((m.clearance(q) for m in weld[1]), key=lambda x: x.phi) if exempt else track.clearance(q, moved)
        if c.phi < best[0]:
            best[:3] = [c.phi, c.pair, float(t)]
        return not exempt

    if not piece.moving:
        q, _, _ = sample(np.array([0.0]))
        query(0.0, q[0], None)
        return best[0], best[1], best[2], best[3]
    q, _, _ = sample(times)
    b = cm.step_bounds(q)  # how far any robot point can move in each step [m]
    if np.any(b > ctx.step_m):  # steps that move more than step_m get samples in between
        extra = [np.linspace(times[i], times[i + 1], int(np.ceil(b[i] / ctx.step_m)) + 1)[1:-1]
                 for i in np.nonzero(b > ctx.step_m)[0]]
        times = np.unique(np.concatenate([times, *extra]))
        q, _, _ = sample(times)
        b = cm.step_bounds(q)
    moved = None if not query(times[0], q[0], None) else 0.0
    acc = 0.0
    for i in range(len(b)):
        acc += b[i]
        moved = None if moved is None else moved + b[i]
        if acc >= ctx.step_m or i == len(b) - 1:
            if query(times[i + 1], q[i + 1], moved):
                moved = 0.0
            acc = 0.0
    return best[0], best[1], best[2], best[3]


def _windows(traj, width: float, rests=()) -> list[np.ndarray]:
    """The plan's intervals grouped, in order, into windows that last at least ``width`` [s] and span no
    rest (node indices ``rests``: a window ends there; the last window before a rest or the end takes what
    is left)."""
    h = traj.interval_h
    rests = set(int(r) for r in rests)
    out, cur, span, run_start = [], [], 0.0, 0
    for k in range(len(h)):
        cur.append(k)
        span += h[k]
        end = k + 1 in rests or k == len(h) - 1
        if span >= width - 1e-12 or end:
            if span < width - 1e-12 and len(out) > run_start:  # a short rest of the run joins its last window
                out[-1] = np.concatenate([out[-1], cur])
            else:
                out.append(np.array(cur))
            cur, span = [], 0.0
            if end:
                run_start = len(out)
    return out


def rate_ratio(robot, traj, sample, width: float, per_interval: int = 8) -> float:
    """The largest |slope| / rho of a motion's gearbox-torque profile on the plan's grid coarsened to
    ``width``: the link-side torque (no rotor inertia, no friction) of ``sample`` averaged over windows of
    the plan's intervals that last at least ``width`` (at the window's middle), and g(q) at the plan's
    rests. With ``width`` 0 and ``sample`` the plan itself it is the plan's own profile to second order."""
    rate = getattr(robot, "torque_rate", None)
    if rate is None or len(traj.qdd) == 0:
        return float("nan")
    model = robot.model
    _, hold_nodes, _, _ = profile_parts(model, traj)
    frac = (np.arange(per_interval) + 0.5) / per_interval
    h = traj.interval_h
    ts = (traj.t[:-1, None] + h[:, None] * frac[None, :]).reshape(-1)
    q, qd, qdd = sample(ts)
    data = model.createData()
    link = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(len(ts))])
    link = (link - np.asarray(model.armature, float)[None, :] * qdd).reshape(len(h), per_interval, -1).mean(axis=1)
    t_w, tau_w = [], []
    for w in _windows(traj, width, hold_nodes):
        t_w.append(0.5 * (traj.t[w[0]] + traj.t[w[-1] + 1]))
        tau_w.append((link[w] * h[w, None]).sum(axis=0) / h[w].sum())
    qh, _, _ = sample(traj.t[hold_nodes])
    times = np.concatenate([t_w, traj.t[hold_nodes]])
    tau = np.vstack([np.array(tau_w), gravity_rows(model, qh)])
    key = np.concatenate([np.array(t_w) + 1e-12, traj.t[hold_nodes]])  # a rest comes before a window starting there
    order = np.argsort(key, kind="stable")
    r = np.abs(slopes(times[order], tau[order])) / rate.limits
    return float(np.max(r, initial=0.0))


def check_piece(ctx: Context, piece, replayed, tolerance_rad, at_knots: bool = False,
                clearance: bool = True) -> dict:
    """The replay of one piece against its plan: the columns of :data:`~ecomotion.results.columns.REPLAY`
    from ``deviation_rad`` to ``reason`` (module docstring), and ``failed``, the kinds of what it broke
    (deviation, clearance, velocity, torque, torque_rate, range; the callers drop it from the rows).
    ``replayed``: the controller's motion of the piece in its own time (``duration``, ``knots``,
    ``sample``); ``tolerance_rad``: one value or one per joint; ``clearance`` False: without the
    clearance (a quicker look while the program is made)."""
    robot = ctx.robot
    plan = piece.motion()
    D = max(piece.duration_s, replayed.duration)
    times = _grid(D, replayed.knots)
    qp, _, _ = plan.sample_all(np.minimum(times, piece.duration_s))
    q, qd, qdd = replayed.sample(times)
    at = np.isin(times, np.clip(replayed.knots, 0.0, D)) if at_knots else np.ones(len(times), bool)
    dev = np.abs(q - qp)
    dev[~at] = 0.0
    tol = np.broadcast_to(np.asarray(tolerance_rad, float), (dev.shape[1],))
    over = dev.max(axis=0) / tol  # the joint that uses most of its tolerance is the one reported
    j = int(np.argmax(over)) if np.any(over > 1.0) else int(np.argmax(dev.max(axis=0)))
    i = int(np.argmax(dev[:, j]))
    data = robot.model.createData()
    tcp = float(np.max(np.linalg.norm(tcp_positions(robot, q[at]) - tcp_positions(robot, qp[at]), axis=1), initial=0.0))
    vr = np.abs(qd) / robot.qd_max
    direction = np.where(np.abs(qd) > MOVING_RAD_S, qd, qdd)
    tau = rnea_rows(robot.model, data, q, qd, qdd, robot.friction, direction)
    tr = np.abs(tau) / robot.u_max
    # the plan's own ratios at the same samples: it holds its limits at its collocation points, and between
    # them its dense torque may exceed them a little; a program is refused for what it adds to that
    tp = np.minimum(times, piece.duration_s)
    qp_, qdp, qddp = plan.sample_all(tp)
    plan_vr = float((np.abs(qdp) / robot.qd_max).max())
    plan_tr = float((np.abs(rnea_rows(robot.model, data, qp_, qdp, qddp, robot.friction,
                                      np.where(np.abs(qdp) > MOVING_RAD_S, qdp, qddp))) / robot.u_max).max())
    knots = np.asarray(replayed.knots, float)
    spacing = float(np.median(np.diff(knots))) if len(knots) > 1 else 0.0
    rate = rate_ratio(robot, piece.trajectory, replayed.sample, max(RATE_WINDOW_S, 2.0 * spacing)) if piece.moving \
        else float("nan")
    out_of_range = float(np.max(np.maximum(robot.q_lower - q, q - robot.q_upper), initial=-np.inf))
    phi, pair, phi_at, samples = _clearance(ctx, piece, replayed.sample, times) if clearance else \
        (np.inf, ("", ""), 0.0, 0)
    problems, failed = [], []
    if dev[i, j] > tol[j]:
        problems.append(f"deviation {dev[i, j]:.2e} rad > {tol[j]:.2e} rad ({robot.joint_names[j]} at "
                        f"{times[i]:.3f} s)")
        failed.append("deviation")
    if phi < ctx.d_c - CLEARANCE_TOL_M:
        problems.append(f"clearance {phi * 1000:.2f} mm < d_c {ctx.d_c * 1000:.1f} mm at {phi_at:.3f} s "
                        f"({pair[0]} and {pair[1]})")
        failed.append("clearance")
    if vr.max() > max(1.0, plan_vr) + ctx.limit_tol:
        problems.append(f"velocity {vr.max():.4f} of the limit (the plan's {plan_vr:.4f})")
        failed.append("velocity")
    if tr.max() > max(1.0, plan_tr) + ctx.limit_tol:
        problems.append(f"torque {tr.max():.4f} of the limit (the plan's {plan_tr:.4f})")
        failed.append("torque")
    if rate > 1 + RATE_TOL:
        problems.append(f"torque rate {rate:.4f} of the limit")
        failed.append("torque_rate")
    if out_of_range > POSITION_TOL_RAD:
        problems.append(f"joint range left by {out_of_range:.2e} rad")
        failed.append("range")
    return {"deviation_rad": float(dev[i, j]), "tolerance_rad": float(tol[j]),
            "deviation_joint": robot.joint_names[j] if dev[i, j] > 0 else "",
            "deviation_at_s": float(times[i]), "tcp_deviation_m": tcp, "min_clearance_m": float(phi),
            "clearance_pair": f"{pair[0]} and {pair[1]}" if pair[0] else "", "clearance_samples": int(samples),
            "velocity_ratio": float(vr.max()), "torque_ratio": float(tr.max()), "torque_rate_ratio": rate,
            "status": "refused" if problems else "ok", "reason": "; ".join(problems), "failed": tuple(failed)}
