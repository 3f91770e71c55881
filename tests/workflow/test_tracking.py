"""Results that are never stale (issue 25): every class of input edit, one run, the same tables as a clean run.

Each test edits one kind of input of the smallest station (tiny_edit: two joints from a URDF of its own,
its motor data, a mesh post, one weld), runs Snakemake once on a copy of a finished run, and asserts that

* the run brought the station's tables up to date (a dry run afterwards has nothing to do),
* every table equals that of a clean run of the edited project in another folder (timings apart),
* the segment jobs the edit does not affect did not rerun (and those it does, did).

The edited run and its clean reference make the station's tables and page (TABLES: report_station reads every
plan, timing, optimisation and approach move of the station, page_station every robot program), not the figures,
exports, playback and tracking that the default target adds: no comparison reads those (they are not tables, or
the clean run never made them), and they were most of the jobs. The finished run the edits start from (baseline) is the
default target's, so that test_nothing_is_listed_as_changed_after_a_run covers every rule; the mesh edit,
which reruns every rule (the playback reads the mesh too), runs the default target, so that one test still
checks that a run of every rule leaves nothing to do.
"""

import subprocess
import sys

import pytest
import yaml

from runs import assert_same_tables, clone_run, copy_project, plan, write_overlay
from ecomotion.jobs.layout import PATHS

pytestmark = pytest.mark.slow

CONFIG = "config/tracking_test/config.yaml"
STATION = "stations/tiny_edit/station.yaml"
WC = {"station": "tiny_edit", "scenario": "base"}
#: what the edited and the clean runs make: every table of the station (its figures and exports need the same
#: jobs and more)
TABLES = [PATHS["report_station"]["station"].format(**WC), PATHS["report_station"]["segments"].format(**WC),
          PATHS["approach_moves"]["table"].format(**WC), PATHS["page_station"]["html"].format(**WC)]


def n_tables(weights: int) -> int:
    """The Parquet tables TABLES make: 2 plans and their statistics, 3 collections, the approach moves and
    their trajectories, the station's segments, station and Pareto tables; per energy weight 2 tuned motions
    and their summaries, 2 optimised ones with iterations and summaries, the robot program."""
    return 2 * 2 + 3 + 2 + 3 + weights * (2 * 2 + 2 * 3 + 1)


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    d = copy_project(tmp_path_factory.mktemp("edit_base"), stations=("tiny_edit",))
    plan(d, (CONFIG,), execute=True)
    return d


def station_edit(change):
    def edit(project):
        f = project / STATION
        d = yaml.safe_load(f.read_text())
        change(d)
        f.write_text(yaml.safe_dump(d, sort_keys=False))
    return edit


def rerun(baseline, tmp_path, edit, overlay: dict | None = None, everything: bool = False, weights: int = 1) -> set:
    """The edit applied to a copy of the finished run, whose TABLES (with everything: the default target)
    are made once (the jobs that ran), and checked against a clean run of the edited project that makes
    TABLES (at that many energy weights)."""
    runs = {}
    for name, start in (("incremental", lambda p: clone_run(baseline, p)),
                        ("clean", lambda p: copy_project(p, stations=("tiny_edit",)))):
        p = start(tmp_path / name)
        edit(p)
        configs = (CONFIG,) + ((write_overlay(p, "edit", overlay),) if overlay else ())
        targets = () if everything and name == "incremental" else TABLES
        runs[name] = (p, configs, targets, plan(p, configs, execute=True, targets=targets))
    inc, configs, targets, jobs = runs["incremental"]
    assert plan(inc, configs, targets=targets) == set(), "a second run would still have something to do"
    # subset: the incremental folder also holds the baseline's figures, exports and tracking tables
    assert assert_same_tables(inc / "results", runs["clean"][0] / "results", subset=True) == n_tables(weights)
    return jobs


def segment_jobs(jobs, rule):
    return {(j.segment, j.ce) for j in jobs if j.rule == rule and j.scenario == "base"}


ALL_PLANS = {("seg00", None), ("seg01", None)}
ALL_TIMED = {("seg00", "0"), ("seg01", "0")}


def assert_reran(jobs, plans, timed, moves: bool):
    assert segment_jobs(jobs, "plan_path") == plans
    assert segment_jobs(jobs, "tune_velocity") == timed and segment_jobs(jobs, "solve_ocp") == timed
    assert ("approach_moves" in {j.rule for j in jobs}) == moves
    assert "report_station" in {j.rule for j in jobs}


def test_nothing_is_listed_as_changed_after_a_run(baseline):
    """After a run, Snakemake lists no output whose params, input set or code changed."""
    for what in ("params", "input", "code"):
        r = subprocess.run([sys.executable, "-m", "snakemake", "--list-changes", what, "--configfile", CONFIG],
                           cwd=baseline, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr[-2000:]
        listed = [ln for ln in r.stdout.splitlines() if ln.startswith("results/")]
        assert listed == [], (what, listed)


def test_process_times_station_wide_and_per_weld(baseline, tmp_path):
    def change(d):
        d["settings"]["process"] = {"weld_time_s": 0.7}
        d["welds"][0]["process_time_s"] = 1.1
    jobs = rerun(baseline, tmp_path, station_edit(change))
    assert_reran(jobs, set(), set(), moves=False)


def test_fixed_time_and_takt(baseline, tmp_path):
    jobs = rerun(baseline, tmp_path, station_edit(
        lambda d: d["settings"].__setitem__("process", {"fixed_time_s": 4.0, "takt_s": 9.0})))
    assert_reran(jobs, set(), set(), moves=False)


def test_a_fixture_pose(baseline, tmp_path):
    jobs = rerun(baseline, tmp_path, station_edit(lambda d: d["environment"][0]["xyz"].__setitem__(0, 2.13)))
    assert_reran(jobs, ALL_PLANS, ALL_TIMED, moves=True)


def test_the_tool_mass(baseline, tmp_path):
    """The tool's mass changes the dynamics, not the geometry: no segment is planned again."""
    jobs = rerun(baseline, tmp_path, station_edit(lambda d: d["tool"].__setitem__("mass_kg", 31.0)))
    assert_reran(jobs, set(), ALL_TIMED, moves=True)


def test_the_clearance_in_a_scenario(baseline, tmp_path):
    jobs = rerun(baseline, tmp_path, lambda p: None, {"scenarios": {"base": {"clearance_m": 0.012}}})
    assert_reran(jobs, ALL_PLANS, ALL_TIMED, moves=True)


def test_an_energy_weight_added(baseline, tmp_path):
    """Only the new weight's jobs run; the existing weight's and the plans are kept."""
    jobs = rerun(baseline, tmp_path, lambda p: None, {"scenarios": {"base": {"energy_weights": [0.0, 1.0e-8]}}},
                 weights=2)
    assert_reran(jobs, set(), {("seg00", "1e-08"), ("seg01", "1e-08")}, moves=False)


def test_a_drive_parameter(baseline, tmp_path):
    jobs = rerun(baseline, tmp_path, station_edit(
        lambda d: d["robot"]["motors"]["coulomb_friction_nm"].__setitem__(1, 240)))
    assert_reran(jobs, set(), ALL_TIMED, moves=True)


def test_a_joint_limit_in_the_urdf(baseline, tmp_path):
    """A velocity limit in the URDF changes the timing, not the geometry planning sees."""
    def edit(p):
        f = p / "stations" / "tiny_edit" / "irb6640.urdf"
        text = f.read_text()
        old = 'upper="1.4835298641951802" velocity="1.5707963267948966"'
        assert old in text
        f.write_text(text.replace(old, 'upper="1.4835298641951802" velocity="1.4"'))
    jobs = rerun(baseline, tmp_path, edit)
    assert_reran(jobs, set(), ALL_TIMED, moves=True)


def test_a_mesh_files_content(baseline, tmp_path):
    """The post's mesh grows by 5 cm (same file name): the cell changed, everything is planned again."""
    def edit(p):
        f = p / "stations" / "tiny_edit" / "post.stl"
        f.write_text(f.read_text().replace("0.400000", "0.450000"))
    jobs = rerun(baseline, tmp_path, edit, everything=True)
    assert_reran(jobs, ALL_PLANS, ALL_TIMED, moves=True)
    assert {"playback_station", "plot_cspace", "track_trajectory"} <= {j.rule for j in jobs}
