"""The drive model and the electrical objective through the workflow, on the tiny station.

Two runs in temporary copies of the project. ``zero``: the tiny station gives zero rotor inertia and
zero friction in robot.motors; scenario ``zero`` (the drive model on, with those zeros) gives the same
tables, timings and the dynamics' name apart, as scenario ``paper`` (the paper's model: the drive model
off), both without the torque-rate limit. ``el``: the tiny station as it is (the built-in estimates of
the IRB 6640's drives), the default dynamics (the drive model, the rate limit) and objective electrical.
Each run makes the tables its tests read, not the figures and the playback (PNG and HTML, which no test
here reads; most of a run's job CPU): ``zero`` every Parquet table of both scenarios (the station's, the
exported samples, the tracking), ``el`` the station's tables and the summary over the stations.
"""

import numpy as np
import pandas as pd
import pytest
import yaml

from ecomotion.acceptance.verdict import judge
from ecomotion.dynamics.energy import electrical_energy
from ecomotion.dynamics.friction import rnea_rows
from ecomotion.jobs.layout import PATHS
from ecomotion.results.io import read_trajectory
from ecomotion.station.check import load_station
from runs import TEST_CONFIG, assert_same_tables, copy_project, plan, station_tables, write_overlay

pytestmark = pytest.mark.slow
ZERO = {"rotor_inertia_kgm2": [0.0] * 6, "viscous_friction_nms_rad": [0.0] * 6, "coulomb_friction_nm": [0.0] * 6}
DRIVES = {"rotor_inertia": True, "friction": True}
NO_RATE = {"enabled": False}
PAPER = {"drives": {"rotor_inertia": False, "friction": False}, "torque_rate": NO_RATE}
C_EL = [0.0, 1.0e-3]
EL = {"objective": "electrical", "electrical_weights": C_EL}
CE = ("0", "1e-08")  # the tiny station's energy weights, as in file names


def every_table(scenario: str) -> list[str]:
    """Targets that make every Parquet table of the tiny station in a scenario: its station tables, the
    exported samples of every weight, the tracking tables (the same jobs as the default target's, but for
    the figures and the playback)."""
    wc = {"station": "tiny", "scenario": scenario}
    return (station_tables("tiny", scenario) + [PATHS["report_tracking"]["table"].format(**wc)]
            + [PATHS["export_trajectory"]["samples"].format(ce=ce, **wc) for ce in CE])


@pytest.fixture(scope="module")
def zero(tmp_path_factory):
    d = copy_project(tmp_path_factory.mktemp("zero"))
    tiny = d / "stations" / "tiny" / "station.yaml"
    raw = yaml.safe_load(tiny.read_text())
    raw["robot"]["motors"] = ZERO
    tiny.write_text(yaml.safe_dump(raw, sort_keys=False))
    # the same step (iii) in both (the paper scenario of config.yaml leaves the wrist free, as the paper does):
    # only the drive model differs, with zero parameters
    overlay = write_overlay(d, "zero", {"scenarios": {"zero": {"drives": DRIVES, "torque_rate": NO_RATE,
                                                               "optimization": {"wrist_turns": False}},
                                                      "paper": PAPER}, "run_scenarios": ["zero", "paper"]})
    plan(d, (TEST_CONFIG, overlay), execute=True, targets=every_table("zero") + every_table("paper"))
    return d


@pytest.fixture(scope="module")
def el(tmp_path_factory):
    d = copy_project(tmp_path_factory.mktemp("el"))
    overlay = write_overlay(d, "el", {"scenarios": {"el": EL}, "run_scenarios": ["el"]})
    plan(d, (TEST_CONFIG, overlay), execute=True,
         targets=station_tables("tiny", "el") + [PATHS["summarize_stations"]["table"]])
    return d


def test_zero_drive_parameters_give_todays_tables(zero):
    """Every table of the run (plans, trajectories, summaries, exported samples, tracking, reports) equal to
    those of the paper's model (the drive model off), timing columns and the dynamics' name apart."""
    a, b = zero / "results" / "tiny" / "paper", zero / "results" / "tiny" / "zero"
    for f in (a / "report").glob("*.parquet"):  # the one column that names the model
        for root in (a, b):
            df = pd.read_parquet(root / "report" / f.name)
            if "dynamics" in df:
                df.drop(columns="dynamics").to_parquet(root / "report" / f.name)
    n = assert_same_tables(a, b)
    # plans, tuned, optimised, summaries, moves, programs, reports; samples, tracking, its report
    assert n == 3 * 2 + 2 * 6 + 3 * 6 + 3 + 2 + 2 + 3 + 2 + 2 * 2 + 1, n


def test_electrical_objective_end_to_end(el, zero):
    res = el / "results" / "tiny" / "el"
    st = load_station(el / "stations" / "tiny", EL)
    r = st.robot
    assert np.any(r.model.armature) and r.friction is not None
    seg = pd.read_parquet(res / "report" / "segments.parquet")
    assert sorted(seg["c_e"].unique()) == C_EL and seg["valid"].all()
    folder = {"velocity_tuned": "tune_velocity", "optimized": "solve_ocp"}
    data = r.model.createData()
    for _, row in seg.iterrows():
        traj, _ = read_trajectory(res / folder[row["method"]] / f"seg{row['segment']:02d}" / f"ce{row['c_e']:g}.parquet")
        # the written torques are the inverse dynamics with the rotor inertia and the friction
        qm, vm = traj.midpoint_state()
        np.testing.assert_allclose(traj.u, rnea_rows(r.model, data, qm, vm, traj.qdd, r.friction),
                                   rtol=1e-9, atol=1e-6 * r.u_max.max())
        assert judge(r, traj).ok or row["method"] == "optimized"
        # the job's objective is T + c_el E_el of the motor model the report uses
        e = electrical_energy(r.motors, traj).electrical_energy_j
        assert row["electrical_energy_j"] == pytest.approx(e)
        assert row["objective"] == pytest.approx(traj.duration + row["c_e"] * e, rel=1e-9)
    both = seg.pivot_table(index=["segment", "c_e"], columns="method", values="objective")
    assert np.all(both["optimized"] <= both["velocity_tuned"] * (1 + 1e-9))
    station = pd.read_parquet(res / "report" / "station.parquet")
    assert set(station["objective"]) == {"electrical"}
    assert np.allclose(station["electrical_energy_kj"], station["electrical_energy_j"] / 1e3)
    assert np.all(station["energy_mwh_per_year"] > 0)
    text = (res / "report" / "comparison.txt").read_text()
    assert "c_el" in text and "kJ" in text and "MWh" in text
    summary = pd.read_parquet(el / "results" / "summary.parquet")
    assert len(summary) == len(C_EL) and set(summary["objective"]) == {"electrical"}
    assert np.all(np.isfinite(summary["saving_mwh_per_year"]))
    # the drive model changes the motion: the tuned cycle is slower than without it (the paper's model)
    base = pd.read_parquet(zero / "results" / "tiny" / "paper" / "report" / "station.parquet")
    t = lambda df: df[(df["c_e"] == 0) & (df["method"] == "velocity_tuned")]["cycle_travel_time_s"].iloc[0]  # noqa: E731
    assert t(station) > t(base)
