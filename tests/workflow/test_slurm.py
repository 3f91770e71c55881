"""The tiny station through a real SLURM (snakemake-executor-plugin-slurm): same tables as a local run.

Needs a SLURM whose node is idle: .ci/slurm_up.sh starts one on this machine (single node,
localhost, no accounting) and .ci/run calls it before the tests. Without one the test is
skipped, except in CI (the variable CI set), where it fails. Both runs happen in temporary
copies of the project below /tmp, which the SLURM jobs see (the node is this machine).
The commands are docs/clusters.md's ("Running on a cluster").
"""

import json
import os
import re
import shutil
import subprocess
import sys
import time

import pandas as pd
import pytest

from runs import SEQUENCE_CONFIG, TEST_CONFIG, assert_same_tables, copy_project

# one worker of `make test` runs both (pytest-xdist): the test node has 2 CPUs, and the two runs share it badly
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("slurm")]

SNAKEMAKE = [sys.executable, "-m", "snakemake"]  # the venv's interpreter; the plugin reuses it in the jobs
# --slurm-init-seconds-before-status-checks: poll every few seconds instead of the default 40 s,
# since the tiny station's jobs take seconds.
PROFILE = ["--executor", "slurm", "--profile", "profiles/slurm", "--slurm-init-seconds-before-status-checks", "2"]
SLURM = PROFILE + ["--configfile", TEST_CONFIG]
#: the environment of the session without the SLURM_CONF=/dev/null that tests/conftest.py sets for local runs
ENV = {k: v for k, v in os.environ.items()
       if not (k == "SLURM_CONF" and os.environ.get("ECOMOTION_TEST_SLURM_CONF_UNSET"))}


def slurm_unavailable() -> str | None:
    """Why SLURM cannot run the test here, or None."""
    if shutil.which("sinfo") is None or shutil.which("sbatch") is None:
        return "SLURM is not installed (no sinfo/sbatch); run .ci/slurm_up.sh"
    try:
        r = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"], capture_output=True, text=True, timeout=30,
                           env=ENV)
    except subprocess.TimeoutExpired:
        return "sinfo did not answer within 30 s (is slurmctld running? .ci/slurm_up.sh)"
    if r.returncode != 0:
        return f"sinfo failed: {r.stderr.strip()} (.ci/slurm_up.sh starts the daemons)"
    states = r.stdout.split()
    if not any(s.rstrip("*") in ("idle", "mix") for s in states):
        return f"no idle SLURM node (states: {states or 'none'})"
    return None


@pytest.fixture(scope="module")
def slurm():
    why = slurm_unavailable()
    if why:
        if os.environ.get("CI"):
            pytest.fail(f"CI needs a running SLURM (.ci/slurm_up.sh): {why}")
        pytest.skip(why)


def run(cwd, args, timeout):
    t = time.monotonic()
    try:
        r = subprocess.run(SNAKEMAKE + args, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=ENV)
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"timed out after {timeout} s: snakemake {' '.join(args)}\n{e.stdout}\n{e.stderr}") from None
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-5000:]
    return out, time.monotonic() - t


def test_slurm_run_gives_the_local_tables(slurm, tiny_run, tmp_path):
    local = tiny_run  # the session's local run of the tiny station (conftest.py)

    remote = copy_project(tmp_path / "slurm")
    out, seconds = run(remote, SLURM, timeout=900)
    ids = re.findall(r"submitted with SLURM jobid (\d+)", out)
    # the profile's one group, the station's report and Pareto plot (1); every other job alone:
    # prepare_station, approach_moves, 3 plans, 6 tunings, 6 optimisations, 3 collections, per weight
    # plot_segments, plot_tcp, export_trajectory, playback_station, export_program and track_trajectory (12),
    # report_tracking, summarize_stations, review_run. 36 SLURM jobs for 37.
    assert len(ids) == 36, out[-3000:]
    r = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%i %T", "-j", ",".join(ids)],
                       capture_output=True, text=True, timeout=30, env=ENV)
    states = dict(line.split() for line in r.stdout.splitlines())
    assert set(states) == set(ids) and set(states.values()) == {"COMPLETED"}, r.stdout + r.stderr

    res = "results/tiny/base"
    n = assert_same_tables(local / res, remote / res)
    assert n >= 3 * 2 + 2 * 6 + 3 * 6 + 3  # plans, tuned, optimised, summaries, and the reports
    for name in ("plan_summary", "tuning_summary", "ocp_summary"):
        assert (remote / res / f"{name}.parquet").exists()
    # the jobs ran single-threaded there too
    logs = sorted(f for rule in ("plan_path", "tune_velocity", "solve_ocp") for f in (remote / res / "logs" / rule).glob("*.log"))
    assert len(logs) == 3 + 6 + 6
    for f in logs:
        assert "threads: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1" in f.read_text(), f
    print(f"SLURM run: {len(ids)} jobs in {seconds:.0f} s")


def test_slurm_runs_the_pair_sweep_and_the_order(slurm, sequence_run, tmp_path):
    """sequence.order optimise through the SLURM profile: every pair is its own SLURM job, and the
    pairs' costs and the order are those of the local run."""
    local = sequence_run  # the session's local run of tiny_sequence (conftest.py)
    remote = copy_project(tmp_path / "slurm", stations=("tiny_sequence",))
    target = "results/tiny_sequence/base/sequence/order.json"
    out, seconds = run(remote, PROFILE + ["--configfile", SEQUENCE_CONFIG, "--", target], timeout=900)
    ids = re.findall(r"submitted with SLURM jobid (\d+)", out)
    assert len(ids) == 12 + 1, out[-3000:]  # 4 x 3 ordered pairs (home included) and the order
    res = "results/tiny_sequence/base/sequence"
    a, b = (pd.read_parquet(d / res / "pairs.parquet") for d in (local, remote))
    keep = ["origin", "target", "status", "travel_time_s", "energy_nm2s", "cost_s", "length_rad"]
    pd.testing.assert_frame_equal(a[keep], b[keep])
    la, lb = (json.loads((d / res / "order.json").read_text()) for d in (local, remote))
    assert la["order"] == lb["order"] and la["cost_s"] == lb["cost_s"]
    print(f"SLURM pair sweep: {len(ids)} jobs in {seconds:.0f} s")
