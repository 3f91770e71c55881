"""What the plant pays and how the wrist moves: the station and summary columns of issue 12, by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.dynamics import wrist
from ecomotion.report import tables
from ecomotion.results import columns


def motion(h: float, qdd) -> MidpointTrajectory:
    """One phase of intervals h with the accelerations qdd (M, n), from rest at 0: exact for the midpoint rule."""
    qdd = np.asarray(qdd, float)
    qd = np.vstack([np.zeros(qdd.shape[1]), np.cumsum(qdd * h, axis=0)])
    q = np.vstack([np.zeros(qdd.shape[1]), np.cumsum(h * 0.5 * (qd[1:] + qd[:-1]), axis=0)])
    return MidpointTrajectory(np.array([h]), len(qdd), q, qd, qdd, np.zeros_like(qdd))


def test_joint_travel_and_reversals_by_hand():
    # one joint: 0 -> +2 -> -2 -> 0 rad/s over three intervals of 1 s (reversal inside interval 1, at its middle)
    tr = motion(1.0, [[2.0], [-4.0], [2.0]])
    assert np.allclose(tr.q[:, 0], [0.0, 1.0, 1.0, 0.0])
    # |qd| integrates to 1 + (0.5 + 0.5) + 1 = 3 rad; q itself goes 0 -> 1.5 -> 0, i.e. 3 rad of travel
    assert wrist.joint_travel(tr) == pytest.approx([3.0])
    assert list(wrist.positions_with_turns(tr, 0)) == pytest.approx([0.0, 1.0, 1.5, 1.0, 0.0])
    assert list(wrist.direction_reversals(tr)) == [1]
    # two phases, a stop between them: on in the same direction no reversal, back the other way one
    stop = MidpointTrajectory(np.array([1.0, 1.0]), 2, np.array([[0, 0], [0.5, 0.5], [1, 1], [1.5, 0.5], [2, 0.0]]),
                              np.array([[0, 0], [1, 1], [0, 0], [1, -1], [0, 0.0]]),
                              np.array([[1, 1], [-1, -1], [1, -1], [-1, 1.0]]), np.zeros((4, 2)))
    assert list(wrist.direction_reversals(stop)) == [0, 1]


def test_reversals_count_only_beyond_the_dead_band():
    """A yield out and back by less than 0.25 deg is no reversal, by more it is one; a hiccup of a monotone
    motion is none; each is the hysteresis of the excursions between turning points (issue 25)."""
    band = wrist.REVERSAL_EXCURSION_RAD
    assert band == pytest.approx(np.radians(0.25)) and 4.3e-3 < band < 4.4e-3

    def out_and_back(amplitude):  # a triangle of accelerations: out by `amplitude` and back to the start
        a = 4.0 * amplitude  # intervals of 0.5 s: up, down, down, up
        return motion(0.5, [[a], [-a], [-a], [a]])

    for amplitude, reversals in ((1.5e-3, 0), (0.9 * band, 0), (1.1 * band, 1), (0.1, 1)):
        tr = out_and_back(amplitude)
        assert max(wrist.positions_with_turns(tr, 0)) == pytest.approx(amplitude)
        assert list(wrist.direction_reversals(tr)) == [reversals], amplitude
    assert wrist.hysteresis_reversals([0.0, 0.5, 0.499, 1.0]) == 0  # a 1 mrad step back while moving on
    assert wrist.hysteresis_reversals([0.0, 0.5, 0.49, 1.0]) == 2  # a 10 mrad one: back and on again
    # 6 mrad swings after a 3 mrad start: the first turn has 3 mrad before it, the second 6 mrad on both sides
    assert wrist.hysteresis_reversals([0.0, 0.003, -0.003, 0.003]) == 1
    assert wrist.wrist_joints(6) == [3, 4, 5] and wrist.wrist_joints(7) == [4, 5, 6] and wrist.wrist_joints(2) == []


def test_node_directions_keep_the_turns_of_the_motion():
    """The bound of step (iii)'s wrist_turns: between two turning points (dead band) a node gets its
    run's direction, a node in a hiccup against the run or a still joint's node against its net motion
    gets 0 (free); a motion that keeps the signs has no more reversals, and the motion itself keeps them."""
    band = wrist.REVERSAL_EXCURSION_RAD
    # joint 0: out 1 rad and back 0.25 rad (the turn at node 4); joint 1: a 1 mrad hiccup in a monotone motion;
    # joint 2: out 1 mrad and back (still)
    tr = motion(0.5, [[1.0, 1.0, 2e-3], [1.0, -1.0, 2e-3], [-1.0, 0.996, -2e-3], [-1.0, -1.0, -2e-3],
                      [-1.0, 1.0, 2e-3], [1.0, -1.0, -2e-3]])
    signs, still = wrist.node_directions(tr, [0, 1, 2])
    assert list(still) == [False, False, True]
    assert list(wrist.direction_reversals(tr)) == [1, 0, 0]
    assert list(signs[:, 0]) == [1, 1, 1, 1, 0, -1, -1]  # qd 0, .5, 1, .5, 0, -.5, 0: the turn at node 4 is free
    assert np.all(signs[:, 0] * tr.qd[:, 0] >= 0) and np.all(signs[:, 1] * tr.qd[:, 1] >= 0)
    assert np.sign(tr.q[-1, 1]) == 1 and set(signs[:, 1]) <= {0, 1}  # the hiccup's node is free, the run's are +1
    assert np.all(signs[:, 2] * tr.qd[:, 2] >= 0)
    # a second swing of joint 0 the signs forbid: against the sign at a node that has one
    twice = motion(0.5, [[1.0], [-1.0], [-1.0], [1.0], [1.0], [-1.0]])
    assert wrist.direction_reversals(twice)[0] == 2
    assert np.any(signs[:, 0] * twice.qd[:, 0] < 0)
    assert band > 1e-3


def test_run_corridors_bound_each_run_and_the_travel():
    """Each node lies within its runs' tuned range widened by slack x span; a motion within them that keeps
    the signs travels at most (1 + 2 slack) times as far; a swing further out is outside them."""
    tr = motion(0.5, [[1.0], [1.0], [-1.0], [-1.0], [-1.0], [1.0]])  # q: 0 .125 .5 .875 1 .875 .75
    lo, hi = wrist.run_corridors(tr, [0], 0.04)
    q = tr.q[:, 0]
    assert np.all((lo[:, 0] <= q) & (q <= hi[:, 0]))
    # run 1: 0 -> 1 (span 1), run 2: 1 -> 0.75 (span 0.25); the turn's node belongs to both
    assert lo[0, 0] == pytest.approx(-0.04) and hi[0, 0] == pytest.approx(1.04)
    assert hi[4, 0] == pytest.approx(1.01) and lo[4, 0] == pytest.approx(0.74)  # both runs: [-.04, 1.04] and [.74, 1.01]
    assert lo[-1, 0] == pytest.approx(0.74) and hi[-1, 0] == pytest.approx(1.01)
    further = motion(0.5, [[1.2], [1.0], [-1.2], [-1.0], [-1.0], [1.0]])  # overshoots the turn by 2.5 % of span
    assert np.any(further.q[:, 0] > hi[:, 0])
    lo2, hi2 = wrist.run_corridors(tr, [0], 0.0)
    span = (hi2[:, 0] - lo2[:, 0])
    assert np.all(span >= 0)
    assert np.all(np.isinf(wrist.run_corridors(motion(0.5, [[1e-3], [-1e-3]]), [0], 0.04)[0]))  # still: none


def test_wrist_criteria_per_joint():
    """Every wrist joint: at most twice the velocity-tuned reversals and at most 10 % more travel."""
    assert wrist.criteria([2, 3, 0], [4, 6, 0], [1.0, 1.0, 1.0], [1.1, 0.5, 1.0])
    assert not wrist.criteria([2, 3, 0], [4, 6, 1], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])  # 0 -> 1 reversal
    assert not wrist.criteria([2, 3, 1], [4, 6, 1], [1.0, 1.0, 1.0], [1.0, 1.11, 1.0])  # 11 % more travel
    assert not wrist.criteria([2, 3, 1], [4, 6, np.nan], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    # a joint the tuned motion holds still, moved 1e-7 rad (rear_floor's wrist1 in its 1 urad box): within the band
    assert wrist.criteria([0, 0, 0], [0, 0, 0], [0.0, 0.35, 5.38], [1.06e-7, 0.35, 5.38])
    assert not wrist.criteria([0, 0, 0], [0, 0, 0], [0.0, 0.35, 5.38], [0.01, 0.35, 5.38])  # 10 mrad is motion


def test_plant_costs_by_hand():
    plant = {"cycles_per_year": 200000, "price_per_kwh": 0.15, "currency": "EUR", "co2_kg_per_kwh": 0.25}
    c = tables.plant_costs(90_000.0, plant)  # 90 kJ per cycle
    # 90 kJ = 0.025 kWh; x 200000 = 5000 kWh = 5 MWh; 750 EUR; 1250 kg = 1.25 t
    assert c["electrical_energy_kj"] == pytest.approx(90.0)
    assert c["energy_mwh_per_year"] == pytest.approx(5.0)
    assert c["energy_cost_per_year"] == pytest.approx(750.0)
    assert c["co2_t_per_year"] == pytest.approx(1.25) and c["currency"] == "EUR"


def _segments(energies: dict, travel: dict) -> pd.DataFrame:
    rows = []
    for (method, seg), e in energies.items():
        rows.append({"segment": seg, "c_e": 1e-4, "method": method, "status": "ok" if method == "velocity_tuned"
                     else "converged", "valid": True, "fallback": False, "travel_time_s": 1.0,
                     "energy_nm2s": 1.0, "electrical_energy_j": e, "copper_loss_j": 0.1 * e,
                     "wrist_travel_rad": travel[(method, seg)][0], "wrist_reversals": travel[(method, seg)][1]})
    return pd.DataFrame(rows)


def test_station_and_summary_tables_say_what_the_plant_pays():
    seg = _segments({("velocity_tuned", 0): 40_000.0, ("velocity_tuned", 1): 50_000.0,
                     ("optimized", 0): 30_000.0, ("optimized", 1): 42_000.0},
                    {("velocity_tuned", 0): (1.0, 2), ("velocity_tuned", 1): (2.0, 0),
                     ("optimized", 0): (1.2, 3), ("optimized", 1): (2.1, 1)})
    plant = {"cycles_per_year": 100000, "price_per_kwh": 0.2, "currency": "SEK", "co2_kg_per_kwh": 0.05}
    st = tables.station_table(seg, plant, "electrical")
    assert list(st.columns) == columns.STATION.names
    vt, op = st.iloc[0], st.iloc[1]
    assert vt["method"] == "velocity_tuned" and op["method"] == "optimized"
    assert vt["electrical_energy_kj"] == pytest.approx(90.0) and op["electrical_energy_kj"] == pytest.approx(72.0)
    assert vt["energy_mwh_per_year"] == pytest.approx(90e3 / 3.6e6 * 1e5 / 1e3)  # 2.5 MWh
    assert op["energy_cost_per_year"] == pytest.approx(72e3 / 3.6e6 * 1e5 * 0.2)  # 400 SEK
    assert op["co2_t_per_year"] == pytest.approx(72e3 / 3.6e6 * 1e5 * 0.05 / 1e3)
    assert op["wrist_travel_change_pct"] == pytest.approx(100 * (3.3 / 3.0 - 1))
    assert op["wrist_reversal_ratio"] == pytest.approx(4 / 2)
    assert set(st["objective"]) == {"electrical"} and set(st["currency"]) == {"SEK"}
    summary = tables.summary_table({("x", "base"): st})
    assert list(summary.columns) == columns.SUMMARY.names
    r = summary.iloc[0]
    assert r["saving_mwh_per_year"] == pytest.approx(18e3 / 3.6e6 * 1e5 / 1e3)  # 0.5 MWh
    assert r["saving_cost_per_year"] == pytest.approx(100.0) and r["currency"] == "SEK"
    assert r["wrist_reversal_ratio"] == pytest.approx(2.0)
    text = tables.format_comparison("x/base", st)
    assert "c_el" in text and "90.00 kJ (100.0%)" in text and "72.00 kJ (80.0%)" in text and "2.50 MWh" in text
    par = tables.pareto_table(st)
    assert set(par["objective"]) == {"electrical"} and par["pareto_optimal"].all()


def test_paper_objective_keeps_its_table_ii():
    seg = _segments({("velocity_tuned", 0): 40_000.0, ("optimized", 0): 30_000.0},
                    {("velocity_tuned", 0): (1.0, 2), ("optimized", 0): (1.2, 3)})
    st = tables.station_table(seg)
    text = tables.format_comparison("x/base", st)
    assert text.splitlines()[0] == "x/base: velocity tuned vs optimised, summed over the segments (paper Table II)"
    assert "c_el" not in text and set(st["objective"]) == {"paper"}
    assert st.iloc[0]["energy_mwh_per_year"] == pytest.approx(40e3 / 3.6e6 * 200000 / 1e3)  # the defaults
