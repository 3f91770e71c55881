"""What each workflow job gets: output paths and parameters, shared by the rules and standalone runs.

The Snakemake rules (``workflow/rules/*.smk``) and the scripts run by hand
(``python workflow/scripts/plan_path.py --station stud_welding --segment seg03``)
both take paths and params from here, so a script run standalone does exactly
what its job does. Nothing here imports snakemake.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path
from types import SimpleNamespace

import yaml

from .station import Segment, Station, load_station, segments

RES = "results/{station}/{scenario}"
PATHS = {
    "plan_path": {"path": RES + "/plan_path/{segment}.parquet", "stats": RES + "/plan_path/{segment}_stats.parquet",
                  "log": RES + "/logs/plan_path/{segment}.log", "benchmark": RES + "/benchmarks/plan_path/{segment}.tsv"},
    "collect_plans": {"table": RES + "/plan_summary.parquet", "log": RES + "/logs/collect_plans.log"},
    "tune_velocity": {"trajectory": RES + "/tune_velocity/{segment}/ce{ce}.parquet",
                      "summary": RES + "/tune_velocity/{segment}/ce{ce}_summary.parquet",
                      "log": RES + "/logs/tune_velocity/{segment}_ce{ce}.log",
                      "benchmark": RES + "/benchmarks/tune_velocity/{segment}_ce{ce}.tsv"},
    "solve_ocp": {"trajectory": RES + "/solve_ocp/{segment}/ce{ce}.parquet",
                  "iterations": RES + "/solve_ocp/{segment}/ce{ce}_iterations.parquet",
                  "summary": RES + "/solve_ocp/{segment}/ce{ce}_summary.parquet",
                  "log": RES + "/logs/solve_ocp/{segment}_ce{ce}.log",
                  "benchmark": RES + "/benchmarks/solve_ocp/{segment}_ce{ce}.tsv"},
    "collect_ocp": {"table": RES + "/ocp_summary.parquet", "log": RES + "/logs/collect_ocp.log"},
    "report_station": {"segments": RES + "/report/segments.parquet", "station": RES + "/report/station.parquet",
                       "pareto": RES + "/report/pareto.parquet", "html": RES + "/report/station.html",
                       "comparison": RES + "/report/comparison.txt", "log": RES + "/logs/report_station.log"},
    "plot_pareto": {"png": RES + "/report/figures/pareto.png", "svg": RES + "/report/figures/pareto.svg",
                    "log": RES + "/logs/plot_pareto.log"},
    "plot_segments": {"figures": RES + "/report/figures/ce{ce}/segments", "log": RES + "/logs/plot_segments_ce{ce}.log"},
    "plot_tcp": {"png": RES + "/report/figures/ce{ce}/tcp.png", "svg": RES + "/report/figures/ce{ce}/tcp.svg",
                 "log": RES + "/logs/plot_tcp_ce{ce}.log"},
    "plot_cspace": {"png": RES + "/report/figures/cspace.png", "svg": RES + "/report/figures/cspace.svg",
                    "log": RES + "/logs/plot_cspace.log"},
    "export_trajectory": {"mcap": RES + "/export/ce{ce}.mcap", "samples": RES + "/export/ce{ce}_samples.parquet",
                          "log": RES + "/logs/export_trajectory_ce{ce}.log"},
    "summarize_stations": {"table": "results/summary.parquet", "html": "results/summary.html",
                           "log": "results/logs/summarize_stations.log"},
    "collect_tuning": {"table": RES + "/tuning_summary.parquet", "log": RES + "/logs/collect_tuning.log"},
    "approach_moves": {"table": RES + "/approach_moves/moves.parquet",
                       "trajectories": RES + "/approach_moves/trajectories.parquet",
                       "log": RES + "/logs/approach_moves.log", "benchmark": RES + "/benchmarks/approach_moves.tsv"},
}


def ce_label(c: float) -> str:
    """An energy weight as it appears in file names: 0, 1e-09, 1e-08, ..."""
    return f"{c:g}"


def station_path(stations_dir: str | Path, name: str) -> Path:
    d = Path(stations_dir)
    return d / name if (d / name).is_dir() else d / f"{name}.yaml"


def plan_params(st: Station, sg: Segment) -> dict:
    """A segment's whole definition, so that an edit reruns exactly the jobs it touches."""
    return {
        "station_file": st.file,
        "index": sg.index,
        "q_start": [round(float(x), 12) for x in sg.q_start],  # IK results agree to ~1e-15 (polished)
        "q_end": [round(float(x), 12) for x in sg.q_end],
        "geometry": st.geometry_digest,
        "clearance_m": st.settings.clearance_m,
        "planner": st.settings.planner,
    }


def timing_params(st: Station, sg: Segment, c_e: float) -> dict:
    return {"station_file": st.file, "geometry": st.geometry_digest, "segment": sg.index, "c_e": float(c_e),
            "N": st.settings.N, "clearance_m": st.settings.clearance_m}


def approach_params(st: Station) -> dict:
    """The approach/depart moves' whole definition: the settings they depend on, every weld's two ends."""
    s = st.settings
    return {"station_file": st.file, "geometry": st.geometry_digest, "N": s.N, "clearance_m": s.clearance_m,
            "approach_mm": s.approach_m * 1000, "allow_zero_approach": s.allow_zero_approach,
            "welds": [{"name": n, "q_weld": [round(float(x), 12) for x in q],
                       "q_approach": [round(float(x), 12) for x in a.q], "distance_m": a.distance_m,
                       "touched": list(a.touched)} for n, q, a in zip(st.weld_names, st.welds, st.approaches)]}


CACHE_DIR = "results/.cache"  # casadi functions and solvers, keyed by robot, tool and problem size


def ocp_params(st: Station, sg: Segment, c_e: float) -> dict:
    from dataclasses import asdict

    from .ocp import OcpSettings

    return {**timing_params(st, sg, c_e), "cache_dir": CACHE_DIR, "settings": asdict(OcpSettings())}


def start_log(log_path: str | None) -> None:
    """Send Python logging and the process's stdout/stderr (also C++ output) to the job's log."""
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s", force=True)
    logging.info("threads: %s", thread_settings())


THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def thread_settings() -> str:
    """The BLAS/OpenMP thread counts of this process, as logged by every job.

    Snakemake starts a rule's script with these variables set to the job's
    ``threads`` (1 for every rule here), before numpy or casadi are loaded, so
    ``--cores N`` runs N single-threaded jobs side by side, locally and on SLURM.
    """
    return " ".join(f"{k}={os.environ.get(k, 'unset')}" for k in THREAD_VARS)


def standalone(rule: str, argv: list[str] | None = None) -> tuple[dict, dict, dict, str | None]:
    """(inputs, outputs, params, log) of one job, from the command line, as its rule would give them."""
    ap = argparse.ArgumentParser(description=f"Run the {rule} job standalone.")
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--station", required=True)
    ap.add_argument("--scenario", default="base")
    ap.add_argument("--segment", required=True, help="e.g. seg03")
    ap.add_argument("--ce", type=float, default=None, help="energy weight (tune and optimise jobs)")
    a = ap.parse_args(argv)
    with open(a.config) as f:
        cfg = yaml.safe_load(f)
    st = load_station(station_path(cfg.get("stations_dir", "stations"), a.station),
                      cfg.get("scenarios", {}).get(a.scenario, {}))
    sg = segments(st)[int(a.segment[3:])]
    wc = {"station": a.station, "scenario": a.scenario, "segment": a.segment,
          "ce": ce_label(a.ce if a.ce is not None else st.settings.energy_weights[0])}
    out = {k: v.format(**wc) for k, v in PATHS[rule].items() if k != "log"}
    log = PATHS[rule]["log"].format(**wc)
    inputs: dict = {}
    if rule == "plan_path":
        params = {"segment": plan_params(st, sg)}
    elif rule == "tune_velocity":
        inputs = {"path": PATHS["plan_path"]["path"].format(**wc)}
        params = {"timing": timing_params(st, sg, float(wc["ce"]))}
    else:
        inputs = {"trajectory": PATHS["tune_velocity"]["trajectory"].format(**wc)}
        params = {"ocp": ocp_params(st, sg, float(wc["ce"]))}
    return SimpleNamespace(**inputs), SimpleNamespace(**out), SimpleNamespace(**params), log
