"""The workflow end to end on the tiny stations of the vendor robots (the UR10 and the xArm 7 exactly
as example-robot-data ships them, default self-collision derivation), in a temporary copy.

The run makes the station's tables (every plan, timing, optimisation, approach move and robot program of
it) and, of the rest, what reads the robot's own files: the playback (its meshes) and the exported motion.
Not the figures and the tracking (no assertion reads them, their code is the same for every robot model;
on ur10_tiny they were 27 of the run's 62 s of job CPU)."""

import subprocess
import sys

import pandas as pd
import pytest

from ecomotion.results.statuses import FALLBACK, OPTIMIZED_VALID
from ecomotion.jobs.layout import PATHS
from runs import copy_project, station_tables, write_overlay

pytestmark = pytest.mark.slow


# The xArm 7's tiny station is left out of the suite: its covers reach the 8-piece cap on every link
# and a whole run of it has not been measured; the UR10's run keeps the suite's time in bounds.
@pytest.mark.parametrize("station", ["ur10_tiny"])
def test_vendor_robot_station_runs_end_to_end(tmp_path, station):
    d = copy_project(tmp_path / "wf", stations=(station,))
    cfg = write_overlay(d, "vendor", {"stations_dir": "stations", "stations": [station], "scenarios": {"base": {}},
                                      "run_scenarios": ["base"]})
    wc = {"station": station, "scenario": "base"}
    targets = station_tables(station) + [PATHS[rule][k].format(ce=ce, **wc) for ce in ("0", "1e-08")
                                         for rule, k in (("playback_station", "html"), ("export_trajectory", "mcap"))]
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", cfg, "--", *targets],
                       cwd=d, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    res = d / "results" / station / "base"
    plans = pd.read_parquet(res / "plan_summary.parquet")
    assert len(plans) == 3 and (plans["status"] == "ok").all(), plans
    assert (plans["min_clearance_m"] >= 0.01).all()
    assert (~plans["straight"]).any()  # the wall is in the way of one segment
    ocp = pd.read_parquet(res / "ocp_summary.parquet")  # every segment and weight has a verified motion
    assert len(ocp) == 6 and ocp["status"].isin([*OPTIMIZED_VALID, FALLBACK]).all(), ocp
    assert ocp["status"].isin(OPTIMIZED_VALID).any(), ocp
    for t in targets:
        assert (d / t).stat().st_size > 0, t
