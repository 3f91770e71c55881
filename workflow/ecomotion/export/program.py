"""The robot programs of a cycle: each format a robot has, written, read back, replayed and checked.

Which formats a robot gets is :mod:`.formats`' (ROS 2 every robot, URScript a robot with the UR joints,
RAPID the built-in IRB 6640). :func:`export_programs` writes each format's files for a robot's
timeline (:mod:`.timeline`), reads them back with the format's own reader, rebuilds the controller's
motion (:mod:`.controllers`) and checks it piece by piece against the plan (:mod:`.replay`). A format
with a refused piece, or whose cycle time or read-back is off, is refused as a whole: its files get
the suffix ``.refused`` (``cycle.mod.refused``, ``ros2.refused/``, ...), so that nothing that failed
its replay carries a program's name, and the log gets one line naming the piece.
"""

from __future__ import annotations

import logging
import math
import shutil
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import rapid, ros2, urscript
from .controllers import BlendedMoves, JointTrajectory, ServoStream
from .formats import NAMES
from .replay import Context, Window, check_piece

log = logging.getLogger("ecomotion")
FILES = {"rapid": ("cycle.mod",), "urscript": ("cycle.script",), "ros2": ("ros2", "program.mcap")}
REFUSED = ".refused"
TIME_TOL_S = 1e-6  # the pieces' messages against the cycle's: nanosecond rounding of either, summed over pieces


@dataclass(frozen=True)
class Settings:
    """The config's ``program`` section (config/config.yaml): rates, periods, tolerances."""

    ros2_rate_hz: float = 500.0
    ros2_tolerance_rad: float = 1e-4
    servo_period_s: float = urscript.PERIOD_E_SERIES_S
    servo_lookahead_s: float = 0.03
    servo_gain: float = 2000.0
    servo_tolerance_rad: float = 1e-4
    rapid_min_move_s: float = 0.02
    rapid_max_move_s: float = 0.2
    rapid_max_stretch: float = 1.5

    @classmethod
    def of(cls, program: dict) -> "Settings":
        r, u, s = program.get("ros2", {}), program.get("urscript", {}), program.get("rapid", {})
        d = cls()
        return cls(float(r.get("rate_hz", d.ros2_rate_hz)), float(r.get("tolerance_rad", d.ros2_tolerance_rad)),
                   float(u.get("period_s", d.servo_period_s)), float(u.get("lookahead_time_s", d.servo_lookahead_s)),
                   float(u.get("gain", d.servo_gain)), float(u.get("tolerance_rad", d.servo_tolerance_rad)),
                   float(s.get("min_move_s", d.rapid_min_move_s)), float(s.get("max_move_s", d.rapid_max_move_s)),
                   float(s.get("max_stretch", d.rapid_max_stretch)))


@dataclass(frozen=True)
class Info:
    """What the files say about where they come from, and the robot's part the formats need."""

    title: str  # station/scenario
    c_e: float
    joint_names: tuple[str, ...]
    locked_deg: dict = field(default_factory=dict)  # robot.locked_joints_deg (RAPID writes all six axes)
    tool: dict = field(default_factory=dict)  # the tool's mass_kg, com, inertia_kgm2 (RAPID's tooldata)
    plan: str = ""  # a cycle not of one weight: what it is (the allocation at takt); c_e is then NaN

    @property
    def what(self) -> str:
        return plan_label(self.c_e, self.plan)


def plan_label(c_e: float, plan: str = "") -> str:
    """How the files name the cycle: its weight, or its plan (the allocation at takt)."""
    return plan or f"c_e = {c_e:g}"


def _header(info: Info, what: str) -> list[str]:
    return [f"ecomotion: {info.title}, {info.what}: the whole cycle {what}",
            "replayed by ecomotion and checked against the planned motion (replay.parquet, replay.txt)"]


def _row(piece, fmt: str, c_e: float, replayed_s: float, targets: int, move_s: float, check: dict,
         stretch: float = 1.0) -> dict:
    check = {k: v for k, v in check.items() if k != "failed"}
    return dict(c_e=c_e, format=fmt, piece=piece.index, block=piece.block, segment=piece.segment, kind=piece.kind,
                label=piece.label, method=piece.method, start_s=piece.start_s, planned_s=piece.duration_s,
                replayed_s=replayed_s, stretch=stretch, targets=targets, move_s=move_s, **check)


def _cycle_row(fmt: str, tl, c_e: float, replayed_s: float, tol: float, rows: list[dict], cycle_tol_s: float,
               problems: list[str]) -> dict:
    """The whole cycle: the pieces' worst values, the cycle time (against the plan's and what the pieces'
    stretches add to it), and the first refusal."""
    bad = [r for r in rows if r["status"] != "ok"]
    added = float(sum(r["replayed_s"] - r["planned_s"] for r in rows if r.get("stretch", 1.0) > 1.0))
    if abs(replayed_s - tl.duration_s - added) > cycle_tol_s:
        problems = problems + [f"cycle time {replayed_s:.4f} s against {tl.duration_s:.4f} s planned"
                               + (f" and {added:.4f} s of stretches" if added else "")]
    if bad:
        problems = [f"{bad[0]['segment']} {bad[0]['kind']} {bad[0]['label']}: {bad[0]['reason']}"
                    + (f" (and {len(bad) - 1} more pieces)" if len(bad) > 1 else "")] + problems
    worst = lambda k, f=max: f([r[k] for r in rows if np.isfinite(r[k])], default=math.nan)  # noqa: E731
    dev = max(rows, key=lambda r: r["deviation_rad"]) if rows else {}
    low = min(rows, key=lambda r: r["min_clearance_m"]) if rows else {}
    return dict(c_e=c_e, format=fmt, piece=-1, block=-1, segment="", kind="cycle", label=tl.robot, method="",
                start_s=0.0, planned_s=tl.duration_s, replayed_s=replayed_s,
                stretch=max((r.get("stretch", 1.0) for r in rows), default=1.0),
                targets=int(sum(r["targets"] for r in rows)), move_s=worst("move_s", min), tolerance_rad=tol,
                deviation_rad=worst("deviation_rad"), deviation_joint=dev.get("deviation_joint", ""),
                deviation_at_s=dev.get("start_s", 0.0) + dev.get("deviation_at_s", 0.0),
                tcp_deviation_m=worst("tcp_deviation_m"), min_clearance_m=worst("min_clearance_m", min),
                clearance_pair=low.get("clearance_pair", ""), clearance_samples=int(sum(r["clearance_samples"] for r in rows)),
                velocity_ratio=worst("velocity_ratio"), torque_ratio=worst("torque_ratio"),
                torque_rate_ratio=worst("torque_rate_ratio"), status="refused" if problems else "ok",
                reason="; ".join(problems))


# -- ROS 2 ----------------------------------------------------------------------------------------
def write_ros2(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> None:
    """ros2/cycle.yaml, ros2/<NN>_<segment>_<kind>.yaml for every piece, and program.mcap."""
    names = list(info.joint_names)
    per = []
    for p in tl.pieces:
        m = p.motion()
        t = ros2.sample_times(p.duration_s, s.ros2_rate_hz, m.t0[1:]) if p.moving else np.array([0.0, p.duration_s])
        per.append(ros2.points(m, t))
    cyc = {k: [per[0][k].copy()] for k in per[0]}
    cyc["time"] = [per[0]["time"] + tl.pieces[0].start_s]
    for p, pts in zip(tl.pieces[1:], per[1:]):  # a piece's first point is the last one's end: one point
        cyc["accelerations"][-1][-1] = ros2.joined_acceleration(cyc["accelerations"][-1][-1], pts["accelerations"][0])
        for k in pts:
            cyc[k].append((pts[k] + p.start_s if k == "time" else pts[k])[1:].copy())
    cyc = {k: np.concatenate(v) for k, v in cyc.items()}
    d = folder / "ros2"
    d.mkdir(parents=True, exist_ok=True)
    head = _header(info, f"as {ros2.TYPE} (rad, rad/s, rad/s^2; points every {1 / s.ros2_rate_hz:g} s)")
    cycle_msg = ros2.message(names, cyc)
    (d / "cycle.yaml").write_text(ros2.to_yaml(cycle_msg, head))
    files, msgs = [], []
    for p, pts in zip(tl.pieces, per):
        f = d / f"{p.index:03d}_{p.segment}_{p.kind}.yaml"
        msg = ros2.message(names, pts)
        f.write_text(ros2.to_yaml(msg, head[:1] + [f"piece {p.index}: {p.name}, from its start"]))
        files.append(f)
        msgs.append((p.start_s, msg))
    ros2.write_mcap(folder / "program.mcap", cycle_msg, msgs, {"station": info.title, "c_e": info.c_e})


def replay_ros2(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> tuple[list[dict], dict]:
    """Read the ROS 2 files back (the YAML and the MCAP must agree), replay the cycle's message as the joint
    trajectory controller interpolates it and check every piece."""
    names = list(info.joint_names)
    d = folder / "ros2"
    files = [d / f"{p.index:03d}_{p.segment}_{p.kind}.yaml" for p in tl.pieces]
    problems = []
    got_names, arr = ros2.read_yaml((d / "cycle.yaml").read_text(), "ros2/cycle.yaml")
    if got_names != names:
        problems.append(f"ros2/cycle.yaml: joint_names {got_names} are not the robot's {names}")
    model = JointTrajectory(arr["time"], arr["positions"], arr["velocities"], arr["accelerations"])
    mc = ros2.read_mcap(folder / "program.mcap")
    mcap_cycle = mc.get(ros2.TOPIC, [])
    if len(mcap_cycle) != 1 or len(mc.get(ros2.PIECE_TOPIC, [])) != len(files):
        problems.append("program.mcap: not one cycle message and one message per piece")
    else:
        _, m_arr = ros2.from_message(mcap_cycle[0][2], "program.mcap")
        if m_arr["positions"].shape != arr["positions"].shape or \
                not np.allclose(m_arr["positions"], arr["positions"], atol=1e-8, rtol=0) or \
                not np.allclose(m_arr["time"], arr["time"], atol=1e-9, rtol=0):
            problems.append("program.mcap: its cycle differs from ros2/cycle.yaml")
    rows, offset = [], 0.0
    for p, f in zip(tl.pieces, files):
        _, pa = ros2.read_yaml(f.read_text(), f"ros2/{f.name}")
        sel = (arr["time"] >= offset - TIME_TOL_S) & (arr["time"] <= offset + pa["time"][-1] + TIME_TOL_S)
        if sel.sum() != len(pa["time"]) or not np.allclose(arr["positions"][sel], pa["positions"], atol=1e-8, rtol=0):
            problems.append(f"ros2/{f.name}: not the cycle's points of piece {p.index}")
        dur = float(pa["time"][-1])
        chk = check_piece(ctx, p, Window(model, offset, dur), s.ros2_tolerance_rad)
        rows.append(_row(p, "ros2", info.c_e, dur, len(pa["time"]), float(np.median(np.diff(pa["time"]))), chk))
        offset += dur
    return rows, _cycle_row("ros2", tl, info.c_e, float(arr["time"][-1]), s.ros2_tolerance_rad, rows, 1e-6, problems)


# -- URScript -------------------------------------------------------------------------------------
def write_urscript(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> None:
    """cycle.script: the whole cycle as one servoj stream at the controller period."""
    names = list(info.joint_names)
    times = urscript.stream_times(tl.duration_s, s.servo_period_s)
    q_all, _ = tl.motion.sample(np.minimum(times, tl.motion.duration))
    ends = np.array([p.end_s for p in tl.pieces])
    which = np.minimum(np.searchsorted(ends, times - 1e-12, side="left"), len(ends) - 1)
    pieces = [(p.index, p.name, urscript.to_ur(q_all[which == k], names), not p.moving)
              for k, p in enumerate(tl.pieces)]
    head = _header(info, f"streamed with servoj every {s.servo_period_s:g} s (rad; base, shoulder, elbow, wrist 1-3)")
    text = urscript.write(head, urscript.to_ur(tl.pieces[0].q, names)[0], pieces, s.servo_period_s,
                          s.servo_lookahead_s, s.servo_gain)
    (folder / "cycle.script").write_text(text)


def replay_urscript(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> tuple[list[dict], dict]:
    """Read cycle.script back, rebuild the servo stream (setpoints at their periods) and check every piece
    on the cycle's time axis."""
    names = list(info.joint_names)
    start, rp, got = urscript.read((folder / "cycle.script").read_text())
    problems = []
    if rp and not math.isclose(got.get("period_s", 0.0), s.servo_period_s, rel_tol=1e-9):
        problems.append(f"cycle.script: servoj t={got.get('period_s')} is not the period {s.servo_period_s}")
    sp = np.vstack([urscript.from_ur(x, names) for _, x, _ in rp if len(x)])
    periods = np.concatenate([t for _, _, t in rp])
    stream = ServoStream(urscript.from_ur(start, names)[0], sp, periods)
    periods_of = {i: t for i, _, t in rp}
    rows = []
    for p in tl.pieces:
        chk = check_piece(ctx, p, Window(stream, p.start_s, p.duration_s), s.servo_tolerance_rad, at_knots=True)
        t = periods_of.get(p.index, np.zeros(0))
        rows.append(_row(p, "urscript", info.c_e, float(t.sum()), len(t), float(np.median(t)) if len(t) else math.nan,
                         chk))
    return rows, _cycle_row("urscript", tl, info.c_e, stream.duration, s.servo_tolerance_rad, rows,
                            s.servo_period_s + 1e-9, problems)


# -- RAPID ----------------------------------------------------------------------------------------
LIMITS = {"velocity", "torque", "torque_rate"}  # what slowing a piece's moves down mends
STRETCH_TOL = 1e-4  # the bisection of a stretch stops this close to the smallest that holds [-]


def rapid_tolerance(p, s: Settings) -> np.ndarray:
    """Per joint, the deviation a piece's RAPID replay may have from its plan: the interpolation bound
    (:func:`.rapid.interpolation_bound`) of the densest moves the settings allow, as many as fit in the
    piece at ``min_move_s`` or more each; the plan's and the settings', not the program's (a coarser
    program gets no looser tolerance)."""
    M = max(2, math.floor(p.duration_s / s.rapid_min_move_s + 1e-9))
    return rapid.interpolation_bound(p.trajectory, [p.duration_s / M] * M)


def _blended(P: np.ndarray, T: float, stretch: float = 1.0) -> BlendedMoves:
    M = len(P) - 1
    return BlendedMoves(P[0], [("move", P[k], T * stretch, k == M) for k in range(1, M + 1)])


def _stretch(ctx: Context, p, P: np.ndarray, T: float, tol: np.ndarray, s: Settings) -> float:
    """The smallest factor (bisection to :data:`STRETCH_TOL`) by which the moves' \\T of one piece must grow
    for the replay to hold the velocity, torque and torque-rate limits (compared with the plan slowed as
    much: the same path, so the deviation and the clearance do not change): the velocity and the torque
    within the limits themselves or the plan's own dense ratio, without the verdict's tolerance (that is
    for the plan's and the replay's sampling, not for a program that is slowed anyway); inf if not even
    ``max_stretch`` does."""
    robot = ctx.robot
    strict = replace(ctx, limit_tol=0.0)

    def holds(f):
        chk = check_piece(strict, p.stretched(f, robot.model, robot.friction), _blended(P, T, f), tol, clearance=False)
        return not LIMITS & set(chk["failed"])

    lo, hi = 1.0, s.rapid_max_stretch
    if not holds(hi):
        return math.inf
    while hi - lo > STRETCH_TOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if holds(mid) else (mid, hi)
    return math.ceil(hi / STRETCH_TOL) * STRETCH_TOL


def _rapid_moves(ctx: Context, p, s: Settings, stretch_ok: bool = True) -> tuple[np.ndarray, float, float]:
    """(targets, move time, stretch) of a moving piece: the fewest evenly timed moves (no longer than
    max_move_s, no shorter than min_move_s) whose replay stays within :func:`rapid_tolerance` and the
    clearance. Each count tries the free fit of the targets
    and the fit within the plan's range (:func:`.rapid.place_targets`); where neither holds the limits at
    the planned times, the one that needs the smaller stretch has its moves slowed by it
    (:func:`_stretch`; not for a cell's robot, ``stretch_ok`` False). If no count does, the densest
    (its replay refuses it). The limits are the limits themselves here (or the plan's own dense ratio),
    without the verdict's tolerance."""
    D = p.duration_s
    M = max(2, math.ceil(D / s.rapid_max_move_s))
    robot = ctx.robot
    strict = replace(ctx, limit_tol=0.0)  # as _stretch: the program aims at the limits themselves
    tol = rapid_tolerance(p, s)
    while True:
        best = None
        for within in (False, True):
            P, T = rapid.place_targets(p.trajectory, M, within)
            quick = check_piece(strict, p, _blended(P, T), tol, clearance=False)
            if set(quick["failed"]) - LIMITS:
                continue  # the deviation or the range: a denser count, not a stretch
            f = 1.0 if not quick["failed"] else _stretch(ctx, p, P, T, tol, s) if stretch_ok else math.inf
            if best is None or f < best[2]:
                best = (P, T, f)
            if f == 1.0:
                break
        if best is not None and math.isfinite(best[2]):
            P, T, f = best
            full = check_piece(ctx, p.stretched(f, robot.model, robot.friction), _blended(P, T, f), tol)
            if full["status"] == "ok":
                return P, T, f
        nxt = max(M + 1, math.ceil(M * 1.25))
        if D / nxt < s.rapid_min_move_s:  # none holds: the densest, unstretched (its replay refuses it)
            return (best[0], best[1], 1.0) if best is not None else (P, T, 1.0)
        M = nxt


def _tool(robot, load: dict) -> str:
    model = robot.model
    flange = model.frames[model.getFrameId(robot.flange)]
    tcp = model.frames[robot.tcp_frame]
    M = flange.placement.inverse() * tcp.placement
    return rapid.tooldata(1000.0 * M.translation, rapid._quaternion_wxyz(M.rotation), load) if \
        flange.parentJoint == tcp.parentJoint else rapid.tooldata(np.zeros(3), np.array([1.0, 0, 0, 0]), load)


def write_rapid(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> None:
    """cycle.mod: every moving piece's targets (:func:`_rapid_moves`), the dwells and waits as WaitTime."""
    names = list(info.joint_names)
    bodies = []
    for p in tl.pieces:
        if p.moving:
            P, T, f = _rapid_moves(ctx, p, s, stretch_ok=not tl.scheduled)
            bodies.append((p.index, p.name + (f" (moves slowed x{f:.4f})" if f > 1.0 else ""),
                           ("moves", rapid.to_degrees(P, names, info.locked_deg), round(T * f, rapid.TIME_DIGITS))))
        else:
            bodies.append((p.index, p.name, ("wait", p.duration_s)))
    head = _header(info, "as MoveAbsJ \\T moves (rax_1..rax_6 [deg] = joint_1..joint_6 [rad] * 180/pi)")
    text = rapid.write(head, rapid.to_degrees(tl.pieces[0].q, names, info.locked_deg)[0], bodies,
                       _tool(ctx.robot, info.tool))
    (folder / "cycle.mod").write_text(text)


def replay_rapid(ctx: Context, tl, s: Settings, folder: Path, info: Info) -> tuple[list[dict], dict]:
    """Read cycle.mod back, rebuild every piece's blended moves from the robot's position and check it: a
    piece whose moves last longer than planned (a stretch) against its plan slowed as much, within
    :func:`rapid_tolerance`. A stretch beyond max_stretch,
    a cell robot's stretch (its schedule's times keep it clear of the other robots) and a piece faster
    than planned are refused."""
    names = list(info.joint_names)
    start, rp = rapid.read((folder / "cycle.mod").read_text())
    problems = []
    q = rapid.from_degrees(start, names)[0]
    robot = ctx.robot
    by_index = {i: steps for i, steps in rp}
    rows, total = [], 0.0
    for p in tl.pieces:
        steps = [("move", rapid.from_degrees(st[1], names)[0], st[2], st[3]) if st[0] == "move" else st
                 for st in by_index.get(p.index, [])]
        motion = BlendedMoves(q, steps)
        moves = [st[2] for st in steps if st[0] == "move"]
        f = motion.duration / p.duration_s if p.moving and p.duration_s > 0 else 1.0
        f = 1.0 if abs(f - 1.0) <= 1e-6 * (len(moves) + 1) / max(p.duration_s, 1e-9) else f  # the \\T's digits
        tol = rapid_tolerance(p, s) if p.moving else \
            np.full(len(names), math.radians(10.0 ** -rapid.DEG_DIGITS))  # standing: the written digits
        chk = check_piece(ctx, p.stretched(max(f, 1.0), robot.model, robot.friction), motion, tol)
        extra = []
        if f < 1.0:
            extra.append(f"{f:.4f} of the planned time (faster than planned)")
        elif f > s.rapid_max_stretch + STRETCH_TOL:
            extra.append(f"moves slowed x{f:.4f}, beyond max_stretch {s.rapid_max_stretch:g}")
        elif f > 1.0 and tl.scheduled:
            extra.append(f"moves slowed x{f:.4f}: a cell's robot keeps its schedule's times")
        if extra:
            chk["status"] = "refused"
            chk["reason"] = "; ".join([x for x in (chk["reason"],) if x] + extra)
        targets = np.array([st[1] for st in steps if st[0] == "move"]).reshape(-1, len(names))
        beyond = np.maximum(robot.q_lower - targets, targets - robot.q_upper).max(initial=-np.inf)
        if beyond > 1e-9:
            chk["status"] = "refused"
            chk["reason"] = "; ".join(x for x in (chk["reason"], f"a target beyond the joint range by {beyond:.2e} rad")
                                      if x)
        rows.append(_row(p, "rapid", info.c_e, motion.duration, len(moves), float(np.median(moves)) if moves else math.nan,
                         chk, f))
        total += motion.duration
        q = motion.end
    n_moves = sum(r["targets"] for r in rows)
    tol = max((r["tolerance_rad"] for r in rows if r["targets"]), default=math.nan)
    return rows, _cycle_row("rapid", tl, info.c_e, total, tol, rows,
                            1e-6 * (n_moves + len(rows)), problems)


WRITERS = {"rapid": write_rapid, "urscript": write_urscript, "ros2": write_ros2}
REPLAYS = {"rapid": replay_rapid, "urscript": replay_urscript, "ros2": replay_ros2}


def export_programs(ctx: Context, tl, formats, settings: Settings, folder: str | Path, info: Info) -> tuple[list, list]:
    """Write, read back and replay every format in ``formats`` into ``folder``: (rows of
    :data:`~ecomotion.results.columns.REPLAY`, one line per format). A refused format's files are renamed
    with :data:`REFUSED`."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows, lines = [], []
    for fmt in formats:
        WRITERS[fmt](ctx, tl, settings, folder, info)
        piece_rows, cycle = REPLAYS[fmt](ctx, tl, settings, folder, info)
        rows += piece_rows + [cycle]
        if cycle["status"] != "ok":
            for name in FILES[fmt]:
                src = folder / name
                dst = folder / (name + REFUSED)
                if dst.exists():
                    shutil.rmtree(dst) if dst.is_dir() else dst.unlink()
                src.rename(dst)
            line = f"{info.title} {info.what}: {NAMES[fmt]} refused: {cycle['reason']}"
            log.warning(line)
        else:
            line = (f"{info.title} {info.what}: {NAMES[fmt]} ok: {', '.join(FILES[fmt])}; cycle "
                    f"{cycle['replayed_s']:.3f} s (planned {cycle['planned_s']:.3f} s), {cycle['targets']} "
                    f"{'setpoints' if fmt == 'urscript' else 'moves' if fmt == 'rapid' else 'points'}, deviation "
                    f"{cycle['deviation_rad']:.2e} rad (TCP {cycle['tcp_deviation_m'] * 1000:.3f} mm), clearance "
                    f"{cycle['min_clearance_m'] * 1000:.2f} mm, velocity {cycle['velocity_ratio']:.3f}, torque "
                    f"{cycle['torque_ratio']:.3f}" + ("" if not np.isfinite(cycle["torque_rate_ratio"]) else
                                                      f", torque rate {cycle['torque_rate_ratio']:.3f}"))
            log.info(line)
        lines.append(line)
    return rows, lines


def refused_rows(formats, c_e: float, robot: str, reason: str) -> list[dict]:
    """The cycle row of every format when there is no cycle to write (a segment without a motion, a failed
    weld move, a cell without a schedule): refused, with the reason."""
    return [dict(c_e=c_e, format=f, piece=-1, block=-1, kind="cycle", label=robot, status="refused", reason=reason)
            for f in formats]


def summary(title: str, c_e: float, rows: list[dict], lines: list[str], plan: str = "") -> str:
    """replay.txt: one line per format, then its pieces that were refused."""
    out = [f"Robot programs of {title} at {plan_label(c_e, plan)}: each format written, read back, replayed by its "
           "controller model and checked against the planned cycle (replay.parquet)"] + [f"  {x}" for x in lines]
    for r in rows:
        if r["status"] != "ok" and r["piece"] >= 0:
            out.append(f"  {NAMES[r['format']]} piece {r['piece']} ({r['segment']} {r['kind']} {r['label']}): {r['reason']}")
    return "\n".join(out) + "\n"
