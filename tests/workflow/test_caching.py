"""Caching and sweeps, asserted on the list of jobs that the Snakemake API says a run would execute.

On the tiny station (3 segments, energy weights 0 and 1e-8, N = 10): a second run does
nothing; changing or adding one weight reruns only that weight's tune and optimise jobs and
the aggregates; editing one weld reruns exactly the two segments touching it; a scenario has
its own folder and its settings reach its jobs; two runs from scratch give the same tables
apart from timings. Each run is in its own temporary copy (the API changes directory).
"""

import pandas as pd
import pytest
import yaml

from ecomotion.results.io import read_meta
from runs import (PER_SEGMENT, TEST_CONFIG, Job, aggregates, assert_same_tables, clone_run, copy_project, counts,
                  plan, write_overlay)

pytestmark = pytest.mark.slow

SEGMENTS = ["seg00", "seg01", "seg02"]
WEIGHTS = ["0", "1e-08"]  # the tiny station's energy weights, as in file names


@pytest.fixture(scope="module")
def done(tiny_copy):
    """The tiny station, run to the end once (the session's run, conftest.py; this module's copy)."""
    optimised = sorted((tiny_copy / "results" / "tiny" / "base" / "solve_ocp").glob("seg*/ce*_summary.parquet"))
    assert len(optimised) == len(SEGMENTS) * len(WEIGHTS)
    return tiny_copy


@pytest.fixture
def clone(done, tmp_path):
    return clone_run(done, tmp_path / "p")


def segment_jobs(jobs, rule):
    return {(j.segment, j.ce) for j in jobs if j.rule == rule}


def assert_only_weight_reran(jobs, ce):
    assert segment_jobs(jobs, "plan_path") == set()
    for rule in ("tune_velocity", "solve_ocp"):
        assert segment_jobs(jobs, rule) == {(s, ce) for s in SEGMENTS}, rule
    agg = {j.rule for j in aggregates(jobs)}
    assert {"collect_tuning", "collect_ocp", "report_station"} <= agg
    assert "collect_plans" not in agg  # the plans did not change
    assert all(j.segment is None for j in aggregates(jobs))


def test_planning_once_per_segment_tuning_and_optimisation_once_per_weight(tmp_path):
    d = copy_project(tmp_path / "fresh")
    overlay = write_overlay(d, "w", {"scenarios": {"base": {"energy_weights": [0.0, 1.0e-9, 1.0e-8, 1.0e-7]}}})
    jobs = plan(d, (TEST_CONFIG, overlay))
    assert segment_jobs(jobs, "plan_path") == {(s, None) for s in SEGMENTS}
    for rule in ("tune_velocity", "solve_ocp"):
        assert segment_jobs(jobs, rule) == {(s, c) for s in SEGMENTS for c in ("0", "1e-09", "1e-08", "1e-07")}


def test_second_run_does_nothing(done):
    assert plan(done) == set()


def test_changing_one_weight_reruns_only_that_weight(clone):
    overlay = write_overlay(clone, "w", {"scenarios": {"base": {"energy_weights": [0.0, 2.0e-8]}}})
    assert_only_weight_reran(plan(clone, (TEST_CONFIG, overlay)), "2e-08")


def test_adding_one_weight_reruns_only_that_weight(clone):
    overlay = write_overlay(clone, "w", {"scenarios": {"base": {"energy_weights": [0.0, 1.0e-8, 1.0e-7]}}})
    assert_only_weight_reran(plan(clone, (TEST_CONFIG, overlay)), "1e-07")


def test_editing_one_weld_reruns_its_two_segments(clone):
    p = clone / "stations" / "tiny" / "station.yaml"
    st = yaml.safe_load(p.read_text())
    st["welds"][1]["tcp"]["xyz"][0] += 0.02  # weld "right": the end of seg01 and the start of seg02
    p.write_text(yaml.safe_dump(st, sort_keys=False))
    jobs = plan(clone)
    assert segment_jobs(jobs, "plan_path") == {("seg01", None), ("seg02", None)}
    for rule in ("tune_velocity", "solve_ocp"):
        assert segment_jobs(jobs, rule) == {(s, c) for s in ("seg01", "seg02") for c in WEIGHTS}, rule
    assert {"collect_plans", "collect_tuning", "collect_ocp", "report_station"} <= {j.rule for j in aggregates(jobs)}
    assert all(j.segment is None for j in aggregates(jobs))


SWEEP = {"N": 6, "clearance_m": 0.012, "energy_weights": [2.0e-8], "planner": {"seed": 3}}


def test_a_new_scenario_runs_only_its_own_jobs_in_its_own_folder(clone):
    overlay = write_overlay(clone, "s", {"scenarios": {"sweep": SWEEP}, "run_scenarios": ["base", "sweep"]})
    jobs = plan(clone, (TEST_CONFIG, overlay))
    # nothing of base reruns; only summaries over all stations and scenarios (no station) may
    assert {j.scenario for j in jobs if j.station} == {"sweep"}
    assert all(j.segment is None for j in jobs if not j.station)
    c = counts(jobs)
    assert (c["plan_path"], c["tune_velocity"], c["solve_ocp"]) == (3, 3, 3)
    assert {j.ce for j in jobs if j.rule in PER_SEGMENT[1:]} == {"2e-08"}


def test_scenarios_settings_reach_their_jobs_and_runs_are_reproducible(done, tmp_path):
    """From scratch, base and a scenario: base equals the first run's tables; the scenario's own
    settings (N, d_c, energy weights, planner seed) show in its outputs, in its own folder.
    (Up to the three collected tables, which hold every number of the segment jobs: no figures.)"""
    d = copy_project(tmp_path / "again")
    overlay = write_overlay(d, "s", {"scenarios": {"sweep": SWEEP}, "run_scenarios": ["base", "sweep"]})
    targets = [f"results/tiny/{sc}/{t}.parquet" for sc in ("base", "sweep")
               for t in ("plan_summary", "tuning_summary", "ocp_summary")]
    ran = plan(d, (TEST_CONFIG, overlay), execute=True, targets=targets)
    assert Job("solve_ocp", "tiny", "sweep", "seg01", "2e-08") in ran
    n = assert_same_tables(done / "results" / "tiny" / "base", d / "results" / "tiny" / "base", subset=True)
    assert n == 3 * 2 + 6 * 2 + 6 * 3 + 3  # paths and stats, tuned, optimised (+ iterations), summaries

    res = d / "results" / "tiny" / "sweep"
    assert sorted(p.name for p in (res / "solve_ocp" / "seg00").glob("*.parquet")) == \
        ["ce2e-08.parquet", "ce2e-08_iterations.parquet", "ce2e-08_summary.parquet"]
    meta = read_meta(res / "plan_path" / "seg01.parquet")
    assert meta["params"]["clearance_m"] == 0.012 and meta["params"]["planner"]["seed"] == 3
    for rule in ("tune_velocity", "solve_ocp"):
        assert read_meta(res / rule / "seg01" / "ce2e-08.parquet")["N"] == 6
    stats = pd.read_parquet(res / "plan_summary.parquet")
    assert (stats["clearance_required_m"] == 0.012).all()
    ocp = pd.read_parquet(res / "ocp_summary.parquet")
    assert list(ocp["c_e"]) == [2.0e-8] * 3


def test_solver_jobs_run_single_threaded(done):
    """Every job logs the BLAS/OpenMP thread counts it was started with: 1, its rule's threads."""
    logs = sorted(f for rule in PER_SEGMENT for f in (done / "results" / "tiny" / "base" / "logs" / rule).glob("*.log"))
    assert len(logs) == 3 + 2 * 6
    for f in logs:
        assert "threads: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1" in f.read_text(), f


def test_no_job_solves_a_station(done):
    """The Snakemake process checked the station at parse time and cached it; prepare_station took the
    record from the cache, and every job that needs the robot built it from the prepared file."""
    logs = done / "results" / "tiny" / "base" / "logs"
    assert "prepared record" in (logs / "prepare_station.log").read_text()
    assert "from the cache" in (logs / "prepare_station.log").read_text()
    users = sorted(f for rule in PER_SEGMENT for f in (logs / rule).glob("*.log"))
    users += sorted(logs.glob("plot_segments_*.log")) + sorted(logs.glob("plot_tcp_*.log"))
    users += sorted(logs.glob("export_trajectory_*.log")) + sorted(logs.glob("track_trajectory_*.log"))
    assert len(users) == 3 + 6 + 6 + 2 * 4
    for f in users:
        assert "(no inverse kinematics)" in f.read_text(), f
