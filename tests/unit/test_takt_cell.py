"""Two robots at takt (issue 30) on tiny_cell, whose swings cross in the middle: each robot's allocation,
coordinated and certified, its budget tightened by the waits until the cell meets the takt.

Kept cheap (under 20 s of CPU, from 56 s): each robot's own self-collision list is the built-in robot's
rather than derived (a robot against itself plays no part in the coordination, robot against robot, and
deriving the two robots' matrices was two thirds of the module's time), the meetings are found at a
0.05 s resolution (the certificate of the coordinated cycle is exact at any resolution; a coarser one only
widens the forbidden offsets; at 0.1 s the tight takt is no longer met) and the fastest cell, which is
also the single weight c_e = 0, and each takt's allocation are coordinated once for both tests.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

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
RESOLUTION_S = 0.05  # of the meetings (the cell jobs' default: 0.01 s)
SLACKS = (0.05, 5.0)  # takts above the fastest coordinated cycle (4.6 s) [s]


def _tuned(st, a, b, ce):
    return tune_velocity(st.robot.model, np.linspace(a, b, 5), st.robot.qd_max, st.robot.u_max, Objective(c_e=ce),
                         TimingSettings(N=30)).trajectory


@pytest.fixture(scope="module")
def cell_file(tmp_path_factory):
    """tiny_cell with each robot's own self-collision list (see the module doc)."""
    d = yaml.safe_load(CELL.read_text())
    for r in d["robots"]:
        r["robot"]["self_collision"] = {"derive": False}
    p = tmp_path_factory.mktemp("tiny_cell") / "station.yaml"
    p.write_text(yaml.safe_dump(d))
    return p


@pytest.fixture(scope="module")
def robots(cell_file):
    """Per robot home -> weld -> home, velocity tuned at three weights (slower and cheaper as c_e grows)."""
    out = []
    for r in ("left", "right"):
        st = load_station(cell_file, None, r)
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


def _energy(robots, ce) -> float:
    """Every robot's every segment at weight ce [J]."""
    return sum(float(rw["electrical_energy_j"]) for r in robots for _, rw in r.fronts[r.fronts["c_e"] == ce].iterrows())


def _cell_at(robots, ce):
    """The cell with every segment of every robot at weight ce, coordinated."""
    parts = {r.name: [(k, "velocity_tuned", r.trajectories[("velocity_tuned", k, ce)]) for k in (0, 1)] for r in robots}
    return coordinate([RobotInput(r.name, r.station, r.robot, parts[r.name]) for r in robots], D_C, ce,
                      RESOLUTION_S, 30.0)


@pytest.fixture(scope="module")
def fastest(robots):
    """The fastest cell: every segment at c_e = 0, the fastest point of each front (the first test checks it)."""
    return _cell_at(robots, 0.0)


@pytest.fixture(scope="module")
def at_takts(robots, fastest):
    """{slack: the cell at the takt of the fastest coordinated cycle plus slack}."""
    base = fastest.rows["cell"][-1]["cycle_time_s"]
    return {s: cell_at_takt(robots, D_C, base + s, resolution_s=RESOLUTION_S, time_limit_s=30.0) for s in SLACKS}


def test_the_cell_meets_the_takt_certified_with_the_waits_counted(robots, fastest, at_takts):
    assert fastest.ok
    for r in robots:  # c_e = 0 is every segment's fastest point
        assert all(rw.loc[rw["travel_time_s"].idxmin(), "c_e"] == 0.0 for rw in takt.front_points(r.fronts)[1])
    cell = fastest.rows["cell"][-1]
    assert cell["wait_s"] > 0  # the swings cross: the fastest cycle needs a wait
    for slack in SLACKS:
        tk = cell["cycle_time_s"] + slack
        ct = at_takts[slack]
        assert ct.status == "met", ct.reason
        c = ct.result.rows["cell"][-1]
        assert ct.result.ok and c["status"] == "ok" and c["cycle_time_s"] <= tk  # coordinated, certified, on time
        for r in robots:  # every chosen motion is on its robot's fronts
            assert all(bool(row["on_front"]) for row in ct.chosen[r.name])
        # no more energy than the single weight c_e = 0, whose coordinated cell (the fastest) meets every takt
        # here; with 5 s to spare the allocation uses them: far cheaper
        assert energy_j(ct) <= _energy(robots, 0.0) + 1e-6
        if slack > 1.0:
            assert energy_j(ct) < 0.9 * _energy(robots, 0.0)
    # a takt no robot alone can meet
    alone = min(takt.front_points(r.fronts)[2][0][0][0] for r in robots)
    ct = cell_at_takt(robots, D_C, 0.5 * alone, resolution_s=RESOLUTION_S, time_limit_s=30.0)
    assert ct.status == "infeasible" and "alone cannot meet" in ct.reason and ct.result is None


def test_the_cell_takt_table_and_its_text(robots, fastest, at_takts):
    from ecomotion.results.columns import CELL_TAKT
    from ecomotion.steps.takt_cell import format_cell_takt, takt_rows

    tk = fastest.rows["cell"][-1]["cycle_time_s"] + 5.0
    ct = at_takts[5.0]
    # the single weight: c_e = 0's coordinated cell (the cells at 3e-7 and 3e-6 take 11.0 s and 12.2 s, over
    # this takt of 9.6 s, measured once: not coordinated here for their cost)
    c, e = fastest.rows["cell"][-1], _energy(robots, 0.0)
    single = {"status": "met", "c_e": 0.0, "cycle_time_s": c["cycle_time_s"], "wait_s": c["wait_s"],
              "finish_s": c["finish_s"], "electrical_energy_j": e}
    rows = takt_rows(ct, single, tk)
    df = pd.DataFrame(rows, columns=CELL_TAKT.names)
    cell = df[(df["robot"] == "cell") & (df["plan"] == "allocation")].iloc[0]
    assert cell["status"] == "met" and cell["meets_takt"] and cell["cycle_time_s"] <= tk
    saving = 100.0 * (1.0 - energy_j(ct) / e)
    assert cell["saving_vs_single_weight_pct"] == pytest.approx(saving) and saving > 10.0
    seg = df[(df["plan"] == "allocation") & (df["segment"] >= 0)]
    assert len(seg) == 4 and cell["electrical_energy_j"] == pytest.approx(seg["electrical_energy_j"].sum())
    for r in ("left", "right"):
        rr = df[(df["robot"] == r) & (df["segment"] == -1)].iloc[0]
        assert rr["travel_time_s"] == pytest.approx(seg[seg["robot"] == r]["travel_time_s"].sum())
        assert rr["electrical_energy_j"] == pytest.approx(seg[seg["robot"] == r]["electrical_energy_j"].sum())
        assert rr["finish_s"] <= cell["finish_s"] + 1e-9
    text = format_cell_takt("tiny_cell", rows)
    assert "allocation, coordinated" in text and f"saves {saving:.1f}%" in text
