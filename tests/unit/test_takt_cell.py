"""Two robots at takt (issue 30) on tiny_cell, whose swings cross in the middle: each robot's allocation,
coordinated and certified, its budget tightened by the waits until the cell meets the takt."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ecomotion.dynamics.energy import electrical_energy
from ecomotion.dynamics.objective import Objective
from ecomotion.report import takt
from ecomotion.station.check import load_station
from ecomotion.steps.coordinate import RobotInput, coordinate
from ecomotion.steps.takt_cell import RobotFronts, cell_at_takt, energy_j
from ecomotion.timing import TimingSettings, tune_velocity

ROOT = Path(__file__).resolve().parents[2]
CELL = ROOT / "stations" / "tiny_cell" / "station.yaml"
D_C = 0.01
WEIGHTS = (0.0, 3e-7, 3e-6)


def _tuned(st, a, b, ce):
    return tune_velocity(st.robot.model, np.linspace(a, b, 5), st.robot.qd_max, st.robot.u_max, Objective(c_e=ce),
                         TimingSettings(N=30)).trajectory


@pytest.fixture(scope="module")
def robots():
    """Per robot home -> weld -> home, velocity tuned at three weights (slower and cheaper as c_e grows)."""
    out = []
    for r in ("left", "right"):
        st = load_station(CELL, None, r)
        rows, trajs = [], {}
        for k, (a, b, s, e) in enumerate([(st.home, st.welds[0], "home", st.weld_names[0]),
                                          (st.welds[0], st.home, st.weld_names[0], "home")]):
            for ce in WEIGHTS:
                tr = _tuned(st, a, b, ce)
                trajs[("velocity_tuned", k, ce)] = tr
                rows.append({"segment": k, "start": s, "end": e, "c_e": ce, "method": "velocity_tuned", "status": "ok",
                             "valid": True, "travel_time_s": tr.duration,
                             "electrical_energy_j": electrical_energy(st.robot.motors, tr).electrical_energy_j})
        out.append(RobotFronts(r, st, st.robot, takt.fronts_table(pd.DataFrame(rows)), 0.0, 0.5, {}, trajs))
    return out


def _fastest_cell(robots):
    inputs = []
    for r in robots:
        _, _, pts = takt.front_points(r.fronts)
        segs, rows, _ = takt.front_points(r.fronts)
        pick = [rw.iloc[int(np.argmin(rw["travel_time_s"].to_numpy()))] for rw in rows]
        inputs.append(RobotInput(r.name, r.station, r.robot, [(int(c["segment"]), c["method"],
                                 r.trajectories[(c["method"], int(c["segment"]), float(c["c_e"]))]) for c in pick]))
    return coordinate(inputs, D_C, np.nan, 0.01, 30.0)


def test_the_cell_meets_the_takt_certified_with_the_waits_counted(robots):
    fast = _fastest_cell(robots)
    assert fast.ok
    cell = fast.rows["cell"][-1]
    assert cell["wait_s"] > 0  # the swings cross: the fastest cycle needs a wait
    for slack in (0.05, 0.3, 5.0):
        tk = cell["cycle_time_s"] + slack
        ct = cell_at_takt(robots, D_C, tk, time_limit_s=30.0)
        assert ct.status == "met", ct.reason
        c = ct.result.rows["cell"][-1]
        assert ct.result.ok and c["status"] == "ok" and c["cycle_time_s"] <= tk  # coordinated, certified, on time
        for r in robots:  # every chosen motion is on its robot's fronts
            assert all(bool(row["on_front"]) for row in ct.chosen[r.name])
        assert energy_j(ct) <= sum(float(rw["electrical_energy_j"]) for r in robots
                                   for rw in takt.front_points(r.fronts)[1] for rw in [rw.loc[rw["travel_time_s"].idxmin()]]) + 1e-6
    # a takt no robot alone can meet
    alone = min(takt.front_points(r.fronts)[2][0][0][0] for r in robots)
    ct = cell_at_takt(robots, D_C, 0.5 * alone, time_limit_s=30.0)
    assert ct.status == "infeasible" and "alone cannot meet" in ct.reason


def test_the_cell_takt_table_and_its_text(robots):
    from ecomotion.results.columns import CELL_TAKT
    from ecomotion.steps.takt_cell import format_cell_takt, takt_rows

    fast = _fastest_cell(robots).rows["cell"][-1]
    tk = fast["cycle_time_s"] + 0.3
    ct = cell_at_takt(robots, D_C, tk, time_limit_s=30.0)
    single = {"status": "met", "c_e": 0.0, "cycle_time_s": fast["cycle_time_s"], "wait_s": fast["wait_s"],
              "finish_s": fast["finish_s"], "electrical_energy_j": energy_j(ct) * 2}
    rows = takt_rows(ct, single, tk)
    df = pd.DataFrame(rows, columns=CELL_TAKT.names)
    cell = df[(df["robot"] == "cell") & (df["plan"] == "allocation")].iloc[0]
    assert cell["status"] == "met" and cell["meets_takt"] and cell["cycle_time_s"] <= tk
    assert cell["saving_vs_single_weight_pct"] == pytest.approx(50.0)
    seg = df[(df["plan"] == "allocation") & (df["segment"] >= 0)]
    assert len(seg) == 4 and cell["electrical_energy_j"] == pytest.approx(seg["electrical_energy_j"].sum())
    for r in ("left", "right"):
        rr = df[(df["robot"] == r) & (df["segment"] == -1)].iloc[0]
        assert rr["travel_time_s"] == pytest.approx(seg[seg["robot"] == r]["travel_time_s"].sum())
        assert rr["finish_s"] <= cell["finish_s"] + 1e-9
    text = format_cell_takt("tiny_cell", rows)
    assert "allocation, coordinated" in text and "saves 50.0%" in text
