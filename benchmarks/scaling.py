"""Benchmark: how a run scales, computed from the measured jobs of a finished run.

Reads a project that has run (its ``.snakemake/metadata``: every job's rule, outputs and inputs, so the
job graph; and every job's log, whose last line ``resources: wall .. s, start-up .. s, cpu .. s`` is the
job's measured CPU), keeps one station's jobs, and prints a table for:

* the station as it ran;
* a sweep of M energy weights: the jobs of one weight (those whose outputs name ``ce<weight>``) repeated
  for every further weight, the weight-free jobs (planning, the station's tables) once;
* a line of N such stations (independent job graphs side by side).

For each: the jobs, the CPU-hours (the sum of the jobs' measured CPU), the critical path (the longest chain
of dependent jobs) and the wall time on P cores, from a list schedule of the job graph (longest remaining
path first, each job its CPU time plus a per-job overhead). P = 2 is this laptop-class machine; a SLURM
cluster of n nodes x c cores adds a per-job overhead (queueing, Snakemake's status polling: its SLURM
plugin polls 40 s after the first submission and then every 40 s while jobs finish, 10 s longer each time
none did), ``--slurm-overhead`` seconds, which ``--calibrate`` fits to a measured SLURM run of the same jobs.

    python benchmarks/scaling.py --project /tmp/run --station stud_welding
    python benchmarks/scaling.py --project /tmp/run --station stud_welding --weights 4 16 --lines 1 10 \
        --nodes 1 4 --cores-per-node 32 --slurm-overhead 20
    python benchmarks/scaling.py --project <tiny run> --station tiny --calibrate 438 --calibrate-cores 2

Computed, not measured, except the jobs' CPU: the jobs run as they ran here (a faster or idle machine
changes the CPU), and the schedule ignores Snakemake's own process (about 0.1 s of CPU per job here).
"""

from __future__ import annotations

import argparse
import base64
import heapq
import json
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

RESOURCES = re.compile(r"resources: wall ([\d.]+) s, start-up ([\d.]+) s, cpu ([\d.]+) s")
WEIGHT = re.compile(r"(?:/|_)ce([0-9][0-9e.+-]*?)(?:/|_|\.)")


@dataclass
class Job:
    rule: str
    outputs: list
    inputs: set
    logs: list
    cpu_s: float = float("nan")
    measured: bool = False
    weight: str | None = None
    deps: set = field(default_factory=set)


def read_jobs(project: Path) -> dict[str, Job]:
    """Every job of the project's last run, keyed by its first log (or output): rule, outputs, inputs, CPU."""
    jobs: dict[str, Job] = {}
    for f in (project / ".snakemake" / "metadata").iterdir():
        d = json.loads(f.read_text())
        out = base64.b64decode(f.name.replace("@", "/") + "===").decode()
        key = (d.get("log") or [out])[0]
        j = jobs.setdefault(key, Job(d["rule"], [], set(), list(d.get("log") or [])))
        j.outputs.append(out)
        j.inputs |= set(d.get("input") or [])
    owner = {o: k for k, j in jobs.items() for o in j.outputs}
    for k, j in jobs.items():
        j.deps = {owner[i] for i in j.inputs if i in owner and owner[i] != k}
        for log in j.logs:
            p = project / log
            m = RESOURCES.findall(p.read_text(errors="replace")) if p.exists() else []
            if m:
                j.cpu_s, j.measured = float(m[-1][2]), True
        w = {m for o in j.outputs for m in WEIGHT.findall(o)}
        j.weight = next(iter(w)) if len(w) == 1 else None
    return jobs


def station_jobs(jobs: dict[str, Job], station: str | list[str]) -> dict[str, Job]:
    """The jobs whose outputs all lie in the station's results (results/<station>/ or a cell's parts); with
    several stations, those of any of them (graphs that ran side by side)."""
    prefixes = tuple(f"results/{s}{c}" for s in ([station] if isinstance(station, str) else station) for c in "/.")
    keep = {k: j for k, j in jobs.items() if all(o.startswith(prefixes) for o in j.outputs)}
    for j in keep.values():
        j.deps &= set(keep)
    return keep


def sweep(jobs: dict[str, Job], m: int) -> dict[str, Job]:
    """The graph with M weights: the measured weights' jobs, and copies of them (cycling) up to M."""
    weights = sorted({j.weight for j in jobs.values() if j.weight is not None})
    if m <= len(weights):
        drop = set(weights[m:])
        keep = {k for k, j in jobs.items() if j.weight not in drop}
        return {k: replace(jobs[k], deps=jobs[k].deps & keep) for k in keep}
    out = dict(jobs)
    for extra in range(m - len(weights)):
        w = weights[extra % len(weights)]
        copy = {k: f"{k}#w{extra}" for k, j in jobs.items() if j.weight == w}
        for k, new in copy.items():
            j = jobs[k]
            out[new] = Job(j.rule, j.outputs, j.inputs, j.logs, j.cpu_s, j.measured, f"{w}#{extra}",
                           {copy.get(d, d) for d in j.deps})
        for k, j in jobs.items():  # the weight-free jobs that gather every weight gather the copies too
            if j.weight is None and j.deps & set(copy):
                out[k] = Job(j.rule, j.outputs, j.inputs, j.logs, j.cpu_s, j.measured, None,
                             out[k].deps | {copy[d] for d in j.deps if d in copy})
    return out


def line(jobs: dict[str, Job], n: int) -> dict[str, Job]:
    """N independent copies of the station's graph."""
    return {f"{k}#s{i}": Job(j.rule, j.outputs, j.inputs, j.logs, j.cpu_s, j.measured, j.weight,
                             {f"{d}#s{i}" for d in j.deps})
            for i in range(n) for k, j in jobs.items()}


def _users(jobs: dict[str, Job]) -> dict[str, list]:
    """Job -> the jobs that need its outputs."""
    users: dict[str, list] = {k: [] for k in jobs}
    for k, j in jobs.items():
        for d in j.deps:
            users[d].append(k)
    return users


def _order(jobs: dict[str, Job], users: dict[str, list]) -> list[str]:
    """The jobs in an order in which every job comes after those it needs."""
    indeg = {k: len(j.deps) for k, j in jobs.items()}
    ready, order = [k for k, v in indeg.items() if v == 0], []
    while ready:
        k = ready.pop()
        order.append(k)
        for u in users[k]:
            indeg[u] -= 1
            if indeg[u] == 0:
                ready.append(u)
    if len(order) != len(jobs):
        raise SystemExit("the job graph has a cycle")
    return order


def schedule(jobs: dict[str, Job], cores: int, overhead_s: float) -> tuple[float, float]:
    """(wall, critical path) [s] of a list schedule on ``cores``: each job CPU + overhead, one core each."""
    cost = {k: j.cpu_s + overhead_s for k, j in jobs.items()}
    users = _users(jobs)
    order = _order(jobs, users)
    tail = {}
    for k in reversed(order):  # the longest path from a job's start to the end of the run
        tail[k] = cost[k] + max((tail[u] for u in users[k]), default=0.0)
    left = {k: len(j.deps) for k, j in jobs.items()}
    ready = [(-tail[k], k) for k, v in left.items() if v == 0]
    heapq.heapify(ready)
    running: list = []  # (end, job)
    t, free = 0.0, cores
    while ready or running:
        while ready and free:
            _, k = heapq.heappop(ready)
            heapq.heappush(running, (t + cost[k], k))
            free -= 1
        t, k = heapq.heappop(running)
        free += 1
        for u in users[k]:
            left[u] -= 1
            if left[u] == 0:
                heapq.heappush(ready, (-tail[u], u))
    return t, max(tail.values(), default=0.0)


def _hms(s: float) -> str:
    return f"{s / 3600:.2f} h" if s >= 3600 else f"{s / 60:.1f} min" if s >= 120 else f"{s:.0f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--project", required=True, help="a project folder that has run (with .snakemake/)")
    ap.add_argument("--station", required=True, nargs="+",
                    help="a station (several: their graphs side by side, as one run made them)")
    ap.add_argument("--weights", type=int, nargs="*", default=[], help="sweeps of M weights to compute")
    ap.add_argument("--lines", type=int, nargs="*", default=[], help="lines of N stations to compute")
    ap.add_argument("--local-cores", type=int, default=2)
    ap.add_argument("--nodes", type=int, nargs="*", default=[1, 4, 16])
    ap.add_argument("--cores-per-node", type=int, default=32)
    ap.add_argument("--slurm-overhead", type=float, default=20.0, help="seconds per SLURM job (see --calibrate)")
    ap.add_argument("--calibrate", type=float, default=None,
                    help="a measured SLURM wall [s] of this project's jobs: print the per-job overhead that fits it")
    ap.add_argument("--calibrate-cores", type=int, default=2)
    ap.add_argument("--rules", action="store_true", help="also print the station's CPU per rule")
    a = ap.parse_args()

    jobs = station_jobs(read_jobs(Path(a.project)), a.station)
    if not jobs:
        raise SystemExit(f"{a.project}: no job of results/{'|'.join(a.station)}/ in .snakemake/metadata")
    missing = [j for j in jobs.values() if not j.measured]
    for j in missing:  # a job without a resource line (e.g. a rule without a log): no CPU known, counted as 0
        j.cpu_s = 0.0
    weights = sorted({j.weight for j in jobs.values() if j.weight is not None})
    print(f"{' + '.join(a.station)} in {a.project}: {len(jobs)} jobs, {len(weights)} weights ({', '.join(weights)}); "
          f"{len(missing)} jobs without a measured CPU ({', '.join(sorted({j.rule for j in missing})) or '-'})")
    if a.rules:
        per: dict[str, list] = {}
        for j in jobs.values():
            per.setdefault(j.rule, []).append(j.cpu_s)
        print(f"{'rule':<20} {'jobs':>5} {'CPU s':>8} {'mean s':>7} {'max s':>7}")
        for r, c in sorted(per.items(), key=lambda x: -sum(x[1])):
            print(f"{r:<20} {len(c):>5} {sum(c):8.1f} {sum(c) / len(c):7.2f} {max(c):7.2f}")
    if a.calibrate is not None:
        lo, hi = 0.0, a.calibrate
        for _ in range(60):  # the wall grows with the overhead: bisect
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if schedule(jobs, a.calibrate_cores, mid)[0] < a.calibrate else (lo, mid)
        print(f"a SLURM wall of {a.calibrate:.0f} s on {a.calibrate_cores} cores fits {lo:.1f} s of overhead per job "
              f"(without: {schedule(jobs, a.calibrate_cores, 0.0)[0]:.0f} s)")
    cases = [("the station", jobs)]
    cases += [(f"{m} weights", sweep(jobs, m)) for m in a.weights]
    cases += [(f"a line of {n}", line(jobs, n)) for n in a.lines]
    cols = [f"{a.local_cores} cores"] + [f"{n}x{a.cores_per_node} SLURM" for n in a.nodes]
    print(f"per-job SLURM overhead {a.slurm_overhead:g} s; CPU from the jobs' logs")
    print(f"{'case':<16} {'jobs':>6} {'CPU-h':>7} {'crit. path':>10} " + " ".join(f"{c:>13}" for c in cols))
    for name, g in cases:
        cpu = sum(j.cpu_s for j in g.values())
        walls = [schedule(g, a.local_cores, 0.0)[0]]
        walls += [schedule(g, n * a.cores_per_node, a.slurm_overhead)[0] for n in a.nodes]
        crit = schedule(g, 1, 0.0)[1]
        print(f"{name:<16} {len(g):>6} {cpu / 3600:7.3f} {_hms(crit):>10} " + " ".join(f"{_hms(w):>13}" for w in walls))


if __name__ == "__main__":
    main()
