"""Time-constrained solves where a front is too coarse (issue 30): which gaps, and one solve on two_dof.

On the paper's two-joint case the sweep at two weights leaves a gap in the segment's front; the solve at
the gap's midpoint meets its bound, passes the verdict and the independent dense clearance check, lies at
or below the front's line between its neighbours, and enters the fronts (and can be chosen at a takt).
"""

import numpy as np
import pandas as pd
import pytest

from dense_clearance import dense_trajectory_clearance
from ecomotion.acceptance import OPTIMIZED_LIMIT_TOL, judge
from ecomotion.dynamics.energy import electrical_energy
from ecomotion.ocp import OcpSettings
from ecomotion.report import takt
from ecomotion.report.takt_points import GAP_S, bound_label, refine_points
from ecomotion.results.takt_columns import TAKT_FRONTS, TAKT_POINT
from ecomotion.station.station import segments
from ecomotion.steps.optimize import ocp_step
from ecomotion.steps.time_bound import TIME_BOUND_VALID, interpolated_energy, time_bound_step
from ecomotion.steps.tune import tune_step

N = 10
WEIGHTS = (0.0, 1e-7)
# the two_dof path as RRTConnect plans it in a fresh process (tests/unit/test_trust_region.py)
TWO_DOF_PATH = np.array([[0.59341195, -0.2443461], [0.03509468, 0.00782926], [-0.06981317, 0.52359878]])


def row(k, ce, method, status, t, e, valid=True):
    return {"segment": k, "start": f"p{k}", "end": f"p{k + 1}", "c_e": ce, "method": method, "status": status,
            "valid": valid, "travel_time_s": t, "electrical_energy_j": e}


# -- which gaps ----------------------------------------------------------------------------------
def test_the_gaps_wider_than_the_threshold_next_to_the_allocation_first():
    opt = "optimized", "converged"
    seg = pd.DataFrame([row(0, 0.0, *opt, 1.0, 500.0), row(0, 1e-8, *opt, 1.5, 300.0),
                        row(0, 1e-7, *opt, 1.55, 290.0),  # 0.05 s: under the threshold
                        row(1, 0.0, *opt, 1.0, 400.0), row(1, 1e-8, *opt, 1.3, 380.0),
                        row(1, 1e-7, *opt, 2.0, 100.0), row(1, 1e-6, "velocity_tuned", "ok", 2.6, 90.0)])
    fronts = takt.fronts_table(seg)
    assert refine_points(fronts, None, None, GAP_S, 0) == []
    widest = refine_points(fronts, None, None, GAP_S, 10)
    assert [(p["segment"], p["gap_s"]) for p in widest] == [(1, pytest.approx(0.7)), (1, pytest.approx(0.6)),
                                                            (0, pytest.approx(0.5)), (1, pytest.approx(0.3))]
    p = widest[0]  # 1.3 s .. 2.0 s: within 1.65 s, from the faster neighbour, 100 / its slope
    assert p["time_bound_s"] == 1.65 and p["label"] == "1.650" == bound_label(1.65)
    assert (p["start_method"], p["start_c_e"]) == ("optimized", 1e-8)
    assert p["price_s_per_j"] == pytest.approx(100 / ((380 - 100) / 0.7))
    assert interpolated_energy(p, 1.65) == pytest.approx(240.0) and interpolated_energy(p, 9.0) == 100.0
    # a takt whose allocation puts segment 0 on its slow end (1.5 s) and segment 1 on 1.3 s: their gaps first
    fixed = takt.Fixed(0.0, 0.0, 0.0, True)
    near = refine_points(fronts, fixed, 2.8, GAP_S, 2)
    assert takt.at_takt(fronts, fixed, 2.8)[2][1]["travel_time_s"] == 1.3
    assert [(p["segment"], p["time_bound_s"]) for p in near] == [(1, 1.65), (0, 1.25)]
    assert refine_points(fronts, None, None, 0.65, 10)[0]["gap_s"] == pytest.approx(0.7)
    assert len(refine_points(fronts, None, None, 0.65, 10)) == 1


def test_a_time_bounded_point_joins_the_fronts_and_the_allocation_can_choose_it():
    seg = pd.DataFrame([row(0, 0.0, "optimized", "converged", 1.0, 500.0),
                        row(0, 1e-8, "optimized", "converged", 2.0, 100.0)])
    pt = {**TAKT_POINT.row(segment=0, time_bound_s=1.5, status="converged", valid=True, within_bound=True,
                           travel_time_s=1.5, electrical_energy_j=200.0)}
    bad = {**TAKT_POINT.row(segment=0, time_bound_s=1.2, status="fallback", valid=False)}
    fronts = takt.fronts_table(seg, pd.DataFrame([pt, bad]))
    assert list(fronts.columns) == TAKT_FRONTS.names
    tb = fronts[fronts["method"] == takt.TIME_BOUNDED].set_index("time_bound_s")
    assert tb.loc[1.5, "on_front"] and not tb.loc[1.2, "candidate"] and tb.loc[1.5, "start"] == "p0"
    station = pd.DataFrame([{"approach_depart_time_s": 0.0, "approach_depart_failed": 0, "process_time_s": 0.0,
                             "fixed_time_s": 0.0}])
    chosen, tab = takt.takt_table(fronts, station, 1.6, "x")
    seg_rows = tab[(tab["plan"] == "allocation") & (tab["segment"] == 0)]
    assert seg_rows["method"].tolist() == [takt.TIME_BOUNDED] and seg_rows["time_bound_s"].tolist() == [1.5]
    assert takt.allocation_choice(tab) == ("optimal", [(0, takt.TIME_BOUNDED, 1.5)])
    assert takt.motion_key(chosen[chosen["chosen"]].iloc[0]) == (takt.TIME_BOUNDED, 0, 1.5)
    assert "time_bounded within 1.500 s on 1 segment" in takt.format_takt("s", tab)
    # the single weights never take a time-bounded motion: c_e = 0 (1.0 s, 500 J) is the one that meets 1.6 s
    cyc = tab[tab["segment"] == -1].set_index("plan")
    assert cyc.loc["single_weight", "status"] == "met" and cyc.loc["single_weight", "c_e"] == 0.0
    assert cyc.loc["allocation", "saving_vs_single_weight_pct"] == pytest.approx(60.0)


# -- one solve -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def swept(two_dof_station, tmp_path_factory):
    """two_dof's segment at two weights (velocity tuned and optimised) and its fronts."""
    st, cache = two_dof_station, str(tmp_path_factory.mktemp("ocp"))
    sg = segments(st)[0]
    assert np.allclose(TWO_DOF_PATH[[0, -1]], [sg.q_start, sg.q_end], atol=1e-7)
    rows, trajs = [], {}
    for ce in WEIGHTS:
        tv, _ = tune_step(st, 0, TWO_DOF_PATH, ce, N)
        opt, _, orow = ocp_step(st, 0, tv, ce, N, cache)
        for m, tr, status in (("velocity_tuned", tv, "ok"), ("optimized", opt, orow["status"])):
            trajs[(m, ce)] = tr
            e = electrical_energy(st.robot.motors, tr).electrical_energy_j
            rows.append({**row(0, ce, m, status, tr.duration, e), "valid": status in ("ok", *TIME_BOUND_VALID)})
    seg = pd.DataFrame(rows)
    return st, cache, seg, takt.fronts_table(seg), trajs


@pytest.fixture(scope="module")
def solved(swept):
    st, cache, seg, fronts, trajs = swept
    points = refine_points(fronts, None, None, 0.02, 1)
    assert len(points) == 1, fronts
    p = points[0]
    start = trajs[(p["start_method"], p["start_c_e"])]
    traj, iters, r = time_bound_step(st, 0, start, p, N, cache, OcpSettings())
    return p, traj, iters, r


def test_the_solve_meets_its_bound_is_verified_and_lies_below_the_front(swept, solved):
    st, _, _, fronts, _ = swept
    p, traj, iters, r = solved
    assert set(r) <= set(TAKT_POINT.names)
    assert r["status"] in TIME_BOUND_VALID and r["valid"], r["reason"]
    assert traj.duration <= p["time_bound_s"] and r["within_bound"]
    assert traj.duration > p["faster_travel_time_s"]  # it used the time it was given
    assert r["iterations"] >= 1 and len(iters) >= r["iterations"]
    cm = st.collision_model()
    v = judge(st.robot, traj, cm, OPTIMIZED_LIMIT_TOL)
    assert v.ok, v.reason
    assert dense_trajectory_clearance(cm, traj, step_m=2e-3).min_clearance_m >= cm.d_c
    e = electrical_energy(st.robot.motors, traj).electrical_energy_j
    assert e == pytest.approx(r["electrical_energy_j"], rel=1e-12)
    assert e <= interpolated_energy(p, traj.duration) + 1e-9 * e and r["interpolated_energy_j"] >= e
    assert e < p["faster_electrical_energy_j"]


def test_the_fronts_include_the_solved_point(swept, solved):
    _, _, seg, _, _ = swept
    p, traj, _, r = solved
    fronts = takt.fronts_table(seg, pd.DataFrame([TAKT_POINT.row(**r)]))
    tb = fronts[fronts["method"] == takt.TIME_BOUNDED]
    assert len(tb) == 1 and tb["on_front"].all() and tb["time_bound_s"].iloc[0] == p["time_bound_s"]
    assert tb["travel_time_s"].iloc[0] == traj.duration
    # a takt that fits it exactly: the allocation takes it, the sweep's points alone would be slower or dearer
    station = pd.DataFrame([{"approach_depart_time_s": 0.0, "approach_depart_failed": 0, "process_time_s": 0.0,
                             "fixed_time_s": 0.0}])
    _, tab = takt.takt_table(fronts, station, float(p["time_bound_s"]), "x")
    assert takt.allocation_choice(tab)[1] == [(0, takt.TIME_BOUNDED, p["time_bound_s"])]


def test_a_start_slower_than_the_bound_fails_without_solving(swept):
    st, cache, _, _, trajs = swept
    start = trajs[("optimized", WEIGHTS[-1])]
    p = {"time_bound_s": 0.5 * start.duration, "gap_s": 0.1, "start_method": "optimized", "start_c_e": 0.0,
         "price_s_per_j": 1.0, "slower_travel_time_s": 1.0, "slower_electrical_energy_j": 1.0}
    traj, iters, r = time_bound_step(st, 0, start, p, N, cache)
    assert traj is None and iters == [] and r["status"] == "failed" and "more than the bound" in r["reason"]


# -- the slow end ----------------------------------------------------------------------------------
def test_the_slow_end_beyond_the_slowest_point_where_the_allocation_leaves_slack():
    opt = "optimized", "converged"
    seg = pd.DataFrame([row(0, 0.0, *opt, 1.0, 500.0), row(0, 1e-8, *opt, 2.0, 100.0),
                        row(1, 0.0, *opt, 1.0, 400.0), row(1, 1e-8, *opt, 1.5, 300.0),
                        row(2, 0.0, *opt, 1.0, 50.0)])  # one point: no slope, no slow end
    fronts = takt.fronts_table(seg)
    fixed = takt.Fixed(0.0, 0.0, 1.0, True)
    # takt 11.5: all on their slowest (2.0 + 1.5 + 1.0 + 1 s fixed = 5.5 s), 6 s unspent over the two with a slope
    ends = refine_points(fronts, fixed, 11.5, GAP_S, 0, slow_end=True)
    assert [(p["segment"], p["kind"], p["time_bound_s"]) for p in ends] == [(0, "slow_end", 5.0), (1, "slow_end", 4.5)]
    p = ends[0]
    assert (p["start_method"], p["start_c_e"], p["faster_travel_time_s"]) == ("optimized", 1e-8, 2.0)
    assert p["price_s_per_j"] == pytest.approx(100 / 400.0) and p["gap_s"] == pytest.approx(3.0)
    assert interpolated_energy(p, 4.0) == 100.0  # the front extended flat: a new point only below the slowest
    assert refine_points(fronts, fixed, 11.5, GAP_S, 0) == []  # off
    # with the gaps: the slow ends first, then the widest gaps, max_points counting the gaps only
    both = refine_points(fronts, fixed, 11.5, GAP_S, 1, slow_end=True)
    assert [p["kind"] for p in both] == ["slow_end", "slow_end", "gap"]
    # no slack left (takt 5.5 s), or not more than gap_s (5.6 s): none; a takt not met: none
    assert refine_points(fronts, fixed, 5.5, GAP_S, 0, slow_end=True) == []
    assert refine_points(fronts, fixed, 5.6, GAP_S, 0, slow_end=True) == []
    assert refine_points(fronts, fixed, 3.0, GAP_S, 0, slow_end=True) == []
    # a segment the allocation keeps off its slowest point is not extended: at 5.0 s segment 1 runs at 1.0 s
    tight = refine_points(fronts, fixed, 5.0 + 0.2, GAP_S, 0, slow_end=True)
    assert takt.at_takt(fronts, fixed, 5.2)[2][1]["travel_time_s"] == 1.0
    assert [(p["segment"], p["time_bound_s"]) for p in tight] == [(0, 2.2)]


def test_a_slow_end_solve_spends_the_time_for_less_energy(swept):
    """two_dof at a takt far above its slowest motion: the slow-end solve from the slowest point uses less
    electrical energy than it, is verified and keeps its clearance densely."""
    st, cache, _, fronts, trajs = swept
    slowest = fronts[fronts["on_front"]].sort_values("travel_time_s").iloc[-1]
    fixed = takt.Fixed(0.0, 0.0, 0.0, True)
    (p,) = refine_points(fronts, fixed, 3.0 * float(slowest["travel_time_s"]), GAP_S, 0, slow_end=True)
    assert p["kind"] == "slow_end" and p["faster_travel_time_s"] == slowest["travel_time_s"]
    start = trajs[(p["start_method"], p["start_c_e"])]
    traj, _, r = time_bound_step(st, 0, start, p, N, cache, OcpSettings())
    assert r["status"] in TIME_BOUND_VALID and r["valid"] and r["kind"] == "slow_end", r["reason"]
    e = electrical_energy(st.robot.motors, traj).electrical_energy_j
    # less energy within the bound (here it is faster too: the velocity-tuned slowest point keeps the planned path)
    assert e < float(slowest["electrical_energy_j"]) and traj.duration <= p["time_bound_s"] and r["within_bound"]
    assert r["interpolated_energy_j"] == pytest.approx(float(slowest["electrical_energy_j"]))
    cm = st.collision_model()
    v = judge(st.robot, traj, cm, OPTIMIZED_LIMIT_TOL)
    assert v.ok, v.reason
    assert dense_trajectory_clearance(cm, traj, step_m=2e-3).min_clearance_m >= cm.d_c
    print(f"slow end: {slowest['travel_time_s']:.3f} s, {float(slowest['electrical_energy_j']):.1f} J -> "
          f"{traj.duration:.3f} s, {e:.1f} J ({r['status']}, {r['iterations']} steps)")
