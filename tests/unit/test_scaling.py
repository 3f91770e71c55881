"""benchmarks/scaling.py: the job graph from Snakemake's metadata, the sweep and line copies, and the list
schedule's walls against what they must be."""

import base64
import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("scaling", ROOT / "benchmarks" / "scaling.py")
scaling = importlib.util.module_from_spec(spec)
sys.modules["scaling"] = scaling  # dataclasses look their module up there
spec.loader.exec_module(scaling)
Job = scaling.Job


def _graph():
    """plan -> tune@w -> ocp@w per weight -> report (CPU 1, 2, 4, 1 s), two weights."""
    g = {"plan": Job("plan_path", ["p"], set(), [], 1.0, True, None)}
    for w in ("0", "1e-08"):
        g[f"tune{w}"] = Job("tune_velocity", [f"t/ce{w}.parquet"], set(), [], 2.0, True, w, {"plan"})
        g[f"ocp{w}"] = Job("solve_ocp", [f"o/ce{w}.parquet"], set(), [], 4.0, True, w, {f"tune{w}"})
    g["report"] = Job("report_station", ["r"], set(), [], 1.0, True, None, {"ocp0", "ocp1e-08"})
    return g


def test_the_schedule_is_the_critical_path_with_enough_cores_and_the_sum_on_one():
    g = _graph()
    wall, crit = scaling.schedule(g, 8, 0.0)
    assert crit == pytest.approx(1 + 2 + 4 + 1) and wall == pytest.approx(crit)
    assert scaling.schedule(g, 1, 0.0)[0] == pytest.approx(sum(j.cpu_s for j in g.values()))
    assert scaling.schedule(g, 2, 0.0)[0] == pytest.approx(8.0)  # both weights side by side
    # an overhead per job lengthens every level of the chain
    assert scaling.schedule(g, 8, 10.0)[0] == pytest.approx(8.0 + 4 * 10.0)


def test_sweeps_copy_the_weighted_jobs_and_lines_copy_the_station():
    g = _graph()
    s = scaling.sweep(g, 5)
    assert len(s) == 2 + 5 * 2 and len(s["report"].deps) == 5
    assert scaling.schedule(s, 100, 0.0)[0] == pytest.approx(8.0)
    one = scaling.sweep(g, 1)
    assert len(one) == 4 and len(g["report"].deps) == 2  # the graph it came from is left as it was
    line = scaling.line(_graph(), 3)
    assert len(line) == 18 and scaling.schedule(line, 1, 0.0)[0] == pytest.approx(3 * 14.0)
    assert scaling.schedule(line, 2, 0.0)[0] >= 3 * 14.0 / 2


def test_jobs_and_their_dependencies_come_from_the_metadata_and_the_cpu_from_the_logs(tmp_path):
    meta = tmp_path / ".snakemake" / "metadata"
    meta.mkdir(parents=True)
    jobs = {"results/st/base/plan_path/seg00.parquet": ("plan_path", [], "results/st/base/logs/plan.log", 1.5),
            "results/st/base/tune_velocity/seg00/ce0.parquet": (
                "tune_velocity", ["results/st/base/plan_path/seg00.parquet"], "results/st/base/logs/tune.log", 2.5)}
    for out, (rule, inputs, log, cpu) in jobs.items():
        name = base64.b64encode(out.encode()).decode().replace("/", "@")
        (meta / name).write_text(json.dumps({"rule": rule, "input": inputs, "log": [log],
                                             "starttime": 0.0, "endtime": 1.0}))
        (tmp_path / log).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / log).write_text(f"x\nresources: wall 3.00 s, start-up 0.50 s, cpu {cpu:.2f} s, max_rss 9 MB\n")
    g = scaling.station_jobs(scaling.read_jobs(tmp_path), "st")
    tune = g["results/st/base/logs/tune.log"]
    assert tune.deps == {"results/st/base/logs/plan.log"} and tune.weight == "0" and tune.cpu_s == 2.5
    assert scaling.schedule(g, 2, 0.0)[0] == pytest.approx(4.0)
