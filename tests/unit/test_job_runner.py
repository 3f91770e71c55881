"""A script run by ecomotion.jobs.run gets what Snakemake's preamble would have given it, and Snakemake is not
loaded: the segment jobs' shell commands (docs/performance.md, "What a job pays before its work")."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from snakemake.iocontainers import InputFiles, OutputFiles

from ecomotion.jobs import run

ROOT = Path(__file__).resolve().parents[2]


def files(items, **names):
    """Snakemake's input files: a name is at an index, or over a slice (start, end) where it is a list."""
    f = InputFiles(items)
    for k, v in names.items():
        f._set_name(k, *(v if isinstance(v, tuple) else (v,)))
    return f


def test_the_command_names_its_script_and_nothing_of_this_machine():
    c = run.command("plan_path")
    assert run.script_of(c) == ROOT / "workflow" / "scripts" / "plan_path.py"
    assert str(ROOT) not in c and sys.executable not in c  # Snakemake compares this text to decide a rerun
    assert run.script_of(c + " --more") is None and run.script_of("python plan_path.py") is None
    assert run.script_of(None) is None
    with pytest.raises(ValueError, match="no script"):
        run.command("no_such_script")


def test_the_job_object_has_the_files_params_log_and_threads_snakemake_gives():
    inputs = files(["a.parquet", "b.parquet", "c.parquet", "d.parquet"], path=0, stats=(1, 3))
    outputs = OutputFiles(["t.parquet", "s.parquet"])
    outputs._set_name("trajectory", 0)
    outputs._set_name("summary", 1)
    p = run.run_params(segment=lambda wc: {"q": [0.1, -2.5e-9], "seed": 1, "on": True, "x": None}, n=3)
    job = run.job_object(p["files"](None, inputs, outputs), p["job"](None), "logs/j.log", 2)
    assert job.input == list(inputs) and job.input.path == "a.parquet"
    assert job.input.stats == ["b.parquet", "c.parquet"]
    assert job.output.trajectory == "t.parquet" and job.output.summary == "s.parquet"
    assert job.params.segment == {"q": [0.1, -2.5e-9], "seed": 1, "on": True, "x": None} and job.params.n == 3
    assert job.log == ["logs/j.log"] and job.log[0] == "logs/j.log" and job.threads == 2


def test_the_params_are_compared_by_snakemake_and_the_files_are_not():
    """Snakemake's params trigger compares a job's params that are functions of the wildcards only (a function of
    its inputs or outputs is "derived" and left out): the script's params must be one of the first kind."""
    import inspect

    p = run.run_params(segment=lambda wc: {})
    assert list(inspect.signature(p["job"]).parameters) == ["wildcards"]
    assert list(inspect.signature(p["files"]).parameters) == ["wildcards", "input", "output"]


@pytest.mark.parametrize("value", [(1, 2), {1: "a"}, {"k": [(0.0, 1.0)]}])
def test_a_param_json_would_change_is_refused(value):
    with pytest.raises(TypeError, match="does not survive JSON"):
        run.run_params(p=lambda wc: value)["job"](None)


def test_params_too_long_for_a_command_line_are_refused():
    with pytest.raises(ValueError, match="more than one argument"):
        run.run_params(p=lambda wc: "x" * 200_000)["job"](None)
    with pytest.raises(ValueError, match="more than one argument"):
        run.run_params()["files"](None, files([f"results/{k:06d}.parquet" for k in range(10_000)]), OutputFiles([]))
    with pytest.raises(ValueError):  # not a number JSON has
        run.run_params(p=lambda wc: float("nan"))["job"](None)


def runner(tmp_path, source: str, texts: tuple[str, str]) -> subprocess.CompletedProcess:
    script = tmp_path / "probe.py"
    script.write_text(source)
    return subprocess.run([sys.executable, "-m", "ecomotion.jobs.run", str(script), "1", str(tmp_path / "j.log"),
                           *texts], cwd=tmp_path, capture_output=True, text=True)


def test_a_script_runs_with_its_job_and_without_snakemake(tmp_path):
    inputs = files(["in.parquet"], path=0)
    outputs = OutputFiles([str(tmp_path / "out.json")])
    outputs._set_name("table", 0)
    p = run.run_params(segment=lambda wc: {"index": 4})
    text = (p["files"](None, inputs, outputs), p["job"](None))
    r = runner(tmp_path, """import json, sys
def main(input, output, params, log):
    loaded = sorted({m.split('.')[0] for m in sys.modules})
    json.dump({"path": input.path, "index": params.segment["index"], "log": log, "loaded": loaded,
               "name": __name__}, open(output.table, "w"))
if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])
else:
    raise SystemExit("the standalone branch ran")
""", text)
    assert r.returncode == 0, r.stderr
    got = json.loads((tmp_path / "out.json").read_text())
    assert got["path"] == "in.parquet" and got["index"] == 4 and got["log"] == str(tmp_path / "j.log")
    assert got["name"] == "__main__"
    assert "snakemake" not in got["loaded"] and "snakemake_interface_common" not in got["loaded"]


def test_a_script_that_fails_fails_the_job_with_its_traceback(tmp_path):
    p = run.run_params()
    text = (p["files"](None, files([]), OutputFiles([])), p["job"](None))
    r = runner(tmp_path, "raise RuntimeError('segment 3: the planner found no path')\n", text)
    assert r.returncode == 1 and "RuntimeError: segment 3: the planner found no path" in r.stderr
    r = runner(tmp_path, "import sys\nsys.exit(3)\n", text)
    assert r.returncode == 3
    r = subprocess.run([sys.executable, "-m", "ecomotion.jobs.run", "no_such_script", "1", "j.log", *text],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode != 0 and "no script" in r.stderr


def test_the_python_of_the_command_is_this_processs(monkeypatch):
    """``python`` in the command is the Snakemake process's: its folder goes first on the PATH (once)."""
    import os

    folder = os.path.dirname(sys.executable)
    monkeypatch.setenv("PATH", "/usr/bin:/bin")
    run.python_first_on_path()
    run.python_first_on_path()
    assert os.environ["PATH"] == f"{folder}:/usr/bin:/bin"


def test_a_jobs_log_ends_with_its_resources_line(tmp_path):
    """The job's log (jobs/log.py) gets its last line at the process's exit, as in a script: job."""
    p = run.run_params()
    texts = (p["files"](None, files([]), OutputFiles([])), p["job"](None))
    r = runner(tmp_path, "from ecomotion.jobs.log import start_log\nstart_log(snakemake.log[0])\nprint('work')\n", texts)
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "j.log").read_text().splitlines()
    assert "work" in lines and " INFO resources: wall " in lines[-1], lines


def test_a_profiled_job_keeps_its_profile(tmp_path):
    """A job's command under cProfile (docs/workflow.md) writes its profile."""
    p = run.run_params()
    texts = (p["files"](None, files([]), OutputFiles([])), p["job"](None))
    (tmp_path / "probe.py").write_text("x = sum(range(1000))\n")
    r = subprocess.run([sys.executable, "-m", "cProfile", "-o", str(tmp_path / "job.prof"), "-m", "ecomotion.jobs.run",
                        str(tmp_path / "probe.py"), "1", str(tmp_path / "j.log"), *texts],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import pstats

    assert pstats.Stats(str(tmp_path / "job.prof")).total_calls > 0
