"""Station reports: the electrical energy model (hand calculations), tables, Pareto trade-off, figures, export."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
import yaml

from ecomotion.dynamics.energy import Motors, copper_loss, electrical_energy, electrical_power, motor_current
from ecomotion.dynamics.friction import rnea, sample_directions
from ecomotion.dynamics.objective import Objective
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.errors import StationError
from ecomotion.export.cycle import SCHEMAS, TCP_COLS, cycle_parts, cycle_samples, read_mcap, write_mcap
from ecomotion.geometry.kinematics import tcp_pose
from ecomotion.report import figures, joint_figures, tables
from ecomotion.results import columns
from ecomotion.results.io import joint_cols, read_meta, read_table, write_table
from ecomotion.station.check import load_station
from ecomotion.station.station import segments
from ecomotion.timing import TimingSettings, tune_velocity

ROOT = Path(__file__).resolve().parents[2]


# -- the motor model -------------------------------------------------------------------------
@pytest.fixture
def hand():
    """Two joints, one phase of two intervals of 0.5 s; midpoint velocities (1, -0.5) in both intervals."""
    traj = MidpointTrajectory(np.array([0.5]), 2, q=np.zeros((3, 2)), qd=np.array([[0, 0], [2, -1], [0, 0.0]]),
                              qdd=np.zeros((2, 2)), u=np.array([[10.0, 4.0], [-6.0, 2.0]]))
    motors = Motors(gear_ratio=[10, 5], torque_constant_nm_a=[2, 1], resistance_ohm=[0.5, 2])
    return traj, motors


def test_electrical_energy_by_hand(hand):
    traj, motors = hand
    # interval 0: joint 1: u qd = 10 * 1 = 10 W, I = 10 / (10 * 2) = 0.5 A, 3 R I^2 = 3 * 0.5 * 0.25 = 0.375 W
    #             joint 2: u qd = 4 * -0.5 = -2 W, I = 4 / 5 = 0.8 A, 3 * 2 * 0.64 = 3.84 W -> 1.84 W
    # interval 1: joint 1: -6 W + 3 * 0.5 * 0.3^2 = -5.865 W; joint 2: -1 W + 3 * 2 * 0.4^2 = -0.04 W
    assert np.allclose(motor_current(motors, traj.u), [[0.5, 0.8], [0.3, 0.4]])
    assert np.allclose(copper_loss(motors, traj.u), [[0.375, 3.84], [0.135, 0.96]])
    e = electrical_energy(motors, traj)  # braking lost: both intervals 1 are clipped to 0
    assert e.electrical_energy_j == pytest.approx(0.5 * (10.375 + 1.84))
    assert e.per_joint_j == pytest.approx([0.5 * 10.375, 0.5 * 1.84])
    assert e.copper_loss_j == pytest.approx(0.5 * (0.375 + 3.84 + 0.135 + 0.96))
    full = Motors(motors.gear_ratio, motors.torque_constant_nm_a, motors.resistance_ohm, braking_recovery=True)
    assert electrical_energy(full, traj).electrical_energy_j == pytest.approx(0.5 * (10.375 + 1.84 - 5.865 - 0.04))
    half = Motors(motors.gear_ratio, motors.torque_constant_nm_a, motors.resistance_ohm, True, 0.5)
    assert electrical_energy(half, traj).electrical_energy_j == pytest.approx(
        0.5 * (10.375 + 1.84) + 0.5 * 0.5 * (-5.865 - 0.04))
    assert electrical_power(motors, [[1, -0.5]], [[10, 4]]) == pytest.approx([12.215])


def test_motors_are_checked_and_selected():
    m = Motors([10, 20, 30], [1, 2, 3], [0.1, 0.2, 0.3])
    s = m.select([0, 2])
    assert list(s.gear_ratio) == [10, 30] and list(s.resistance_ohm) == [0.1, 0.3]
    with pytest.raises(ValueError):
        Motors([10, 20], [1], [0.1, 0.2])
    with pytest.raises(ValueError):
        Motors([10], [1], [0.1], True, 1.5)
    assert Motors(**m.as_dict()).as_dict() == m.as_dict()


def test_holding_against_gravity_costs_copper_loss_only(tiny_station):
    """At rest the mechanical power is 0 and E = T sum 3 R (g / (k_g k_t))^2."""
    robot = tiny_station.robot
    q = tiny_station.home
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    N, h = 4, 0.25
    traj = MidpointTrajectory(np.array([h]), N, np.tile(q, (N + 1, 1)), np.zeros((N + 1, 6)), np.zeros((N, 6)),
                              np.tile(g, (N, 1)))
    m = robot.motors
    by_hand = N * h * np.sum(3 * m.resistance_ohm * (g / (m.gear_ratio * m.torque_constant_nm_a)) ** 2)
    e = electrical_energy(m, traj)
    assert e.electrical_energy_j == pytest.approx(by_hand) and e.copper_loss_j == pytest.approx(by_hand)
    assert by_hand > 0


@pytest.fixture(scope="module")
def tiny_motion(tiny_station):
    """Velocity-tuned trajectories home -> left -> right -> home of the tiny station (straight lines)."""
    st = tiny_station
    out = []
    for sg in segments(st):
        path = np.array([sg.q_start, sg.q_end])
        res = tune_velocity(st.robot.model, path, st.robot.qd_max, st.robot.u_max, Objective(c_e=1e-8),
                            TimingSettings(N=20))
        out.append(res.trajectory)
    return out


def test_midpoint_rule_is_close_to_the_dense_integral(tiny_station, tiny_motion):
    """The grid energy (midpoint rule) against 0.1 ms samples with RNEA torques, both braking modes."""
    robot = tiny_station.robot
    tr = tiny_motion[0]
    t = np.linspace(0, tr.duration, int(tr.duration / 1e-4) + 1)
    q, qd, qdd = tr.sample(t)
    data = robot.model.createData()
    u = np.array([pin.rnea(robot.model, data, q[i], qd[i], qdd[i]) for i in range(len(t))])
    for recovery in (False, True):
        m = Motors(**(robot.motors.as_dict() | {"braking_recovery": recovery}))
        dense = np.trapezoid(electrical_power(m, qd, u), t)
        assert electrical_energy(m, tr).electrical_energy_j == pytest.approx(dense, rel=0.01)


def test_station_file_motors(tmp_path, two_dof_station, tiny_station):
    assert tiny_station.robot.motors.n_joints == 6
    defaults = yaml.safe_load((ROOT / "workflow/ecomotion/robot/robots/irb6640/motors.yaml").read_text())
    two = two_dof_station.robot.motors  # joint_2 and joint_3 of the IRB 6640
    assert list(two.gear_ratio) == defaults["gear_ratio"][1:3]
    assert list(two.resistance_ohm) == defaults["resistance_ohm"][1:3]
    raw = yaml.safe_load((ROOT / "stations/tiny/station.yaml").read_text())
    raw["robot"]["motors"] = {"braking_recovery": True, "torque_constant_nm_a": [2.0] * 6}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(raw))
    m = load_station(tmp_path / "a.yaml").robot.motors
    assert m.braking_recovery and list(m.torque_constant_nm_a) == [2.0] * 6
    assert list(m.gear_ratio) == defaults["gear_ratio"]
    raw["robot"]["motors"] = {"gear_ratio": [100, 100]}
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(raw))
    with pytest.raises(StationError, match="robot.motors.gear_ratio"):
        load_station(tmp_path / "b.yaml")


# -- tables ------------------------------------------------------------------------------------
def summaries(tiny_station, tiny_motion, fail_segment=None):
    rows = {"velocity_tuned": [], "optimized": []}
    trajs = {}
    for k, tr in enumerate(tiny_motion):
        for m, stretch in (("velocity_tuned", 1.0), ("optimized", 0.9)):
            t = MidpointTrajectory(tr.h * stretch, tr.N, tr.q, tr.qd / stretch, tr.qdd / stretch**2, tr.u)
            ok = not (m == "optimized" and k == fail_segment)
            status = ("ok" if m == "velocity_tuned" else "converged") if ok else "failed"
            r = {"segment": k, "c_e": 1e-8, "method": m, "status": status, "reason": "" if ok else "boom"}
            if ok:
                r |= {"travel_time_s": t.duration, "energy_nm2s": float(np.sum(t.interval_h[:, None] * t.u**2)),
                      "objective": 1.0, "peak_velocity_ratio": 0.9, "peak_torque_ratio": 0.8,
                      "min_clearance_m": 0.02, "phases": 1, "iterations": 3, "solve_time_s": 0.1}
            rows[m].append(r)
            trajs[(m, k, 1e-8)] = t if ok else None
    plans = pd.DataFrame({"segment": [0, 1, 2], "vertices": [2, 2, 2]})
    names = [(s.start_name, s.end_name) for s in segments(tiny_station)]
    el = tables.electrical_table(trajs, tiny_station.robot.motors)
    seg = tables.segments_table(plans, pd.DataFrame(rows["velocity_tuned"]), pd.DataFrame(rows["optimized"]),
                                names, el)
    return seg, trajs


def test_segment_and_station_tables(tiny_station, tiny_motion):
    seg, trajs = summaries(tiny_station, tiny_motion)
    assert list(seg.columns) == columns.SEGMENTS.names
    assert len(seg) == 6 and seg["valid"].all() and not seg["fallback"].any()
    for _, r in seg.iterrows():
        tr = trajs[(r["method"], r["segment"], r["c_e"])]
        assert r["travel_time_s"] == pytest.approx(tr.duration)
        assert r["electrical_energy_j"] == pytest.approx(
            electrical_energy(tiny_station.robot.motors, tr).electrical_energy_j)
    assert seg.loc[seg["segment"] == 1, "start"].iloc[0] == "left"
    st = tables.station_table(seg)
    assert list(st.columns) == columns.STATION.names
    vt, op = st.iloc[0], st.iloc[1]
    assert vt["method"] == "velocity_tuned" and op["method"] == "optimized"
    s = seg[seg["method"] == "optimized"]
    assert op["cycle_travel_time_s"] == pytest.approx(s["travel_time_s"].sum())
    assert op["electrical_energy_j"] == pytest.approx(s["electrical_energy_j"].sum())
    assert op["travel_time_change_pct"] == pytest.approx(-10.0)
    assert op["energy_change_pct"] == pytest.approx(100 * (op["energy_nm2s"] / vt["energy_nm2s"] - 1))
    assert np.isnan(vt["travel_time_change_pct"]) and op["complete"] and op["failed"] == 0
    text = tables.format_comparison("tiny", st)
    assert "-10.0%" in text and "kJ" in text
    html = tables.station_html("tiny/base", "d", st, seg)
    assert html.count("<tr") == 2 + 1 + 6 + 1 and "electrical_energy_j" in html


def test_cycle_splits_into_travel_and_approach_depart(tiny_station, tiny_motion):
    """cycle_time_s = travel between the welds + the approach and depart moves (verified ones), the same
    move time on every row; a failed move makes the cycle incomplete; without moves nothing is added."""
    seg, _ = summaries(tiny_station, tiny_motion)
    moves = pd.DataFrame({"weld": ["left", "left", "right", "right"], "move": ["approach", "depart"] * 2,
                          "status": "ok", "travel_time_s": [0.08, 0.081, 0.079, 0.0795]})
    st = tables.station_table(seg, moves=moves)
    assert list(st.columns) == columns.STATION.names
    for _, r in st.iterrows():
        s = seg[(seg["method"] == r["method"]) & (seg["c_e"] == r["c_e"])]
        assert r["cycle_travel_time_s"] == pytest.approx(s["travel_time_s"].sum())
        assert r["approach_depart_time_s"] == pytest.approx(0.3195)
        assert r["cycle_time_s"] == pytest.approx(s["travel_time_s"].sum() + 0.3195)
        assert r["complete"] and r["approach_depart_failed"] == 0
    assert "0.32 s more per cycle" in tables.format_comparison("tiny", st)
    bad = tables.station_table(seg, moves=moves.assign(status=["ok", "ok", "failed", "ok"]))
    assert (bad["approach_depart_failed"] == 1).all() and not bad["complete"].any()
    assert bad["approach_depart_time_s"].iloc[0] == pytest.approx(0.3195 - 0.079)
    assert "1 failed" in tables.format_comparison("tiny", bad)
    none = tables.station_table(seg, moves=moves.iloc[:0])  # a zero approach everywhere: no moves
    assert (none["approach_depart_time_s"] == 0).all() and (none["cycle_time_s"] == none["cycle_travel_time_s"]).all()


def test_cycle_time_adds_process_and_fixed_times_against_the_takt(tiny_station, tiny_motion):
    """cycle_time_s = travel + approach/depart + every weld's process time + the fixed time; the shares of the
    four parts sum to 100 %, the takt margin is takt - cycle time (negative: missed, said in the text); the
    summary carries both methods' cycle times and margins."""
    from ecomotion.report.cycle_time import format_cycle

    seg, _ = summaries(tiny_station, tiny_motion)
    moves = pd.DataFrame({"weld": ["left", "left", "right", "right"], "move": ["approach", "depart"] * 2,
                          "status": "ok", "travel_time_s": [0.08, 0.081, 0.079, 0.0795]})
    vt_travel = seg[seg["method"] == "velocity_tuned"]["travel_time_s"].sum()
    op_travel = seg[seg["method"] == "optimized"]["travel_time_s"].sum()
    takt = 0.3195 + 0.7 + 0.5 + (vt_travel + op_travel) / 2  # between the two methods' cycle times
    process = {"weld_times_s": [0.3, 0.4], "fixed_time_s": 0.5, "takt_s": takt}
    st = tables.station_table(seg, moves=moves, process=process)
    assert list(st.columns) == columns.STATION.names
    for _, r in st.iterrows():
        travel = vt_travel if r["method"] == "velocity_tuned" else op_travel
        assert r["process_time_s"] == pytest.approx(0.7) and r["fixed_time_s"] == 0.5
        assert r["cycle_time_s"] == pytest.approx(travel + 0.3195 + 0.7 + 0.5)
        assert r["takt_margin_s"] == pytest.approx(takt - r["cycle_time_s"])
        shares = [r[f"{k}_share_pct"] for k in ("travel", "approach_depart", "process", "fixed")]
        assert sum(shares) == pytest.approx(100.0)
        assert r["process_share_pct"] == pytest.approx(100 * 0.7 / r["cycle_time_s"])
    vt, op = st.iloc[0], st.iloc[1]
    assert vt["takt_margin_s"] < 0 < op["takt_margin_s"]  # the optimised motion makes the takt here
    text = format_cycle(st)
    assert f"takt of {takt:.2f} s" in text
    assert [("misses the takt" in line) for line in text.splitlines()[2:]] == [True, False]
    summ = tables.summary_table({("tiny", "base"): st})
    assert list(summ.columns) == columns.SUMMARY.names
    assert summ["optimized_cycle_time_s"].iloc[0] == pytest.approx(op["cycle_time_s"])
    assert summ["velocity_tuned_takt_margin_s"].iloc[0] == pytest.approx(vt["takt_margin_s"])
    # no takt: no margin; no process given: the cycle is the motions alone
    plain = tables.station_table(seg, moves=moves)
    assert plain["takt_margin_s"].isna().all() and (plain["process_time_s"] == 0).all()
    assert plain["cycle_time_s"].to_numpy() == pytest.approx((plain["cycle_travel_time_s"] + 0.3195).to_numpy())
    assert "no takt given" in format_cycle(plain)


def test_failed_segment_is_flagged(tiny_station, tiny_motion):
    seg, _ = summaries(tiny_station, tiny_motion, fail_segment=1)
    bad = seg[(seg["method"] == "optimized") & (seg["segment"] == 1)].iloc[0]
    assert not bad["valid"] and np.isnan(bad["electrical_energy_j"]) and bad["reason"] == "boom"
    st = tables.station_table(seg)
    op = st[st["method"] == "optimized"].iloc[0]
    assert op["failed"] == 1 and not op["complete"]
    par = tables.pareto_table(st)
    assert not par.loc[par["method"] == "optimized", "pareto_optimal"].any()
    assert 'class="bad"' in tables.station_html("t", "", st, seg)


def test_pareto_front_and_tradeoff():
    st = pd.DataFrame({"c_e": [0, 1, 2, 3, 0, 1, 2, 3], "method": ["velocity_tuned"] * 4 + ["optimized"] * 4,
                       "cycle_travel_time_s": [11, 12, 13, 14, 10, 11.5, 12, 13.0],
                       "energy_nm2s": [90, 80, 70, 60, 100, 95, 50, 60.0], "complete": True,
                       "segments": 3, "failed": 0, "fallbacks": 0, "travel_time_change_pct": -5.0,
                       "energy_change_pct": -1.0, "electrical_energy_change_pct": -2.0,
                       "electrical_energy_j": [9, 8, 7, 6, 10, 9, 6, 5.0]})
    par = tables.pareto_table(st)
    assert list(par.columns) == columns.PARETO.names
    op = par[par["method"] == "optimized"]
    assert list(op["pareto_optimal"]) == [True, True, True, False]  # (13, 60) is dominated by (12, 50)
    tr = tables.tradeoff(par)  # 10% longer than 10 s = 11 s: between (10, 100) and (11.5, 95) -> 96.67
    assert tr["within"] and tr["time_s"] == pytest.approx(11.0)
    assert tr["saving_pct"] == pytest.approx(100 * (1 - (100 - 5 * 1 / 1.5) / 100))
    tr = tables.tradeoff(par, longer=0.5)  # beyond the sweep: the slowest front point
    assert not tr["within"] and tr["time_s"] == 12.0 and tr["saving_pct"] == pytest.approx(50.0)
    tr = tables.tradeoff(par, energy="electrical_energy_j")  # all four on this front
    assert tr["energy"] == pytest.approx(10 - 1 * 1 / 1.5)  # between (10, 10) and (11.5, 9)
    assert "saves" in tables.tradeoff_text(tables.tradeoff(par))
    summary = tables.summary_table({("a", "base"): st, ("b", "fast"): st})
    assert list(summary.columns) == columns.SUMMARY.names and len(summary) == 8
    r = summary.iloc[2]
    assert (r["station"], r["c_e"]) == ("a", 2) and r["optimized_cycle_travel_time_s"] == 12
    assert "<table>" in tables.summary_html(summary)


def doc_tables(text: str) -> list[list[str]]:
    """The column lists of the docs: every Markdown table whose rows start with a `name`."""
    out, cur = [], []
    for line in text.splitlines() + [""]:
        m = re.match(r"^\| `([A-Za-z0-9_*]+)` \|", line)
        if m:
            cur.append(m.group(1))
        elif cur:
            out.append(cur)
            cur = []
    return out


def test_docs_list_every_table_with_its_columns():
    """Each table of ecomotion.results.columns (and the optimisation's iteration log) has a column table in the
    docs pages (docs/*.md: docs/reports.md, docs/tracking.md, ...) with exactly its columns, in order."""
    import dataclasses

    from ecomotion.ocp.trust_region import IterationLog

    listed = [t for page in sorted((ROOT / "docs").glob("*.md")) for t in doc_tables(page.read_text())]
    for table in columns.TABLES:
        assert table.names in listed, f"docs/ has no column table for {table.name}: {table.names}"
    assert [f.name for f in dataclasses.fields(IterationLog)] in listed, "the iteration log's columns"
    assert [c for c in columns.SAMPLES.names if c.startswith("tcp_")] == TCP_COLS


# -- figures -----------------------------------------------------------------------------------
def test_figures_are_written(tmp_path, tiny_station, tiny_motion, two_dof_station):
    seg, trajs = summaries(tiny_station, tiny_motion)
    par = tables.pareto_table(tables.station_table(seg))
    out = figures.pareto_figure(par, "tiny", tmp_path / "pareto")
    out += joint_figures.joint_figure(tiny_station.robot, {"velocity_tuned": tiny_motion[1], "optimized": None},
                                      "seg01", tmp_path / "joints", {"optimized": "failed"})
    out += figures.tcp_figure(tiny_station, {"velocity_tuned": tiny_motion, "optimized": [None, *tiny_motion[1:]]},
                              "tcp", tmp_path / "tcp")
    st = two_dof_station
    line = np.linspace(st.home, st.welds[0], 11)  # a made-up motion, only drawn
    tr = MidpointTrajectory(np.array([0.1]), 10, line, np.zeros((11, 2)), np.zeros((10, 2)), np.zeros((10, 2)))
    grid = figures.clearance_grid(st, n=21)
    assert grid[2].shape == (21, 21) and (grid[2] < st.settings.clearance_m).any()
    out += figures.cspace_figure(st, {0.0: {"velocity_tuned": [tr, tr], "optimized": [tr]},
                                      1e-8: {"optimized": [None]}}, "cspace", tmp_path / "cspace", grid)
    assert sorted(p.name for p in out) == sorted(f"{s}.{e}" for s in ("pareto", "joints", "tcp", "cspace")
                                                 for e in ("png", "svg"))
    for p in out:
        assert p.stat().st_size > 10_000
    assert not list(tmp_path.glob(".*"))  # no temporary files left
    with pytest.raises(ValueError):
        figures.clearance_grid(tiny_station)


@pytest.mark.parametrize("workers", [1, 2])
def test_segment_figures_drawn_on_one_grid_equal_each_drawn_alone(tmp_path, tiny_station, tiny_motion, workers):
    """segment_figures draws every segment on one reused grid of axes (per process, with ``workers``
    forked processes): each image equals the segment's figure drawn on its own (nothing of the segment
    before it is left on the axes), and the paths come back in segment order."""
    from matplotlib.image import imread

    st, motion = tiny_station, tiny_motion
    meta = {"status": "converged"}
    names = [("a", "b")] * len(motion)
    out = joint_figures.segment_figures(st.robot, names, [(tr, meta) for tr in motion],
                                        [(tr, meta) for tr in motion[::-1]], "tiny", 1e-8, tmp_path / "all",
                                        workers=workers)
    assert [p.name for p in out] == [f"seg{k:02d}.{e}" for k in range(len(motion)) for e in ("png", "svg")]
    for k in range(len(motion)):
        trajs = {"velocity_tuned": motion[k], "optimized": motion[::-1][k]}
        notes = {m: f"T = {tr.duration:.3f} s" for m, tr in trajs.items()}
        alone = joint_figures.joint_figure(st.robot, trajs, f"tiny seg{k:02d}: a \u2192 b, c_e = 1e-8",
                                           tmp_path / "alone", notes)
        assert np.array_equal(imread(alone[0]), imread(tmp_path / "all" / f"seg{k:02d}.png")), k


def test_body_wireframes(tiny_station):
    table = tiny_station.environment[0]  # box 0.8 x 1.4 x 0.6 centred at (1.7, 0, 0.3)
    lines = figures.body_lines(table)
    assert len(lines) == 12
    pts = np.vstack(lines)
    assert np.allclose(pts.min(0), [1.3, -0.7, 0.0]) and np.allclose(pts.max(0), [2.1, 0.7, 0.6])


# -- export ------------------------------------------------------------------------------------
def test_cycle_samples_and_mcap(tmp_path, tiny_station, tiny_motion):
    robot = tiny_station.robot
    meta_ok = {"status": "ok", "N": 20}
    parts = cycle_parts([(None, {"status": "failed"}), (tiny_motion[1], {"status": "fallback"}),
                         (tiny_motion[2], {"status": "converged"})],
                        [(tiny_motion[0], meta_ok), (tiny_motion[1], meta_ok), (tiny_motion[2], meta_ok)])
    assert [(k, m) for k, m, _ in parts] == [(0, "velocity_tuned"), (1, "velocity_tuned"), (2, "optimized")]
    df, meta = cycle_samples(robot, parts)
    total = sum(t.duration for t in tiny_motion)
    assert meta["duration_s"] == pytest.approx(total) and meta["missing_segments"] == []
    assert np.allclose(np.diff(df["t_s"]), 0.004) and df["t_s"].iloc[-1] <= total < df["t_s"].iloc[-1] + 0.004
    starts = np.cumsum([0.0] + [t.duration for t in tiny_motion])
    data = robot.model.createData()
    n = robot.nq
    for i in (0, 37, 120, len(df) - 1):
        r = df.iloc[i]
        k = int(r["segment"])
        q, qd, qdd = tiny_motion[k].sample(np.array([r["t_s"] - starts[k]]))
        assert np.allclose(r[joint_cols("q", "rad", n)].to_numpy(float), q[0], atol=1e-12)
        assert np.allclose(r[joint_cols("qd", "rad_s", n)].to_numpy(float), qd[0], atol=1e-12)
        # the drive model's torque (rotor inertia in the model, friction added), the Coulomb sign of the motion inside
        u = rnea(robot.model, data, q[0], qd[0], qdd[0], robot.friction,
                 sample_directions(tiny_motion[k], np.array([r["t_s"] - starts[k]]))[0])
        assert np.allclose(r[joint_cols("u", "nm", n)].to_numpy(float), u, atol=1e-8)
        M = tcp_pose(robot, q[0])
        assert np.allclose(r[TCP_COLS[:3]].to_numpy(float), M.translation, atol=1e-12)
        quat = pin.Quaternion(M.rotation).coeffs()
        assert np.allclose(r[TCP_COLS[3:]].to_numpy(float), quat, atol=1e-12)
    assert np.allclose(df[joint_cols("q", "rad", n)].iloc[-1], tiny_station.home, atol=1e-3)  # < 4 ms from the end

    write_table(df, tmp_path / "s.parquet", meta)
    write_mcap(df, robot.joint_names, tmp_path / "c.mcap", meta)
    assert not list(tmp_path.glob(".*"))
    assert read_meta(tmp_path / "s.parquet")["rate_hz"] == 250.0
    back = read_mcap(tmp_path / "c.mcap")
    assert set(back) == {"/joint_states", "/tcp_pose", "/tf"}
    check_mcap_against_samples(tmp_path / "c.mcap", read_table(tmp_path / "s.parquet"), robot.joint_names)

    missing, meta = cycle_samples(robot, [(0, "velocity_tuned", tiny_motion[0]), (1, "none", None)])
    assert meta["missing_segments"] == [1] and set(missing["segment"]) == {0}


def check_mcap_against_samples(path, samples: pd.DataFrame, joint_names) -> None:
    """Every MCAP message against its Parquet row (shared with the workflow test)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {s.id: s for s in summary.schemas.values()}
        for ch in summary.channels.values():
            s = schemas[ch.schema_id]
            assert ch.message_encoding == "json" and s.encoding == "jsonschema"
            assert json.loads(s.data) == SCHEMAS[s.name] and s.name.startswith("foxglove.")
    back = read_mcap(path)
    n = len(joint_names)
    q = samples[joint_cols("q", "rad", n)].to_numpy(float)
    qd = samples[joint_cols("qd", "rad_s", n)].to_numpy(float)
    u = samples[joint_cols("u", "nm", n)].to_numpy(float)
    tcp = samples[TCP_COLS].to_numpy(float)
    t_ns = np.round(samples["t_s"].to_numpy(float) * 1e9).astype(np.int64)
    for topic in ("/joint_states", "/tcp_pose", "/tf"):
        assert [ns for ns, _ in back[topic]] == list(t_ns)
    for i, (ns, msg) in enumerate(back["/joint_states"]):
        assert msg["timestamp"]["sec"] * 1_000_000_000 + msg["timestamp"]["nsec"] == ns
        assert [j["name"] for j in msg["joints"]] == list(joint_names)
        assert [j["position"] for j in msg["joints"]] == list(q[i])
        assert [j["velocity"] for j in msg["joints"]] == list(qd[i])
        assert [j["effort"] for j in msg["joints"]] == list(u[i])
    for i, (_, msg) in enumerate(back["/tcp_pose"]):
        p, o = msg["pose"]["position"], msg["pose"]["orientation"]
        assert [p["x"], p["y"], p["z"], o["x"], o["y"], o["z"], o["w"]] == list(tcp[i])
        assert msg["frame_id"] == "station"
