"""Helpers for the workflow tests: temporary project copies, runs through the Snakemake API, table comparison.

The Snakemake API changes the working directory and writes ``.snakemake/``, so every
run happens in its own temporary copy of the project (NOTES.md).
"""

from __future__ import annotations

import re
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

from ecomotion.jobs.layout import PATHS

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from compare_results import differences  # noqa: E402  (docs/performance.md: two results trees compared)

TEST_CONFIG = "config/test/config.yaml"
SEQUENCE_CONFIG = "config/sequence_test/config.yaml"  # the weld-sequencing station tiny_sequence
CELL_CONFIG = "config/cell_test/config.yaml"  # the two-robot station tiny_cell
PER_SEGMENT = ("plan_path", "tune_velocity", "solve_ocp")


def copy_project(dst: Path, stations=("tiny",)) -> Path:
    """The files a run needs (not results/, not .snakemake/), into dst."""
    dst.mkdir(parents=True, exist_ok=True)
    for item in ("Snakefile", "workflow", "config", "profiles"):
        src = ROOT / item
        if src.is_dir():
            shutil.copytree(src, dst / item, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        elif src.exists():
            shutil.copy2(src, dst / item)
    for s in stations:
        shutil.copytree(ROOT / "stations" / s, dst / "stations" / s)
    return dst


def station_tables(station: str, scenario: str = "base") -> list[str]:
    """report_station's outputs and the station page for one station: asking for them makes every table of the
    station (report_station reads every plan, timing, optimisation and approach move of it, page_station every
    robot program) and none of the figures, exports, playback and tracking that the default target adds (most of
    a tiny run's job CPU)."""
    wc = {"station": station, "scenario": scenario}
    return ([t.format(**wc) for k, t in PATHS["report_station"].items() if k != "log"]
            + [PATHS["page_station"]["html"].format(**wc)])


def clone_run(src: Path, dst: Path) -> Path:
    """A copy of a project that has run, with its results and Snakemake's records (mtimes kept)."""
    shutil.copytree(src, dst, symlinks=True)
    return dst


def write_overlay(project: Path, name: str, cfg: dict) -> str:
    """A config overlay file in the project; returns its path relative to the project."""
    p = project / "config" / f"{name}.yaml"
    p.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return str(p.relative_to(project))


@dataclass(frozen=True)
class Job:
    rule: str
    station: str
    scenario: str
    segment: str | None = None
    ce: str | None = None
    origin: str | None = None  # a weld pair's ends (sweep_pair)
    target: str | None = None


def _template_regex(template: str) -> re.Pattern:
    parts = re.split(r"\{(\w+)\}", template)
    rx = "".join(re.escape(p) if i % 2 == 0 else f"(?P<{p}>[^/]+?)" for i, p in enumerate(parts))
    return re.compile(rx + "$")


# Output templates of every rule (logs and benchmarks are not outputs); longest first so that
# e.g. ce{ce}_summary.parquet is not taken for ce{ce}.parquet.
_OUTPUTS = sorted(((rule, _template_regex(t)) for rule, paths in PATHS.items()
                   for key, t in paths.items() if key not in ("log", "benchmark")),
                  key=lambda rt: -len(rt[1].pattern))
_STATION_DIR = re.compile(r"results/(?P<station>[^/]+)/(?P<scenario>[^/]+)/")


def job_of(path: str) -> Job:
    """The job that writes an output file, from the output templates in ecomotion.jobs.layout.PATHS."""
    path = str(path)
    for rule, rx in _OUTPUTS:
        m = rx.search(path)
        if m:
            g = m.groupdict()  # no station: a summary over all stations
            return Job(rule, g.get("station", ""), g.get("scenario", ""), g.get("segment"), g.get("ce"),
                       g.get("origin"), g.get("target"))
    m = _STATION_DIR.search(path)  # an output of a rule not (yet) in PATHS: a station-level aggregate
    if m:
        return Job(f"other:{Path(path).name}", m["station"], m["scenario"])
    return Job(f"other:{path}", "", "")


def plan(project: Path, configfiles=(TEST_CONFIG,), execute: bool = False, cores: int = 2,
         targets=()) -> set[Job]:
    """The jobs a run of the project would execute, through the Snakemake API (snakemake.api).

    With execute=True the run really happens (local executor), else it is a dry run. Either way
    Snakemake lists the outputs of every job it runs (updated_files), which give the jobs.
    targets: output files to make instead of the default target (rule all).
    """
    from snakemake.api import SnakemakeApi
    from snakemake.scheduling.greedy import SchedulerSettings as GreedySchedulerSettings
    from snakemake.settings.enums import Quietness
    from snakemake.settings.types import (ConfigSettings, DAGSettings, ExecutionSettings, OutputSettings,
                                          ResourceSettings, SchedulingSettings, StorageSettings,
                                          WorkflowSettings)

    updated: list[str] = []
    with SnakemakeApi(OutputSettings(quiet={Quietness.ALL}, show_failed_logs=True)) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=cores),
                          config_settings=ConfigSettings(configfiles=[project / c for c in configfiles]),
                          storage_settings=StorageSettings(), workflow_settings=WorkflowSettings(),
                          snakefile=project / "Snakefile", workdir=project)
        dag = wf.dag(DAGSettings(targets=frozenset(map(str, targets))))
        dag.execute_workflow(executor="local" if execute else "dryrun",
                             execution_settings=ExecutionSettings(latency_wait=5),
                             scheduling_settings=SchedulingSettings(scheduler="greedy"),
                             scheduler_settings=GreedySchedulerSettings(), updated_files=updated)
    return {job_of(f) for f in updated}


def counts(jobs: set[Job]) -> dict[str, int]:
    out: dict[str, int] = {}
    for j in jobs:
        out[j.rule] = out.get(j.rule, 0) + 1
    return out


def aggregates(jobs: set[Job]) -> set[Job]:
    """The station-level jobs (collections, reports), i.e. all but the per-segment ones."""
    return {j for j in jobs if j.rule not in PER_SEGMENT}


def assert_same_tables(a: Path, b: Path, subset: bool = False) -> int:
    """The Parquet tables below a and b are the same files with equal contents, timings apart
    (benchmarks/compare_results.py). With subset=True, b may lack some of a's tables (a run of fewer
    targets); those it has must match. Returns the number of tables compared."""
    diffs, n = differences(a, b, subset)
    assert not diffs, "\n".join(diffs)
    return n
