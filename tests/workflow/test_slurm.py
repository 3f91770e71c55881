"""The tiny station and the weld-sequencing station through a real SLURM (snakemake-executor-plugin-slurm):
the same tables as a local run.

Needs a SLURM whose node is idle: .ci/slurm_up.sh starts one on this machine (single node,
localhost, no accounting) and .ci/run calls it before the tests. Without one the test is
skipped, except in CI (the variable CI set), where it fails. The SLURM run happens in a temporary
copy of the project below /tmp, which the SLURM jobs see (the node is this machine); the local runs
are the session's (tiny_run, sequence_run: tests/workflow/conftest.py).
The commands are docs/clusters.md's ("Running on a cluster").

One `snakemake --profile profiles/slurm` makes both stations' targets: the tiny station's tables (its
report_station, with the Pareto plot that the profile groups with it) and tiny_sequence's weld order (its
pair sweep). The plugin polls 2 s after a submission and 10 s longer after every check in which no job
finished, so every level of the job graph costs at least ~12 s: one invocation runs the two graphs side by
side, and the figures, exports, playback and tracking of the default target (three more levels, the
heaviest jobs) are left out; they are SLURM jobs like any other.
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

from ecomotion.jobs.layout import PATHS
from runs import assert_same_tables, copy_project, write_overlay

# one worker of `make test` runs both (pytest-xdist): the test node has 2 CPUs, and the two runs share it badly
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("slurm")]

SNAKEMAKE = [sys.executable, "-m", "snakemake"]  # the venv's interpreter; the plugin reuses it in the jobs
# --slurm-init-seconds-before-status-checks: poll every few seconds instead of the default 40 s,
# since the tiny station's jobs take seconds.
PROFILE = ["--executor", "slurm", "--profile", "profiles/slurm", "--slurm-init-seconds-before-status-checks", "2"]
TINY = {"station": "tiny", "scenario": "base"}
SEQ = {"station": "tiny_sequence", "scenario": "base"}
#: the tiny station's tables (report_station makes all four of its outputs) and its Pareto plot (one SLURM job
#: with them: the profile's group station_tables), its station page (the robot programs' replays);
#: tiny_sequence's weld order
TARGETS = [PATHS["report_station"]["comparison"].format(**TINY), PATHS["plot_pareto"]["png"].format(**TINY),
           PATHS["page_station"]["html"].format(**TINY), PATHS["order_welds"]["order"].format(**SEQ)]
#: the SLURM jobs of TARGETS, by rule (a group by its name and rules): the tiny station's 3 segments at 2
#: weights, its approach moves, 3 collections and 2 robot programs, its tables with the Pareto plot, its
#: page (23); 4 x 3 ordered weld pairs (home included) and the order of tiny_sequence (13)
JOBS = {"approach_moves": 1, "plan_path": 3, "collect_plans": 1, "tune_velocity": 6, "collect_tuning": 1,
        "solve_ocp": 6, "collect_ocp": 1, "export_program": 2, "page_station": 1,
        "group_station_tables_plot_pareto_report_station": 1, "sweep_pair": 12, "order_welds": 1}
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


@pytest.fixture(scope="module")
def remote(slurm, tmp_path_factory):
    """A project copy with both stations in which TARGETS were made through the SLURM profile; the SLURM job ids
    of the run by rule (from the plugin's log file paths, .snakemake/slurm_logs/rule_<rule>/.../<id>.log)."""
    d = copy_project(tmp_path_factory.mktemp("slurm"), stations=("tiny", "tiny_sequence"))
    cfg = write_overlay(d, "slurm_test", {"stations_dir": "stations", "stations": ["tiny", "tiny_sequence"],
                                          "scenarios": {"base": {}}, "run_scenarios": ["base"]})
    out, seconds = run(d, PROFILE + ["--configfile", cfg, "--", *TARGETS], timeout=900)
    ids: dict[str, list[str]] = {}
    for jobid, rule in re.findall(r"submitted with SLURM jobid (\d+) \(log: \S*/slurm_logs/(?:rule_)?([^/]+)/", out):
        ids.setdefault(rule, []).append(jobid)
    print(f"SLURM run: {sum(map(len, ids.values()))} jobs in {seconds:.0f} s")
    return d, ids, out


def test_every_job_is_a_slurm_job_that_completed(remote):
    d, ids, out = remote
    assert {rule: len(v) for rule, v in ids.items()} == JOBS, out[-3000:]
    every = [i for v in ids.values() for i in v]
    r = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%i %T", "-j", ",".join(every)],
                       capture_output=True, text=True, timeout=30, env=ENV)
    states = dict(line.split() for line in r.stdout.splitlines())
    assert set(states) == set(every) and set(states.values()) == {"COMPLETED"}, r.stdout + r.stderr
    assert (d / PATHS["plot_pareto"]["png"].format(**TINY)).stat().st_size > 0  # the group's second job ran


def test_slurm_run_gives_the_local_tables(remote, tiny_run):
    d, _, _ = remote
    local = tiny_run  # the session's local run of the tiny station (conftest.py), every target
    res = "results/tiny/base"
    n = assert_same_tables(local / res, d / res, subset=True)  # the local run has its exports and tracking too
    assert n == 3 * 2 + 2 * 6 + 3 * 6 + 3 + 2 + 2 + 3  # plans, tuned, optimised, summaries, moves, programs, reports
    for name in ("plan_summary", "tuning_summary", "ocp_summary"):
        assert (d / res / f"{name}.parquet").exists()
    # the jobs ran single-threaded there too
    logs = sorted(f for rule in ("plan_path", "tune_velocity", "solve_ocp") for f in (d / res / "logs" / rule).glob("*.log"))
    assert len(logs) == 3 + 6 + 6
    for f in logs:
        assert "threads: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1" in f.read_text(), f


def test_slurm_runs_the_pair_sweep_and_the_order(remote, sequence_run):
    """sequence.order optimise through the SLURM profile: every pair is its own SLURM job (counted above), and
    the pairs' costs and the order are those of the local run."""
    d, _, _ = remote
    local = sequence_run  # the session's local run of tiny_sequence (conftest.py)
    res = "results/tiny_sequence/base/sequence"
    a, b = (pd.read_parquet(p / res / "pairs.parquet") for p in (local, d))
    keep = ["origin", "target", "status", "travel_time_s", "energy_nm2s", "cost_s", "length_rad"]
    pd.testing.assert_frame_equal(a[keep], b[keep])
    la, lb = (json.loads((p / res / "order.json").read_text()) for p in (local, d))
    assert la["order"] == lb["order"] and la["cost_s"] == lb["cost_s"]
