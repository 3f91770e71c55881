"""Benchmark: a cold Snakemake run, its wall time, the Snakemake process's own CPU, and each rule's jobs.

Copies a project tree (this one by default, or another checkout with ``--tree``, e.g. an older
commit in a ``git worktree``) to a temporary folder, so nothing is cached, runs it with its own
library on the path, and prints:

* the wall time of the run and of ``snakemake --report`` (``--report``), and the CPU time of
  the Snakemake process alone (``getrusage(RUSAGE_SELF)`` inside it: its threads, not its jobs)
  and of everything (the process and all its jobs);
* per rule: jobs, mean wall time of a job (Snakemake's own record: from the job's start to its
  last output), mean solve time (the planner's, the cone programs' or the optimisation's
  ``*_time_s`` of the job's summary row) and the difference, the per-job overhead;
* how long exactly k jobs ran at once (k = 0 .. cores: the time a core was idle), from the jobs'
  start and end times (``timeline`` in ``--json``).

    python benchmarks/bench_workflow.py                                   # make run's workflow, cold
    python benchmarks/bench_workflow.py --station stud_welding --ce 1e-8  # one station, one weight
    python benchmarks/bench_workflow.py --tree /tmp/base15 --json before.json
    python benchmarks/bench_workflow.py --station stud_welding --ce 1e-8 --like paper  # the paper's model

No assertions; the numbers depend on the machine and its load (say so when quoting them).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
# The Snakemake process, with its own CPU time written at exit (its threads only, not its jobs).
SELF_CPU = """import json, resource, sys, time
t0 = time.perf_counter()
out = sys.argv[1]
try:
    from snakemake.cli import main
    sys.argv = ["snakemake"] + sys.argv[2:]
    main()
finally:
    r = resource.getrusage(resource.RUSAGE_SELF)
    json.dump({"cpu_s": r.ru_utime + r.ru_stime, "wall_s": time.perf_counter() - t0}, open(out, "w"))
"""
SOLVE_COLUMNS = {"plan_path": ("stats", ("planning_time_s", "simplify_time_s")),
                 "tune_velocity": ("summary", ("solve_time_s",)), "solve_ocp": ("summary", ("solve_time_s",))}


def job_walls(project: Path) -> pd.DataFrame:
    """One row per job from Snakemake's metadata: rule, its outputs, wall time [s] (start to last output)."""
    rows = {}
    for f in (project / ".snakemake" / "metadata").iterdir():
        d = json.loads(f.read_text())
        out = base64.b64decode(f.name.replace("@", "/") + "===").decode()
        key = (d["rule"], tuple(d.get("log") or [out]))  # a job's outputs share its log
        r = rows.setdefault(key, {"rule": d["rule"], "start": d["starttime"], "end": d["endtime"], "outputs": []})
        r["start"], r["end"] = min(r["start"], d["starttime"]), max(r["end"], d["endtime"])
        r["outputs"].append(out)
    df = pd.DataFrame(rows.values())
    df["wall_s"] = df["end"] - df["start"]
    return df


def solve_time(project: Path, rule: str, outputs: list[str]) -> float:
    if rule not in SOLVE_COLUMNS:
        return 0.0
    suffix, cols = SOLVE_COLUMNS[rule]
    f = [o for o in outputs if o.endswith(f"_{suffix}.parquet") or o.endswith(f"{suffix}.parquet")]
    if not f:
        return float("nan")
    row = pd.read_parquet(project / f[0]).iloc[0]
    return float(sum(0.0 if pd.isna(row.get(c)) else row[c] for c in cols))


def per_rule(project: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(one row per job: rule, wall, solve, overhead; the means per rule) of a project that has run."""
    jobs = job_walls(project)
    jobs["solve_s"] = [solve_time(project, r, o) for r, o in zip(jobs["rule"], jobs["outputs"])]
    jobs["overhead_s"] = jobs["wall_s"] - jobs["solve_s"]
    per = jobs.groupby("rule").agg(jobs=("wall_s", "size"), wall_s=("wall_s", "mean"), solve_s=("solve_s", "mean"),
                                   overhead_s=("overhead_s", "mean"))
    return jobs, per.reset_index()


def concurrency(timeline: list[dict]) -> list[tuple[int, float]]:
    """(k, seconds of the run during which exactly k jobs ran), from the jobs' start and end times."""
    events = sorted([(j["start_s"], 1) for j in timeline] + [(j["end_s"], -1) for j in timeline])
    spent, k, last = {}, 0, 0.0
    for t, d in events:
        spent[k] = spent.get(k, 0.0) + t - last
        k, last = k + d, t
    return sorted(spent.items())


def run(tree: Path, config: dict | None, cores: int, report: bool, keep: Path | None = None) -> dict:
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        if keep:  # the run's project folder kept for a look afterwards (--keep): the same run, elsewhere
            if keep.exists():
                sys.exit(f"--keep: {keep} exists; give a new folder")
            keep.mkdir(parents=True)
            d = keep.resolve()
        for item in ("Snakefile", "workflow", "config", "stations", "profiles"):
            src = tree / item
            if src.exists():
                (shutil.copytree if src.is_dir() else shutil.copy)(src, d / item)
        args = ["--cores", str(cores), "--quiet"]
        if config:
            (d / "bench.yaml").write_text(yaml.safe_dump(config))
            args += ["--configfile", "bench.yaml"]
        env = {**os.environ, "PYTHONPATH": str(tree / "workflow")}
        (d / "self_cpu.py").write_text(SELF_CPU)
        t0 = time.perf_counter()
        before = os.times()
        r = subprocess.run([sys.executable, "self_cpu.py", "master.json", *args], cwd=d, env=env,
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = os.times()
        if r.returncode != 0:
            print(r.stdout[-3000:], r.stderr[-3000:])
            sys.exit(1)
        master = json.loads((d / "master.json").read_text())
        out = {"tree": str(tree), "wall_s": wall, "master_cpu_s": master["cpu_s"],
               "total_cpu_s": (after.children_user - before.children_user) + (after.children_system - before.children_system)}
        if report:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "snakemake", "--report", "results/report.html",
                            *args[2:]], cwd=d, env=env, capture_output=True, text=True, check=True)
            out["report_wall_s"] = time.perf_counter() - t0
        jobs, per = per_rule(d)
        out["rules"] = per.to_dict("records")
        out["jobs"] = int(len(jobs))
        out["overhead_total_s"] = float(jobs["overhead_s"].sum())
        t0 = float(jobs["start"].min())
        out["timeline"] = [{"rule": r, "start_s": s - t0, "end_s": e - t0}
                           for r, s, e in sorted(zip(jobs["rule"], jobs["start"], jobs["end"]), key=lambda x: x[1])]
        return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", type=Path, default=ROOT, help="project checkout to run (its workflow/ on the path)")
    ap.add_argument("--station", default=None, help="one station (default: the config's, as make run)")
    ap.add_argument("--ce", type=float, nargs="*", default=None, help="energy weights (default: the station's)")
    ap.add_argument("--like", default=None, metavar="SCENARIO",
                    help="the run's settings those of this scenario of the tree's config (e.g. paper)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--report", action="store_true", help="also time snakemake --report, as make run does")
    ap.add_argument("--json", type=Path, default=None, help="write the numbers to this file")
    ap.add_argument("--analyze", type=Path, default=None, help="no run: the per-rule table of a project that ran")
    ap.add_argument("--keep", type=Path, default=None, help="run in this new folder and keep it (for --analyze, profiles)")
    a = ap.parse_args()
    if a.analyze:
        jobs, per = per_rule(a.analyze)
        print(per.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
        print(f"{len(jobs)} jobs, overhead of all jobs together: {jobs['overhead_s'].sum():.1f} s")
        return
    config = None
    if a.station or a.ce or a.like:
        bench = {}
        if a.like:
            scenarios = yaml.safe_load((a.tree / "config" / "config.yaml").read_text()).get("scenarios", {})
            if a.like not in scenarios:
                ap.error(f"--like: {a.tree / 'config' / 'config.yaml'} has no scenario {a.like!r} "
                         f"(it has {', '.join(scenarios)})")
            bench = dict(scenarios[a.like] or {})
        if a.ce:
            bench["energy_weights"] = a.ce
        config = {"stations": [a.station or "stud_welding"], "run_scenarios": ["bench"], "scenarios": {"bench": bench}}
    out = run(a.tree.resolve(), config, a.cores, a.report, a.keep)
    print(f"tree {out['tree']}: {out['jobs']} jobs, --cores {a.cores}")
    print(f"wall of the run (cold): {out['wall_s']:.1f} s" +
          (f", of snakemake --report: {out['report_wall_s']:.1f} s" if "report_wall_s" in out else ""))
    print(f"CPU: Snakemake process {out['master_cpu_s']:.1f} s, everything {out['total_cpu_s']:.1f} s")
    print(f"{'rule':20s} {'jobs':>5s} {'wall':>8s} {'solve':>8s} {'overhead':>9s}  (means per job, s)")
    for r in out["rules"]:
        print(f"{r['rule']:20s} {r['jobs']:5d} {r['wall_s']:8.2f} {r['solve_s']:8.2f} {r['overhead_s']:9.2f}")
    print(f"overhead of all jobs together: {out['overhead_total_s']:.1f} s")
    print("time with k jobs running: " + ", ".join(f"{k}: {t:.1f} s" for k, t in concurrency(out["timeline"])))
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
