"""Robot programs (ecomotion.export: timeline, rapid, urscript, ros2, controllers, replay, program).

Per format: its units and names; a round trip (write, read back with the format's reader, rebuild the
controller's motion) reproduces the planned cycle; a deliberately coarsened program whose motion cuts
the corner of the planned path over a wall is refused, naming the piece, and it really cuts into the
wall (an independent dense look at the coarsened motion). The cycles: the tiny station (IRB 6640, the
default dynamics: drive model and torque-rate limit) with its welds' approach and depart moves and a
dwell, and the UR10 of ur10_tiny; both move over their wall along a path that clears it by less than a
millimetre above d_c.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from ecomotion.dynamics.objective import Objective
from ecomotion.export import controllers, rapid, ros2, timeline, urscript
from ecomotion.export.formats import formats_for
from ecomotion.export.program import REFUSED, REPLAYS, Info, Settings, export_programs
from ecomotion.export.replay import Context
from ecomotion.moves.weld import weld_moves
from ecomotion.station.check import load_station
from ecomotion.timing import TimingSettings, tune_velocity

ROOT = Path(__file__).resolve().parents[2]
DWELL_S = 0.3
SLOWER = 1.25  # the IRB 6640's moves: the time-optimal ones stretched (RAPID's blends would leave its torque limits)


def _tuned(robot, path, N, slower: float = 1.0):
    """The time-optimal motion along the path, ``slower`` times as long (an optimised motion's pace: the
    time-optimal one sits at the torque limits, where any controller's interpolation leaves them)."""
    res = tune_velocity(robot.model, np.asarray(path, float), robot.qd_max, robot.u_max, Objective(c_e=0.0),
                        TimingSettings(N=N), friction=robot.friction, rate=robot.torque_rate)
    tr = res.trajectory
    if slower == 1.0:
        return tr
    return type(tr)(tr.h * slower, tr.N, tr.q, tr.qd / slower, tr.qdd / slower ** 2, tr.u)  # u unused: replays run RNEA


def _via(st):
    """A configuration above the wall between the two welds' approach points: their middle with joint 2
    (the shoulder) turned back until the path through it clears the wall, by the certificate."""
    cm = st.collision_model()
    qa, qb = st.approaches[0].q, st.approaches[1].q
    for d2 in np.radians(np.arange(1, 41)):
        v = 0.5 * (qa + qb)
        v[1] -= d2
        if cm.certify_path(np.array([qa, v, qb]))[0]:
            return v
    raise AssertionError("no via over the wall")


def _moves(st, w):
    return {(r.weld, r.move): r.trajectory for r in weld_moves(st.robot, st.environment, st.settings.clearance_m,
                                                                 st.tips, st.weld_names[w], st.welds[w],
                                                                 st.approaches[w], st.settings.N)}


@pytest.fixture(scope="module")
def irb(tiny_default):
    """The tiny station's whole cycle: home -> left -> (over the wall) right -> home, each weld with its
    approach, a 0.3 s dwell and its depart move."""
    st = dataclasses.replace(tiny_default, settings=dataclasses.replace(tiny_default.settings, process={
        "weld_times_s": [DWELL_S, DWELL_S], "fixed_time_s": 0.0, "takt_s": None}))
    qa, qb = st.approaches[0].q, st.approaches[1].q
    N = st.settings.N
    parts = [(0, "velocity_tuned", _tuned(st.robot, [st.home, qa], N, SLOWER)),
             (1, "velocity_tuned", _tuned(st.robot, [qa, _via(st), qb], N, SLOWER)),
             (2, "velocity_tuned", _tuned(st.robot, [qb, st.home], N, SLOWER))]
    cycle, why = timeline.station_cycle(st.name, st, parts, _moves(st, 0) | _moves(st, 1))
    assert cycle is not None, why
    return st, timeline.timeline(cycle), cycle


@pytest.fixture(scope="module")
def ur():
    """The UR10 of ur10_tiny: left -> (over the wall) right, its approach, dwell and depart, then home."""
    st = load_station(ROOT / "stations" / "ur10_tiny")
    qa, qb = st.approaches[0].q, st.approaches[1].q
    N = st.settings.N
    m = _moves(st, 1)
    blocks = (timeline.block(st.name, 0, "seg00", "left -> right", _tuned(st.robot, [qa, _via(st), qb], N),
                             ("right", m[("right", "approach")], DWELL_S, m[("right", "depart")], st.welds[1]),
                             "velocity_tuned"),
              timeline.block(st.name, 1, "seg01", "right -> home", _tuned(st.robot, [qb, st.home], N), None,
                             "velocity_tuned"))
    cycle = timeline.Cycle(st.name, blocks, st.home)
    return st, timeline.timeline(cycle), cycle


def _info(st, **kw):
    return Info(st.name, 0.0, tuple(st.robot.joint_names), **kw)


@pytest.fixture(scope="module")
def irb_programs(irb, tmp_path_factory):
    st, tl, _ = irb
    folder = tmp_path_factory.mktemp("irb")
    rows, lines = export_programs(Context.of_station(st), tl, ["rapid", "ros2"], Settings(), folder,
                                  _info(st, tool={"mass_kg": 28.0, "com": [0, 0.03, 0.16],
                                                  "inertia_kgm2": [0.45, 0.5, 0.12, 0, 0, 0]}))
    return folder, rows, lines


@pytest.fixture(scope="module")
def ur_programs(ur, tmp_path_factory):
    st, tl, _ = ur
    folder = tmp_path_factory.mktemp("ur")
    rows, lines = export_programs(Context.of_station(st), tl, ["urscript", "ros2"], Settings(), folder, _info(st))
    return folder, rows, lines


# -- the timeline ------------------------------------------------------------------------------------
def test_the_whole_cycle_has_every_piece_in_order(irb):
    st, tl, _ = irb
    kinds = [(p.segment, p.kind, p.label) for p in tl.pieces]
    assert kinds == [("seg00", "move", "home -> left"), ("seg00", "approach", "left"), ("seg00", "weld", "left"),
                     ("seg00", "depart", "left"), ("seg01", "move", "left -> right"), ("seg01", "approach", "right"),
                     ("seg01", "weld", "right"), ("seg01", "depart", "right"), ("seg02", "move", "right -> home")]
    for a, b in zip(tl.pieces[:-1], tl.pieces[1:]):  # back to back, each starting where the last one ends
        assert b.start_s == pytest.approx(a.end_s, abs=1e-12)
        assert np.allclose(b.motion().start, a.motion().end, atol=1e-9)
    assert [p.duration_s for p in tl.pieces if p.kind == "weld"] == pytest.approx([DWELL_S, DWELL_S])
    assert tl.duration_s == pytest.approx(tl.motion.duration)
    assert np.allclose(tl.motion.at(tl.pieces[2].start_s + 0.1), st.welds[0], atol=1e-9)  # standing at the weld


def test_a_cells_schedule_puts_waits_before_the_blocks(irb):
    st, tl, cycle = irb
    ends = np.cumsum([b.duration for b in cycle.blocks])
    rows = [{"robot": st.name, "block": k, "kind": "move", "start_s": float(s)}
            for k, s in enumerate([0.5, ends[0] + 0.5 + 0.25, ends[1] + 0.75 + 1.0])]
    waited = timeline.timeline(cycle, timeline.schedule_starts(rows, st.name))
    waits = [p for p in waited.pieces if p.kind == "wait"]
    assert [p.duration_s for p in waits] == pytest.approx([0.5, 0.25, 1.0])
    assert [p.label for p in waits] == ["home", "left (approach point)", "right (approach point)"]
    assert waited.duration_s == pytest.approx(tl.duration_s + 1.75)
    with pytest.raises(ValueError, match="block 1 .* before block 0 ends"):
        timeline.timeline(cycle, [0.0, 0.1, ends[1] + 1.0])


# -- conventions: units and names, one test per format ------------------------------------------------
def test_rapid_writes_degrees_in_abbs_axes(irb_programs):
    q = np.radians([[10.0, -20.0, 30.0, -40.0, 50.0, -60.0]])
    assert np.allclose(rapid.to_degrees(q, rapid.JOINTS), [[10, -20, 30, -40, 50, -60]])
    assert np.allclose(rapid.from_degrees([[10, -20, 30, -40, 50, -60]], rapid.JOINTS), q)
    # a robot with locked joints (two_dof): the locked axes at their locked values
    deg = rapid.to_degrees(np.radians([[5.0, 7.0]]), ("joint_2", "joint_3"),
                           {"joint_1": 0, "joint_4": 0, "joint_5": 45, "joint_6": 0})
    assert np.allclose(deg, [[0, 5, 7, 0, 45, 0]])
    with pytest.raises(ValueError, match="joint_4 is neither"):
        rapid.to_degrees(np.zeros((1, 2)), ("joint_2", "joint_3"), {"joint_1": 0})
    assert rapid.AXES == ("rax_1", "rax_2", "rax_3", "rax_4", "rax_5", "rax_6")
    assert formats_for("irb6640", rapid.JOINTS) == ["rapid", "ros2"]
    assert formats_for("ur10", urscript.JOINTS) == ["urscript", "ros2"]
    assert formats_for(None, ("a", "b")) == ["ros2"]
    text = (irb_programs[0] / "cycle.mod").read_text()
    moves = re.findall(r"MoveAbsJ \[\[([^\]]+)\],\[([^\]]+)\]\]\\NoEOffs, v1000\\T:=([0-9.]+), (fine|z200), eco_tool;",
                       text)
    assert len(moves) > 10
    assert all(e == "9E9,9E9,9E9,9E9,9E9,9E9" for _, e, _, _ in moves)  # no external axes
    axes = np.array([[float(x) for x in a.split(",")] for a, _, _, _ in moves])
    assert np.abs(axes).max() > 30.0  # degrees: the tiny cycle turns joint 6 by about 100 deg
    assert "PERS tooldata eco_tool := [TRUE,[[0.0,0.0,450.0],[1.000000,0.000000,0.000000,0.000000]],[28," in text
    with pytest.raises(ValueError, match="external axes"):
        rapid.read(text.replace("9E9,9E9,9E9,9E9,9E9,9E9]]\\NoEOffs", "0,9E9,9E9,9E9,9E9,9E9]]\\NoEOffs", 2))


def test_the_built_in_irb6640_has_ros_industrials_zero_and_directions():
    """rax_i = joint_i x 180/pi holds if our URDF's joints are ROS-Industrial's: the flange of
    abb_irb6640_support's irb6640_185_280_macro.xacro (ros-industrial/abb @77db19bd: joint origins
    (0 0 0.780), (0.320 0 0), (0 0 1.075), (0 0 0.2), (1.392 0 0), (0.2 0 0); axes z y y x y x; tool0 at
    rpy 0 pi/2 0, no offsets) lies where ours does at any configuration."""
    model = pin.buildModelFromUrdf(str(ROOT / "workflow/ecomotion/robot/robots/irb6640/irb6640.urdf"))
    data = model.createData()
    tool0 = model.getFrameId("tool0")
    origins = [(0, 0, 0.780), (0.320, 0, 0), (0, 0, 1.075), (0, 0, 0.2), (1.392, 0, 0), (0.2, 0, 0)]
    axes = ["z", "y", "y", "x", "y", "x"]
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        M = pin.SE3.Identity()
        for o, a, x in zip(origins, axes, q):
            M = M * pin.SE3(np.eye(3), np.array(o, float)) * pin.SE3(pin.utils.rotate(a, x), np.zeros(3))
        M = M * pin.SE3(pin.utils.rotate("y", np.pi / 2), np.zeros(3))
        pin.framesForwardKinematics(model, data, q)
        assert np.allclose(data.oMf[tool0].homogeneous, M.homogeneous, atol=1e-12)
    assert rapid.SIGN == (1.0,) * 6 and rapid.OFFSET_DEG == (0.0,) * 6


def test_urscript_writes_radians_in_urs_joint_order(ur_programs):
    names = ("elbow_joint", "shoulder_pan_joint", "wrist_3_joint", "shoulder_lift_joint", "wrist_1_joint",
             "wrist_2_joint")
    q = np.array([[3.0, 1.0, 6.0, 2.0, 4.0, 5.0]])  # each joint's value is its place in URScript's order
    assert np.allclose(urscript.to_ur(q, names), [[1, 2, 3, 4, 5, 6]])
    assert np.allclose(urscript.from_ur(urscript.to_ur(q, names), names), q)
    assert urscript.JOINTS == ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                               "wrist_2_joint", "wrist_3_joint")
    assert urscript.supports(names) and not urscript.supports(rapid.JOINTS)
    text = (ur_programs[0] / "cycle.script").read_text()
    servo = re.findall(r"servoj\(\[([^\]]+)\], t=([0-9.]+), lookahead_time=([0-9.]+), gain=([0-9.]+)\)", text)
    assert {(t, la, g) for _, t, la, g in servo} == {("0.002", "0.03", "2000")}
    values = np.array([[float(x) for x in v.split(",")] for v, _, _, _ in servo])
    assert np.abs(values).max() < 2 * np.pi and np.abs(values).max() > 1.0  # radians (the UR10 at -90 deg: -1.57)
    assert re.search(r"while i < \d+:", text) and text.rstrip().endswith("ecomotion_cycle()")
    with pytest.raises(ValueError, match="line 3"):
        urscript.read("def p():\n  movej([0,0,0,0,0,0], a=1, v=1)\n  speedj([0,0,0,0,0,0], 1, 1)\nend\n")


def test_ros2_writes_radians_and_ros_durations(irb_programs, irb):
    st, tl, _ = irb
    assert ros2.duration(1.5) == {"sec": 1, "nanosec": 500_000_000}
    assert ros2.duration(2.0000000004) == {"sec": 2, "nanosec": 0}
    assert ros2.seconds({"sec": 3, "nanosec": 250_000_000}) == 3.25
    with pytest.raises(ValueError):
        ros2.duration(-0.1)
    with pytest.raises(ValueError):
        ros2.seconds({"sec": 0, "nanosec": 1_000_000_000})
    folder = irb_programs[0]
    msg = yaml.safe_load((folder / "ros2" / "cycle.yaml").read_text())
    assert msg["joint_names"] == list(st.robot.joint_names)
    assert msg["points"][0]["time_from_start"] == {"sec": 0, "nanosec": 0}
    last = msg["points"][-1]
    assert ros2.seconds(last["time_from_start"]) == pytest.approx(tl.duration_s, abs=1e-9)
    assert np.allclose(last["velocities"], 0.0)  # a controller takes only a trajectory that ends at rest
    assert np.allclose(last["positions"], st.home, atol=1e-8)  # radians, the robot's own joint order
    mc = ros2.read_mcap(folder / "program.mcap")
    assert {s for _, s, _ in mc[ros2.TOPIC]} == {ros2.TYPE}
    assert len(mc[ros2.PIECE_TOPIC]) == len(tl.pieces)
    assert [t for t, _, _ in mc[ros2.PIECE_TOPIC]] == [round(p.start_s * 1e9) for p in tl.pieces]


# -- the controllers' models ----------------------------------------------------------------------------
def test_blended_moves_from_placed_targets_follow_a_bang_bang_move_exactly():
    """The targets that :func:`rapid.place_targets` places make the controller's blended moves (Craig's end
    segments, blends from the middle of one move to the middle of the next) run through a rest-to-rest
    move of constant acceleration and deceleration whose switch lies in the middle of a move: exactly."""
    from ecomotion.dynamics.trajectory import MidpointTrajectory

    N, D, a = 14, 0.7, np.array([2.0, -1.0])
    t = np.linspace(0, D, N + 1)[:, None]
    q = np.where(t < D / 2, 0.5 * a * t ** 2, 0.25 * a * D ** 2 - 0.5 * a * (D - t) ** 2)
    qd = np.where(t < D / 2, a * t, a * (D - t))
    qdd = np.vstack([np.tile(a, (N // 2, 1)), np.tile(-a, (N // 2, 1))])
    traj = MidpointTrajectory(np.array([D / N]), N, q, qd, qdd, np.zeros((N, 2)))
    P, dt = rapid.place_targets(traj, 7)
    assert np.allclose(P[[0, -1]], q[[0, -1]]) and dt == pytest.approx(D / 7)
    m = controllers.BlendedMoves(P[0], [("move", P[k], dt, k == 7) for k in range(1, 8)])
    ts = np.linspace(0.0, D, 501)
    qr, vr, ar = m.sample(ts)
    from ecomotion.dynamics.motion import of_trajectory

    qp, vp = of_trajectory(traj).sample(ts)
    assert np.allclose(qr, qp, atol=1e-12) and np.allclose(vr, vp, atol=1e-12)
    assert np.abs(ar).max() <= np.abs(a).max() + 1e-9  # never more acceleration than the plan's
    assert np.allclose(m.end_velocity, 0.0, atol=1e-12)
    # targets on the plan itself (no placement): the first and last lines are 4/3 steeper, so are the blends
    raw = of_trajectory(traj).sample(np.arange(8) * dt)[0]
    mr = controllers.BlendedMoves(raw[0], [("move", raw[k], dt, k == 7) for k in range(1, 8)])
    assert np.abs(mr.sample(ts)[2]).max() == pytest.approx(4.0 / 3.0 * np.abs(a).max())


def test_the_joint_trajectory_controller_reproduces_a_quintic_and_a_cubic():
    t = np.array([0.0, 0.3, 0.7, 1.0])
    c = np.array([0.1, -0.4, 0.8, 0.5, -0.9, 0.3])  # a quintic in time: the controller's segment is exact for it
    p = np.polyval(c[::-1], t)
    v = np.polyval(np.polyder(c[::-1]), t)
    a = np.polyval(np.polyder(c[::-1], 2), t)
    jt = controllers.JointTrajectory(t, p[:, None], v[:, None], a[:, None])
    ts = np.linspace(0, 1, 101)
    q, qd, qdd = jt.sample(ts)
    assert np.allclose(q[:, 0], np.polyval(c[::-1], ts), atol=1e-12)
    assert np.allclose(qdd[:, 0], np.polyval(np.polyder(c[::-1], 2), ts), atol=1e-9)
    assert controllers.JointTrajectory(t, p[:, None], v[:, None]).degree == 3
    lin = controllers.JointTrajectory(t, p[:, None])
    assert lin.degree == 1 and np.allclose(lin.sample(np.array([0.15]))[0], 0.5 * (p[0] + p[1]))


def test_the_servo_stream_is_at_each_setpoint_when_its_period_ends():
    sp = np.array([[0.1, 0.0], [0.3, 0.1], [0.3, 0.1]])
    s = controllers.ServoStream(np.zeros(2), sp, [0.002, 0.002, 0.002])
    q, qd, _ = s.sample(np.array([0.0, 0.002, 0.003, 0.004, 0.006]))
    assert np.allclose(q, [[0, 0], [0.1, 0], [0.2, 0.05], [0.3, 0.1], [0.3, 0.1]])
    assert np.allclose(qd[[0, -1]], 0.0) and np.allclose(qd[2], [100.0, 50.0])  # a period's mean, at its middle


# -- round trips: what the controller runs of the written file is the planned cycle ---------------------
def _rows(rows, fmt):
    return [r for r in rows if r["format"] == fmt]


@pytest.mark.parametrize("case, fmt, tol", [("irb", "rapid", None), ("irb", "ros2", 1e-4),
                                            ("ur", "urscript", 1e-4), ("ur", "ros2", 1e-4)])
def test_a_round_trip_reproduces_the_planned_cycle(case, fmt, tol, request):
    folder, rows, lines = request.getfixturevalue(f"{case}_programs")
    st, tl, _ = request.getfixturevalue(case)
    rs = _rows(rows, fmt)
    assert [r["piece"] for r in rs] == [p.index for p in tl.pieces] + [-1]
    bad = [(r["piece"], r["reason"]) for r in rs if r["status"] != "ok"]
    assert not bad, bad
    cycle = rs[-1]
    assert cycle["deviation_rad"] <= (tol or cycle["tolerance_rad"])  # RAPID: its interpolation bound
    assert all(r["deviation_rad"] <= r["tolerance_rad"] for r in rs)
    if fmt == "urscript":
        assert cycle["deviation_rad"] < 1e-7  # the setpoints are the plan's, to the written digits
    assert cycle["min_clearance_m"] >= st.settings.clearance_m - 1e-6
    assert cycle["min_clearance_m"] < st.settings.clearance_m + 2e-3  # the path over the wall is tight
    assert cycle["velocity_ratio"] <= 1.005 and cycle["torque_ratio"] <= 1.005
    assert cycle["replayed_s"] == pytest.approx(tl.duration_s, abs=0.002 if fmt == "urscript" else 1e-3)
    for name in {"rapid": ["cycle.mod"], "urscript": ["cycle.script"], "ros2": ["ros2/cycle.yaml", "program.mcap"]}[fmt]:
        assert (folder / name).exists() and not (folder / (name + REFUSED)).exists()


def test_a_refused_format_carries_no_programs_name(irb, tmp_path):
    st, tl, _ = irb
    rows, lines = export_programs(Context.of_station(st), tl, ["ros2"], Settings(ros2_tolerance_rad=1e-12),
                                  tmp_path, _info(st))
    assert rows[-1]["status"] == "refused" and "deviation" in rows[-1]["reason"]
    assert lines[0].startswith("tiny c_e = 0: ROS 2 refused: seg00 move home -> left: deviation")
    assert not (tmp_path / "ros2").exists() and not (tmp_path / "program.mcap").exists()
    assert (tmp_path / "ros2.refused" / "cycle.yaml").exists() and (tmp_path / "program.mcap.refused").exists()


# -- RAPID's moves slowed where their replay would leave the limits -----------------------------------
@pytest.fixture(scope="module")
def at_limits(irb):
    """The tiny station's move over the wall at its time-optimal pace (at its velocity and torque limits), as
    a one-piece cycle: RAPID's blends of some move counts leave the limits at the planned times."""
    st, _, _ = irb
    qa, qb = st.approaches[0].q, st.approaches[1].q
    blk = timeline.block(st.name, 0, "seg01", "left -> right", _tuned(st.robot, [qa, _via(st), qb], st.settings.N),
                         None, "velocity_tuned")
    tl = timeline.timeline(timeline.Cycle(st.name, (blk,), qa))
    return st, tl, tl.pieces[0]


def _module(st, piece, P, T, tmp_path):
    from ecomotion.export import program

    names = st.robot.joint_names
    text = rapid.write([], rapid.to_degrees(piece.q, names)[0], [(piece.index, piece.name, (
        "moves", rapid.to_degrees(P, names), round(T, rapid.TIME_DIGITS)))], program._tool(st.robot, {}))
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "cycle.mod").write_text(text)
    return tmp_path


def test_rapid_slows_a_piece_at_its_limits_by_the_smallest_stretch_that_holds_them(at_limits, tmp_path):
    from ecomotion.export import program

    st, tl, piece = at_limits
    ctx = Context.of_station(st)
    s = Settings()
    tol = program.rapid_tolerance(piece, s)
    strict = dataclasses.replace(ctx, limit_tol=0.0)
    r = st.robot
    M = math.ceil(piece.duration_s / s.rapid_max_move_s)
    while True:  # the writer's move counts: the first whose free fit keeps the tolerance but not the limits
        P, T = rapid.place_targets(piece.trajectory, M)
        at_plan = program.check_piece(strict, piece, program._blended(P, T), tol, clearance=False)
        if at_plan["failed"] and not set(at_plan["failed"]) - program.LIMITS:
            break
        M = max(M + 1, math.ceil(M * 1.25))
        assert piece.duration_s / M >= s.rapid_min_move_s
    f = program._stretch(ctx, piece, P, T, tol, s)
    assert 1.0 < f < 1.2
    at = program.check_piece(strict, piece.stretched(f, r.model, r.friction), program._blended(P, T, f), tol)
    assert at["status"] == "ok", at["reason"]
    less = f - 2 * program.STRETCH_TOL  # a little less is not enough: the smallest
    below = program.check_piece(strict, piece.stretched(less, r.model, r.friction), program._blended(P, T, less), tol,
                                clearance=False)
    assert {"velocity", "torque", "torque_rate"} & set(below["failed"])
    # the module with the moves slowed: its replay holds the limits, the row says by how much and what it costs
    rows, cycle = program.replay_rapid(ctx, tl, s, _module(st, piece, P, T * f, tmp_path / "slow"), _info(st))
    assert rows[0]["status"] == "ok" and cycle["status"] == "ok", (rows[0]["reason"], cycle["reason"])
    assert rows[0]["stretch"] == pytest.approx(f, abs=1e-5)
    assert cycle["replayed_s"] == pytest.approx(f * piece.duration_s, abs=1e-5) and cycle["stretch"] == rows[0]["stretch"]
    assert rows[0]["deviation_rad"] <= rows[0]["tolerance_rad"]
    assert rows[0]["min_clearance_m"] >= st.settings.clearance_m - 1e-6
    # at the planned times it is refused for the limits; a cell's robot is not slowed (its schedule's times
    # keep it clear of the other robot)
    rows, cycle = program.replay_rapid(ctx, tl, s, _module(st, piece, P, T, tmp_path / "fast"), _info(st))
    assert rows[0]["stretch"] == 1.0 and re.search(r"(velocity|torque) \d", rows[0]["reason"]), rows[0]["reason"]
    cell = dataclasses.replace(tl, scheduled=True)
    rows, cycle = program.replay_rapid(ctx, cell, s, tmp_path / "slow", _info(st))
    assert rows[0]["status"] == "refused" and "a cell's robot keeps its schedule's times" in rows[0]["reason"]
    # the writer: the fewest moves within the tolerance and the clearance, slowed no more than this fit needs
    P2, T2, f2 = program._rapid_moves(ctx, piece, s)
    assert 1.0 <= f2 <= f + program.STRETCH_TOL


def test_rapids_tolerance_is_its_interpolation_bound():
    """A bang-bang move whose switch falls where two blend windows meet is followed exactly, one whose switch
    falls inside a window by at most the bound, (a_hi - a_lo) w^2 / 8 of the window width w."""
    from ecomotion.dynamics.trajectory import MidpointTrajectory

    N, D, a = 24, 0.6, np.array([3.0])

    def bang(switch):
        t = np.linspace(0, D, N + 1)[:, None]
        v_s = a * switch
        q = np.where(t < switch, 0.5 * a * t ** 2, 0.5 * a * switch ** 2 + v_s * (t - switch)
                     - 0.5 * a * switch / (D - switch) * (t - switch) ** 2)
        qd = np.where(t < switch, a * t, v_s - a * switch / (D - switch) * (t - switch))
        k = int(round(switch / (D / N)))
        qdd = np.vstack([np.tile(a, (k, 1)), np.tile(-a * switch / (D - switch), (N - k, 1))])
        return MidpointTrajectory(np.array([D / N]), N, q, qd, qdd, np.zeros((N, 1)))

    # moves of 0.15 s: blend windows 0-0.075, 0.075-0.225, ..., targets at their centres (0.15, 0.3, ...)
    for switch in (0.225, 0.25, 0.30):  # a window's edge, inside a window, at a target
        moves = 4
        traj = bang(switch)
        P, T = rapid.place_targets(traj, moves)
        m = controllers.BlendedMoves(P[0], [("move", P[k], T, k == moves) for k in range(1, moves + 1)])
        ts = np.linspace(0, D, 601)
        from ecomotion.dynamics.motion import of_trajectory

        dev = np.abs(m.sample(ts)[0] - of_trajectory(traj).sample(ts)[0]).max()
        bound = rapid.interpolation_bound(traj, [T] * moves)[0]
        assert dev <= bound
        if switch == 0.225:  # every window at one constant acceleration: followed exactly
            assert bound == pytest.approx(math.radians(1e-4)) and dev < 1e-9
        else:
            assert bound > 100 * math.radians(1e-4)


def _fit_problem(n: int, seed: int):
    """A joint's fit of place_targets' form: H = B'B + mu I of a least-squares fit, the end row, a blend matrix."""
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(5 * n, n))
    H = B.T @ B + 0.1 * np.eye(n)
    b = B.T @ rng.normal(size=5 * n)
    e = np.full(n, 0.1)
    e[0] = e[-1] = 0.075
    G = np.zeros((n + 1, n))
    G[np.arange(n), np.arange(n)] = 10.0
    G[np.arange(1, n + 1), np.arange(n)] -= 10.0
    return H, b, e, G


def _kkt_optimal(H, b, A_eq, A_in, rhs_in, x, tol=1e-7) -> bool:
    """x is the optimum of min x'Hx/2 - b'x s.t. A_eq x = const, A_in x <= rhs_in: the gradient is a combination
    of the equality rows and the active rows with multipliers >= 0 (a least-squares fit of the multipliers)."""
    active = A_in @ x >= rhs_in - 1e-8
    C = np.vstack([A_eq, A_in[active]])
    lam, *_ = np.linalg.lstsq(C.T, -(H @ x - b), rcond=None)
    return np.linalg.norm(C.T @ lam + H @ x - b) < tol * max(1.0, np.linalg.norm(b)) and np.all(lam[len(A_eq):] > -tol)


def test_a_joints_fit_within_the_plan_is_the_programmes_optimum_or_its_relaxation():
    """_fit_joint: within feasible ranges the optimum (the KKT conditions; no worse than scipy's SLSQP, used before);
    where the acceleration ranges leave no point, the optimum within the velocity range alone; where even that
    leaves none, the free fit as given."""
    from scipy.optimize import minimize

    n = 8
    H, b, e, G = _fit_problem(n, 0)
    f = lambda x: 0.5 * x @ H @ x - b @ x  # noqa: E731
    free = np.linalg.solve(np.block([[H, e[:, None]], [e[None, :], np.zeros((1, 1))]]), np.append(b, 0.3))[:n]
    d = np.tile([0.3, -0.3], n // 2)  # a point of the end row away from the free fit (e @ d = 0) ...
    d[[0, -1]] = 0.0
    inside = free + d
    v = (inside - 0.05, inside + 0.05)  # ... and ranges around it, which the free fit leaves: they bind
    a = (G @ inside - 0.5, G @ inside + 0.5)
    assert abs(e @ d) < 1e-12 and np.any(free < v[0]) and np.any(free > v[1])
    x = rapid._fit_joint(H, b, e, 0.3, v, G, a, free)
    A_in = np.vstack([-np.eye(n), np.eye(n), -G, G])
    rhs_in = np.concatenate([-v[0], v[1], -a[0], a[1]])
    assert abs(e @ x - 0.3) < 1e-9 and np.all(A_in @ x <= rhs_in + 1e-9)
    assert _kkt_optimal(H, b, e[None, :], A_in, rhs_in, x)
    ref = minimize(f, np.clip(free, *v), jac=lambda y: H @ y - b, method="SLSQP", bounds=list(zip(*v)),
                   constraints=[{"type": "eq", "fun": lambda y: np.array([e @ y - 0.3])},
                                {"type": "ineq", "fun": lambda y: rhs_in[2 * n:] - A_in[2 * n:] @ y}],
                   options={"maxiter": 500, "ftol": 1e-14})
    ref_feasible = abs(e @ ref.x - 0.3) < 1e-8 and np.all(A_in @ ref.x <= rhs_in + 1e-8)
    assert f(x) <= f(ref.x) + 1e-9 or not ref_feasible  # SLSQP stops short here (a failed line search)
    # acceleration ranges that no point meets (every blend window's acceleration above 1e3): velocity range alone
    v = (inside - 0.15, inside + 0.15)
    x2 = rapid._fit_joint(H, b, e, 0.3, v, G, (np.full(n + 1, 1e3), np.full(n + 1, 2e3)), free)
    assert abs(e @ x2 - 0.3) < 1e-9 and np.all(x2 >= v[0] - 1e-9) and np.all(x2 <= v[1] + 1e-9)
    assert _kkt_optimal(H, b, e[None, :], np.vstack([-np.eye(n), np.eye(n)]), np.concatenate([-v[0], v[1]]), x2)
    # a velocity range that the end position cannot meet (every line velocity at most 0): the free fit
    assert np.array_equal(rapid._fit_joint(H, b, e, 0.3, (v[0] - 10.0, np.zeros(n)), G, a, free), free)


# -- coarsened programs that cut the corner over the wall are refused -----------------------------------
def _coarsen_rapid(text: str, piece: int, keep: int) -> str:
    """Keep every ``keep``-th MoveAbsJ of one piece (and its last), each lasting the moves it replaces."""
    out, moves, inside = [], [], False
    for line in text.splitlines():
        if line.strip().startswith("! piece "):
            inside = line.strip().startswith(f"! piece {piece}:")
        if inside and line.strip().startswith("MoveAbsJ"):
            moves.append(line)
            continue
        if moves and not inside:
            out += _merged(moves, keep)
            moves = []
        out.append(line)
    return "\n".join(out) + "\n"


def _merged(moves, keep):
    T = [float(re.search(r"\\T:=([0-9.]+)", m).group(1)) for m in moves]
    out, acc = [], 0.0
    for k, (m, t) in enumerate(zip(moves, T)):
        acc += t
        if (k + 1) % keep == 0 or k == len(moves) - 1:
            out.append(re.sub(r"\\T:=[0-9.]+", f"\\\\T:={acc:.6f}", m))
            acc = 0.0
    return out


def _coarsen_urscript(text: str, piece: int, keep: int) -> str:
    """Keep every ``keep``-th servoj of one piece (and its last), each commanded for the periods it replaces."""
    lines, out, sp, inside = text.splitlines(), [], [], False

    def flush():
        for k in range(0, len(sp), keep):
            chunk = sp[k:k + keep]
            t = sum(float(re.search(r"t=([0-9.]+)", c).group(1)) for c in chunk)
            out.append(re.sub(r"t=[0-9.]+", f"t={t:g}", chunk[-1]))
        sp.clear()

    for line in lines:
        if line.strip().startswith("# piece "):
            if sp:
                flush()
            inside = line.strip().startswith(f"# piece {piece}:")
        if inside and line.strip().startswith("servoj("):
            sp.append(line)
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def _coarsen_ros2(folder: Path, piece) -> None:
    """The cycle's message without the points inside ``piece``, its two ends positions only (the
    controller interpolates linearly between them: a straight line in joint space)."""
    msg = yaml.safe_load((folder / "ros2" / "cycle.yaml").read_text())
    t = np.array([ros2.seconds(p["time_from_start"]) for p in msg["points"]])
    a, e = piece.start_s, piece.end_s
    pts = []
    for ti, p in zip(t, msg["points"]):
        if a + 1e-6 < ti < e - 1e-6:
            continue
        if abs(ti - a) <= 1e-6 or abs(ti - e) <= 1e-6:
            p = {"positions": p["positions"], "time_from_start": p["time_from_start"]}
        pts.append(p)
    msg["points"] = pts
    (folder / "ros2" / "cycle.yaml").write_text(yaml.safe_dump(msg))


@pytest.mark.parametrize("case, fmt", [("irb", "rapid"), ("irb", "ros2"), ("ur", "urscript"), ("ur", "ros2")])
def test_a_coarsened_program_that_cuts_the_corner_is_refused(case, fmt, request, tmp_path):
    import shutil

    folder, _, _ = request.getfixturevalue(f"{case}_programs")
    st, tl, _ = request.getfixturevalue(case)
    over = next(p for p in tl.pieces if p.kind == "move" and "left -> right" in p.label)
    work = tmp_path / "program"
    shutil.copytree(folder, work)
    if fmt == "rapid":
        f = work / "cycle.mod"
        f.write_text(_coarsen_rapid(f.read_text(), over.index, keep=10))
    elif fmt == "urscript":
        f = work / "cycle.script"
        n = math.ceil(over.duration_s / Settings().servo_period_s)  # the piece's setpoints: its last one is left
        f.write_text(_coarsen_urscript(f.read_text(), over.index, keep=n + 1))
    else:
        _coarsen_ros2(work, over)
    ctx = Context.of_station(st)
    rows, cycle = REPLAYS[fmt](ctx, tl, Settings(), work, _info(st))
    row = next(r for r in rows if r["piece"] == over.index)
    assert row["status"] == "refused" and re.search(r"clearance -?\d+\.\d+ mm < d_c 10\.0 mm", row["reason"]), row
    assert cycle["status"] == "refused" and cycle["reason"].startswith(f"{over.segment} move {over.label}: ")
    # the coarsened motion really enters the wall: its own samples, every pair of bodies, no bound
    if fmt == "rapid":
        from ecomotion.export.rapid import from_degrees, read

        _, pieces = read((work / "cycle.mod").read_text())
        steps = [("move", from_degrees(s[1], st.robot.joint_names)[0], s[2], s[3]) for s in dict(pieces)[over.index]]
        motion = controllers.BlendedMoves(over.motion().start, steps)
        q, _, _ = motion.sample(np.linspace(0, motion.duration, 400))
    else:
        from ecomotion.export.replay import Window

        if fmt == "urscript":
            start, pieces, _ = urscript.read((work / "cycle.script").read_text())
            model = controllers.ServoStream(urscript.from_ur(start, st.robot.joint_names)[0],
                                            np.vstack([urscript.from_ur(s, st.robot.joint_names) for _, s, _ in pieces
                                                       if len(s)]), np.concatenate([t for _, _, t in pieces]))
        else:
            _, a = ros2.read_yaml((work / "ros2" / "cycle.yaml").read_text(), "cycle.yaml")
            model = controllers.JointTrajectory(a["time"], a["positions"], a["velocities"], a["accelerations"])
            k = int(np.searchsorted(a["time"], over.start_s + 1e-6))
            assert a["time"][k] == pytest.approx(over.end_s, abs=1e-6) and np.isnan(a["velocities"][k]).all()
        q, _, _ = Window(model, over.start_s, over.duration_s).sample(np.linspace(0, over.duration_s, 400))
    cm = st.collision_model()
    assert min(cm.clearance(x).phi for x in q) < st.settings.clearance_m - 5e-3
    # the program's own round trip of that piece was clear
    assert math.isfinite(row["min_clearance_m"])


def _zz_debug(irb_programs, ur_programs):
    for rows, lines in ((irb_programs[1], irb_programs[2]), (ur_programs[1], ur_programs[2])):
        print("\n".join(lines))
        for r in rows:
            print(r["format"], r["piece"], r["kind"], r["status"], round(r["deviation_rad"], 7), round(r["min_clearance_m"], 5), round(r["velocity_ratio"], 4), round(r["torque_ratio"], 4), r["torque_rate_ratio"], r["targets"], r["reason"][:150])
