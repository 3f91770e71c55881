"""The workflow end to end on the tiny station, in a temporary copy of the project."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from runs import copy_project
import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
pytestmark = pytest.mark.slow


def smk(cwd, *args, check=True):
    r = subprocess.run(SNAKEMAKE + ["--configfile", "config/test/config.yaml", *args], cwd=cwd,
                       capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(r.stdout[-3000:] + r.stderr[-3000:])
    return r


def jobs_planned(cwd) -> dict[str, int]:
    """Rule -> job count of a dry run."""
    out = smk(cwd, "-n", "--quiet", "rules").stdout
    counts = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in ("total", "job"):
            counts[parts[0]] = int(parts[1])
    return counts


@pytest.fixture(scope="module")
def project(tiny_copy):
    return tiny_copy  # the session's run of the tiny station (conftest.py), this module's copy


def test_outputs_are_there_and_valid(project):
    res = project / "results" / "tiny" / "base"
    summary = pd.read_parquet(res / "plan_summary.parquet")
    assert list(summary["segment"]) == [0, 1, 2]
    assert (summary["status"] == "ok").all()
    assert (summary["min_clearance_m"] >= 0.01).all()
    assert summary.loc[1, "vertices"] >= 3  # the wall is in the way
    from ecomotion.geometry.certificate import dense_min_clearance
    from ecomotion.results.io import path_vertices
    from ecomotion.station.check import load_station
    from ecomotion.station.station import segments

    st = load_station(project / "stations" / "tiny")
    cm = st.collision_model()
    for k in range(3):
        v = path_vertices(pd.read_parquet(res / "plan_path" / f"seg{k:02d}.parquet"))
        assert np.allclose(v[0], segments(st)[k].q_start)  # home, then the welds' depart points
        dense, _ = dense_min_clearance(cm, v, 1e-3)
        assert dense >= 0.01


def test_second_run_does_nothing(project):
    assert jobs_planned(project) == {}


def test_editing_one_weld_reruns_only_its_two_segments(project, tmp_path):
    d = copy_project(tmp_path)
    shutil.copytree(project / "results", d / "results")
    shutil.copytree(project / ".snakemake", d / ".snakemake")
    p = d / "stations" / "tiny" / "station.yaml"
    st = yaml.safe_load(p.read_text())
    st["welds"][0]["tcp"]["xyz"][0] += 0.02  # "left" touches seg00 and seg01 (and seeds the IK of "right")
    p.write_text(yaml.safe_dump(st))
    counts = jobs_planned(d)
    assert counts.get("plan_path") == 2


def test_lint(project):
    r = smk(project, "--lint", check=False)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]


def test_the_rate_limit_timers_do_not_hold_the_processs_exit(project):
    """Once the Snakefile is read, the scheduler's rate-limit timer is a daemon thread (workflow/rules/common.smk,
    _rate_limit_timer_fix), so a run's process exits when its jobs are done instead of waiting up to 5 s for
    the last timer; the timer still wakes the scheduling loop."""
    import threading

    from runs import plan
    from snakemake.scheduling.job_scheduler import JobScheduler

    plan(project)  # a dry run: reads the Snakefile in this process

    class Loop:
        _open_jobs = threading.Semaphore(0)

    before = set(threading.enumerate())
    JobScheduler._schedule_reevalutation(Loop(), 0.05)
    started = set(threading.enumerate()) - before
    assert started and all(t.daemon for t in started)
    assert Loop._open_jobs.acquire(timeout=10)
