"""Benchmark: what a job pays besides its own work, per rule: interpreter, preamble, imports, loading, writing.

For every script of a project tree (``workflow/scripts/<rule>.py``) a fresh process runs what the
job runs besides its work, as Snakemake runs it: a script file that starts with Snakemake's own
preamble (``sys.path``, the pickled ``snakemake`` object of the job unpickled, ``snakemake.logging``
and ``snakemake.iocontainers`` imported), or, for a rule whose shell command runs its script by
``ecomotion.jobs.run`` (``run_script("<rule>")`` in the tree's rule files; marked "(runner)"), that
command with the job's JSON, then the script's own imports, then its ``main`` up to
and including the statement that loads its robot and cell (``load_cell`` with the job's params;
``load_station_part`` with the station's part; the job's log started), and for the segment jobs
(plan_path, tune_velocity, solve_ocp) the writing of outputs of the job's shape (the writers they
call, on a path of 20 vertices, a trajectory of the station's N, 5 iteration records). The params
are the real ones (``ecomotion.jobs.params``) of the station's first segment, from a prepared
cache made in a temporary folder, where the package's bytecode is also written as the Snakemake
process writes it (in a tree that does: ``ecomotion.jobs.bytecode``); the thread variables are
those Snakemake sets (1 thread).

Prints the medians of ``--repeat`` processes: the process's CPU time (user + sys, from
``getrusage``: what a loaded machine inflates least; also its least, "min", which a machine shared with
other runs inflates less than the median) and its wall time; and per phase the CPU time
inside the process (``time.process_time``): the interpreter's start with Snakemake's preamble, the
script's imports, its loading, its writing, and its exit (the rest: the interpreter's shutdown, which
grows with the modules loaded). The first rows are the floor that no script of
ours can go below: the interpreter alone, with the preamble (or the runner), and with the libraries a
segment job needs (numpy, pinocchio, coal, pyarrow; plus its step's solver library).

    python benchmarks/bench_job_overhead.py                      # this tree, stud_welding
    python benchmarks/bench_job_overhead.py --tree /tmp/base     # another checkout (e.g. a git worktree)
    python benchmarks/bench_job_overhead.py --rules plan_path tune_velocity solve_ocp --repeat 9
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import pickle
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THREADS = {k: "1" for k in ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                            "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")}  # as Snakemake sets them (threads: 1)
SEGMENT_RULES = ("plan_path", "tune_velocity", "solve_ocp")

# Run by the tree's own code in the temporary folder: the prepared cache and the params of the jobs.
SETUP = """import json, sys
try:  # the Snakemake process writes the package's bytecode (in a tree that does)
    from ecomotion.jobs.bytecode import write_bytecode
    write_bytecode()
except ImportError:
    pass
from ecomotion.jobs.params import segment_params, station_part, track_params
from ecomotion.station.prepared import prepared_station
p = prepared_station({station!r}, {{}}, "results/.cache")
sg = p.segments()[0]
c_e = float(p.settings["energy_weights"][-1])
out = {{r: segment_params(r, p, sg, c_e) for r in {rules!r}}}
out["station"] = station_part(p)
out["track"] = track_params(p, c_e)
out["N"], out["nq"] = int(p.settings["N"]), len(p.home)
json.dump(out, open("params.json", "w"))
"""

# The outputs of a segment job, written by the functions its script calls (shapes as in a real job).
WRITES = {
    "plan_path": """import numpy as np
from ecomotion.results.columns import PLAN_STATS
from ecomotion.results.io import path_columns, write_columns, write_rows
write_columns(path_columns(np.linspace(0, 1, 20 * NQ).reshape(20, NQ), np.full(20, 0.05)), "out/path.parquet",
              meta={"params": PARAMS, "status": "ok"})
write_rows(PLAN_STATS, [PLAN_STATS.row(segment=0, status="ok", reason="")], "out/stats.parquet")
""",
    "tune_velocity": """import numpy as np
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.results.columns import TUNING_SUMMARY
from ecomotion.results.io import write_rows, write_trajectory
z = np.linspace(0, 1, (N + 1) * NQ).reshape(N + 1, NQ)
write_trajectory(MidpointTrajectory(np.array([0.01]), N, z, z, z[:-1], z[:-1]), "out/trajectory.parquet", "ok", N)
write_rows(TUNING_SUMMARY, [TUNING_SUMMARY.row(segment=0, c_e=0.0, status="ok")], "out/summary.parquet")
""",
    "solve_ocp": """import dataclasses
import numpy as np
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.ocp.trust_region import IterationLog
from ecomotion.results.columns import OCP_SUMMARY
from ecomotion.results.io import write_records, write_rows, write_trajectory
z = np.linspace(0, 1, (N + 1) * NQ).reshape(N + 1, NQ)
write_trajectory(MidpointTrajectory(np.array([0.01]), N, z, z, z[:-1], z[:-1]), "out/trajectory.parquet", "ok", N)
log = [dataclasses.asdict(IterationLog(k, True, 1.0 - k / 10, -0.1, 0.1, 0.01, 0.02, 3, 2, 0.01, 0.02, True,
                                       "Solve_Succeeded", 12, 0.3)) for k in range(5)]
write_records(log, "out/iterations.parquet")
write_rows(OCP_SUMMARY, [OCP_SUMMARY.row(segment=0, c_e=0.0, status="converged")], "out/summary.parquet")
""",
}

FLOOR_LIBS = "import gc, numpy, pinocchio, coal, pyarrow.parquet"
FLOORS = {  # name: code after the preamble (None: not even the preamble); gc.freeze() as a job's start_log does
    "python alone": None,
    "python + preamble": "",
    "+ numpy, pinocchio, coal, pyarrow": FLOOR_LIBS + "; gc.freeze()",
    "  + ompl (planning)": FLOOR_LIBS + ", ompl; gc.freeze()",
    "  + clarabel (tuning)": FLOOR_LIBS + ", clarabel; gc.freeze()",
    "  + casadi (optimisation)": FLOOR_LIBS + ", casadi; gc.freeze()",
}


def preamble(obj, search: list[str], script: Path) -> str:
    """Snakemake's preamble of a Python script (snakemake.script.PythonScript.generate_preamble), one line."""
    return (f"import sys; sys.path.extend({search!r}); import pickle; "
            f"snakemake = pickle.loads({pickle.dumps(obj, protocol=4)!r}); "
            "from snakemake.logging import logger; from snakemake.iocontainers import Snakemake; "
            f"__real_file__ = __file__; __file__ = {str(script)!r};\n")


def snakemake_object(rule: str, params: dict, d: Path):
    """The job's ``snakemake`` object as Snakemake pickles it: inputs, outputs, params, log, resources."""
    from snakemake.iocontainers import InputFiles, Log, OutputFiles, Params, ResourceList, Snakemake, Wildcards

    return Snakemake(InputFiles(fromdict={"path": str(d / "in.parquet")}), OutputFiles(fromdict={"stats": str(d / "out")}),
                     Params(fromdict=params), Wildcards(fromdict={"station": "s", "scenario": "base", "segment": "seg00"}),
                     1, ResourceList(fromdict={"_cores": 1, "_nodes": 1, "mem_mb": 500, "runtime": 10}),
                     Log([str(d / "logs" / f"{rule}.log")]), {"stations": ["s"]}, rule, None, str(d))


def script_imports(tree: ast.Module) -> str:
    """The module-level import statements of a script, as source."""
    return "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))


def loading(tree: ast.Module) -> str:
    """``main``'s statements up to and including the one that loads the robot and cell (none: up to the
    log's start), with its arguments bound to the ``snakemake`` object, as source."""
    main = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"), None)
    if main is None:
        return ""
    body = []
    for stmt in main.body:
        body.append(ast.unparse(stmt))
        if any(isinstance(c, ast.Call) and getattr(c.func, "id", "").startswith("load_") for c in ast.walk(stmt)):
            if not isinstance(stmt, (ast.Assign, ast.Expr)):  # loading in a loop (coordinate_cell): leave it out
                body = [b for b in body if b.startswith("start_log(")]
            break
    else:
        body = [b for b in body if b.startswith("start_log(")]
    bind = "input, output, params, log = snakemake.input, snakemake.output, snakemake.params, snakemake.log[0]\n"
    return bind + "\n".join(body)


def run_rules(tree: Path) -> set[str]:
    """The rules of a tree whose jobs start their script by ``ecomotion.jobs.run`` (``run_script("<rule>")`` in
    a rule file), not by Snakemake's preamble."""
    text = "\n".join(f.read_text() for f in (tree / "workflow" / "rules").glob("*.smk"))
    return set(re.findall(r'run_script\("([a-z_]+)"\)', text))


def runner_argv(script: Path, params: dict, d: Path) -> list[str]:
    """The command of a job run by ``ecomotion.jobs.run`` (its rule's shell command, filled in)."""
    files = {"input": {"files": [str(d / "in.parquet")], "names": {"path": [0, None]}},
             "output": {"files": [str(d / "out")], "names": {"stats": [0, None]}}}
    return ["-m", "ecomotion.jobs.run", str(script), "1", str(d / "logs" / "job.log"), json.dumps(files),
            json.dumps(params)]


def probe(rule: str, script: Path, d: Path, params: dict, setup: dict, search: list[str], runner: bool) -> str:
    tree = ast.parse(script.read_text())
    write = WRITES.get(rule, "")
    if write:
        write = f"N, NQ, PARAMS = {setup['N']}, {setup['nq']}, {next(iter(params.values()))!r}\n" + write
    phases = [("imports_s", script_imports(tree)), ("load_s", loading(tree)), ("write_s", write)]
    src = "" if runner else preamble(snakemake_object(rule, params, d), search, script)
    src += "import time as _t\n_c = {'preamble_s': _t.process_time()}\n"  # the preamble's CPU includes Python's own
    for name, code in phases:
        src += f"{code}\n_c[{name!r}] = _t.process_time() - sum(_c.values())\n"
    src += f"import json as _j\n_j.dump(_c, open({str(d / 'phases.json')!r}, 'w'))\n"
    return src


def run(argv: list[str], cwd: Path, env: dict) -> tuple[float, float]:
    t, c = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run([sys.executable, *argv], cwd=cwd, env=env, capture_output=True, text=True)
    wall, c2 = time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)[:200]}: {r.stderr[-3000:]}")
    return c2.ru_utime + c2.ru_stime - c.ru_utime - c.ru_stime, wall


def measure(argv: list[str], cwd: Path, env: dict, repeat: int, phases: Path | None) -> dict:
    runs = []
    for _ in range(repeat):
        cpu, wall = run(argv, cwd, env)
        x = json.loads(phases.read_text()) if phases else {}
        runs.append({"cpu_s": cpu, "wall_s": wall} | x | ({"exit_s": cpu - sum(x.values())} if x else {}))
    return {k: statistics.median(x[k] for x in runs) for k in runs[0]} | {"cpu_min_s": min(x["cpu_s"] for x in runs)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", type=Path, default=ROOT)
    ap.add_argument("--station", default="stud_welding")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rules", nargs="*", default=None, help="only these scripts (default: all)")
    ap.add_argument("--no-floor", action="store_true", help="leave out the floor rows")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args()
    tree = a.tree.resolve()
    from snakemake.script import get_snakemake_searchpaths

    env = {**os.environ, **THREADS, "PYTHONPATH": str(tree / "workflow")}
    rules = a.rules or sorted(p.stem for p in (tree / "workflow" / "scripts").glob("*.py") if not p.stem.startswith("_"))
    out = {}
    with tempfile.TemporaryDirectory() as td:
        d = Path(td)
        (d / "out").mkdir()
        code = SETUP.format(station=str(tree / "stations" / a.station), rules=SEGMENT_RULES)
        subprocess.run([sys.executable, "-c", code], cwd=d, env=env, check=True)
        setup = json.loads((d / "params.json").read_text())
        search = get_snakemake_searchpaths() + [str(tree / "workflow" / "scripts")]
        runners = run_rules(tree)
        if not a.no_floor:
            for name, code in FLOORS.items():
                f = d / "floor.py"
                f.write_text("pass\n" if code is None else preamble(snakemake_object("floor", {}, d), search, f) + code)
                out[name] = measure([str(f)], d, env, a.repeat, None)
                if code is not None and runners:  # the same started by ecomotion.jobs.run
                    f.write_text(code + "\n")
                    out[name.replace("preamble", "runner") if not code else name + " (runner)"] = \
                        measure(runner_argv(f, {}, d), d, env, a.repeat, None)
        for rule in rules:
            script = tree / "workflow" / "scripts" / f"{rule}.py"
            part = setup["station"]
            params = setup[rule] if rule in SEGMENT_RULES else \
                {"station": part, "moves": part, "pair": setup["tune_velocity"]["timing"],
                 "point": setup["tune_velocity"]["timing"],  # a takt point's job loads its cell as tuning does
                 "track": setup["track"]}
            f = d / f"tmpbench.{rule}.py"  # Snakemake names its copy .snakemake/scripts/tmpXXXX.<rule>.py
            f.write_text(probe(rule, script, d, params, setup, search, rule in runners))
            argv = runner_argv(f, params, d) if rule in runners else [str(f)]
            out[rule + (" (runner)" if rule in runners else "")] = measure(argv, d, env, a.repeat, d / "phases.json")
    print(f"tree {tree}, station {a.station}, medians of {a.repeat} fresh processes; CPU [s] (user + sys) unless "
          f"marked wall; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    print(f"{'script':44s} {'cpu':>6s} {'(min)':>6s} {'wall':>6s} {'preamble':>9s} {'imports':>8s} {'loading':>8s} "
          f"{'writing':>8s} {'exit':>8s}")
    for r, m in out.items():
        cells = [f"{m[k]:8.3f}" if k in m else f"{'-':>8s}" for k in ("imports_s", "load_s", "write_s", "exit_s")]
        pre = f"{m['preamble_s']:9.3f}" if "preamble_s" in m else f"{'-':>9s}"
        print(f"{r:44s} {m['cpu_s']:6.3f} {m['cpu_min_s']:6.3f} {m['wall_s']:6.2f} {pre} {' '.join(cells)}")
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
