"""Faults: a bad station stops everything with one line; a killed run resumes and completes."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from runs import copy_project, station_tables

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


CMD = [sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", "config/test/config.yaml"]
#: what the killed run makes: the tiny station's tables, i.e. every job up to its report (the kill comes in its
#: tunings); the figures, exports and tracking after it would only make the run longer
TABLES = ["--", *station_tables("tiny")]


def test_bad_station_gives_one_clear_line_and_no_job(tmp_path):
    d = copy_project(tmp_path)
    p = d / "stations" / "tiny" / "station.yaml"
    p.write_text(p.read_text().replace("clearance_m: 0.01", "clearence_m: 0.01"))
    r = subprocess.run(CMD, cwd=d, capture_output=True, text=True)
    assert r.returncode != 0
    out = r.stdout + r.stderr
    assert "stations/tiny/station.yaml: settings.clearence_m: unknown key 'clearence_m' (did you mean 'clearance_m'?)" in out
    assert "Traceback" not in out
    assert not (d / "results").exists()


def test_killed_run_resumes_and_completes(tmp_path):
    d = copy_project(tmp_path)
    proc = subprocess.Popen(CMD + TABLES, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    res = d / "results" / "tiny" / "base"
    deadline = time.time() + 120
    while time.time() < deadline and not list((res / "tune_velocity").glob("*/*_summary.parquet")):
        time.sleep(0.2)
    import os
    os.killpg(proc.pid, signal.SIGKILL)  # the whole process group: snakemake and its running jobs
    proc.wait()
    assert not (res / "report" / "comparison.txt").exists(), "the run finished before it could be killed"
    # a hard kill leaves Snakemake's lock behind: unlock, then run again
    subprocess.run(CMD + ["--unlock"], cwd=d, capture_output=True, text=True, check=True)
    r = subprocess.run(CMD + ["--rerun-incomplete"] + TABLES, cwd=d, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-4000:]
    seg = pd.read_parquet(res / "report" / "segments.parquet")
    assert len(seg) == 3 * 2 * 2 and (seg["status"] != "failed").all()
    # temporary files of the atomic writes (io.atomic_output names them .<name>.<random>)
    leftovers = [f for f in res.rglob(".*") if f.is_file() and f.name != ".snakemake_timestamp"]
    assert not leftovers
    for f in res.rglob("*.parquet"):
        pd.read_parquet(f)  # every output reads back whole
