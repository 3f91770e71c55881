"""Where every output of the workflow lives: the path templates of each rule's outputs, logs and inputs.

One table for the rules (``workflow/rules/*.smk``), the scripts run by hand
(:mod:`ecomotion.jobs.standalone`), the end-of-run summary and the tests, which find the job
that wrote a file from these templates. Wildcards: ``station``, ``scenario``, ``segment``
(seg00, seg01, ...), ``ce`` (an energy weight as :func:`ce_label` writes it), ``origin`` and
``target`` (a pair's ends: home or weld names, sequence.order optimise), ``scenario_a`` and
``scenario_b`` (two scenarios compared, config ``compare``), ``tb`` (a time bound in whole milliseconds,
1.234: a time-constrained solve of a segment, config ``takt_refine``).
"""

from __future__ import annotations

from ..station.cell import split_name

RES = "results/{station}/{scenario}"
CELL_RES = "results/{cell}/{scenario}/cell"  # a station with several robots: its coordination and cell reports
CMP = "results/comparisons/{station}/{scenario_a}-vs-{scenario_b}"  # two scenarios of a station side by side
CACHE_DIR = "results/.cache"  # prepared stations, casadi functions and solvers, all keyed by content

PATHS = {
    "prepare_station": {"station": RES + "/prepare_station/station.json", "log": RES + "/logs/prepare_station.log"},
    "plan_path": {"path": RES + "/plan_path/{segment}.parquet", "stats": RES + "/plan_path/{segment}_stats.parquet",
                  "log": RES + "/logs/plan_path/{segment}.log"},
    "sweep_pair": {"path": RES + "/sequence/pairs/{origin}/{target}.parquet",
                   "stats": RES + "/sequence/pairs/{origin}/{target}_stats.parquet",
                   "pair": RES + "/sequence/pairs/{origin}/{target}_pair.parquet",
                   "log": RES + "/logs/sweep_pair/{origin}_{target}.log"},
    "order_welds": {"order": RES + "/sequence/order.json", "pairs": RES + "/sequence/pairs.parquet",
                    "orders": RES + "/sequence/orders.parquet", "text": RES + "/sequence/order.txt",
                    "log": RES + "/logs/order_welds.log"},
    "order_path": {"path": RES + "/sequence/segments/{segment}.parquet",
                   "stats": RES + "/sequence/segments/{segment}_stats.parquet",
                   "log": RES + "/logs/order_path/{segment}.log"},
    "collect_plans": {"table": RES + "/plan_summary.parquet", "log": RES + "/logs/collect_plans.log"},
    "tune_velocity": {"trajectory": RES + "/tune_velocity/{segment}/ce{ce}.parquet",
                      "summary": RES + "/tune_velocity/{segment}/ce{ce}_summary.parquet",
                      "log": RES + "/logs/tune_velocity/{segment}_ce{ce}.log"},
    "collect_tuning": {"table": RES + "/tuning_summary.parquet", "log": RES + "/logs/collect_tuning.log"},
    "approach_moves": {"table": RES + "/approach_moves/moves.parquet",
                       "trajectories": RES + "/approach_moves/trajectories.parquet",
                       "log": RES + "/logs/approach_moves.log"},
    "solve_ocp": {"trajectory": RES + "/solve_ocp/{segment}/ce{ce}.parquet",
                  "iterations": RES + "/solve_ocp/{segment}/ce{ce}_iterations.parquet",
                  "summary": RES + "/solve_ocp/{segment}/ce{ce}_summary.parquet",
                  "log": RES + "/logs/solve_ocp/{segment}_ce{ce}.log"},
    "collect_ocp": {"table": RES + "/ocp_summary.parquet", "log": RES + "/logs/collect_ocp.log"},
    "report_station": {"segments": RES + "/report/segments.parquet", "station": RES + "/report/station.parquet",
                       "pareto": RES + "/report/pareto.parquet",
                       "comparison": RES + "/report/comparison.txt", "log": RES + "/logs/report_station.log"},
    # the station's page of every column, with its robot programs' replays: apart from the tables, so that the
    # takt allocation (report_takt) and what follows it need not wait for the programs (export_program)
    "page_station": {"html": RES + "/report/station.html", "log": RES + "/logs/page_station.log"},
    "report_takt": {"fronts": RES + "/report/takt_fronts.parquet", "table": RES + "/report/takt.parquet",
                    "text": RES + "/report/takt.txt", "log": RES + "/logs/report_takt.log"},
    # where the fronts are too coarse (config takt_refine): the points to solve (a checkpoint), each one a job
    "takt_gaps": {"points": RES + "/report/takt_gaps.json", "log": RES + "/logs/takt_gaps.log"},
    "solve_takt_point": {"trajectory": RES + "/solve_takt/{segment}/t{tb}.parquet",
                         "iterations": RES + "/solve_takt/{segment}/t{tb}_iterations.parquet",
                         "summary": RES + "/solve_takt/{segment}/t{tb}_summary.parquet",
                         "log": RES + "/logs/solve_takt/{segment}_t{tb}.log"},
    "collect_takt_points": {"table": RES + "/report/takt_points.parquet", "log": RES + "/logs/collect_takt_points.log"},
    "plot_pareto": {"png": RES + "/report/figures/pareto.png", "svg": RES + "/report/figures/pareto.svg",
                    "log": RES + "/logs/plot_pareto.log"},
    "plot_segments": {"figures": RES + "/report/figures/ce{ce}/segments", "log": RES + "/logs/plot_segments_ce{ce}.log"},
    "plot_tcp": {"png": RES + "/report/figures/ce{ce}/tcp.png", "svg": RES + "/report/figures/ce{ce}/tcp.svg",
                 "log": RES + "/logs/plot_tcp_ce{ce}.log"},
    "plot_cspace": {"png": RES + "/report/figures/cspace.png", "svg": RES + "/report/figures/cspace.svg",
                    "log": RES + "/logs/plot_cspace.log"},
    "plot_rate_limit": {"png": RES + "/report/figures/rate_limit.png", "svg": RES + "/report/figures/rate_limit.svg",
                        "log": RES + "/logs/plot_rate_limit.log"},
    "export_trajectory": {"mcap": RES + "/export/ce{ce}.mcap", "samples": RES + "/export/ce{ce}_samples.parquet",
                          "log": RES + "/logs/export_trajectory_ce{ce}.log"},
    # the whole cycle in 3D at one weight: the playback page (meshcat) and the MCAP of the scene (Foxglove)
    "playback_station": {"html": RES + "/playback/ce{ce}.html", "mcap": RES + "/playback/ce{ce}.mcap",
                         "log": RES + "/logs/playback_station_ce{ce}.log"},
    "export_program": {"replay": RES + "/program/ce{ce}/replay.parquet", "text": RES + "/program/ce{ce}/replay.txt",
                       "files": RES + "/program/ce{ce}/files", "log": RES + "/logs/export_program_ce{ce}.log"},
    "export_takt": {"mcap": RES + "/export/takt.mcap", "samples": RES + "/export/takt_samples.parquet",
                    "log": RES + "/logs/export_takt.log"},
    # the allocation at takt's robot programs and playback (issue 30): the cycle of the motions it chose
    "program_takt": {"replay": RES + "/program/takt/replay.parquet", "text": RES + "/program/takt/replay.txt",
                     "files": RES + "/program/takt/files", "log": RES + "/logs/program_takt.log"},
    "playback_takt": {"html": RES + "/playback/takt.html", "mcap": RES + "/playback/takt.mcap",
                      "log": RES + "/logs/playback_takt.log"},
    "track_trajectory": {"table": RES + "/tracking/ce{ce}/tracking.parquet", "gains": RES + "/tracking/ce{ce}/gains.parquet",
                         "log": RES + "/logs/track_trajectory_ce{ce}.log"},
    "report_tracking": {"table": RES + "/report/tracking.parquet", "html": RES + "/report/tracking.html",
                        "png": RES + "/report/figures/tracking.png", "svg": RES + "/report/figures/tracking.svg",
                        "log": RES + "/logs/report_tracking.log"},
    "report_line": {"table": "results/lines/{line}/line.parquet", "text": "results/lines/{line}/line.txt",
                    "png": "results/lines/{line}/takt.png", "svg": "results/lines/{line}/takt.svg",
                    "energy_png": "results/lines/{line}/energy_at_takt.png",
                    "energy_svg": "results/lines/{line}/energy_at_takt.svg",
                    "log": "results/lines/{line}/logs/report_line.log"},
    "coordinate_cell": {"schedule": CELL_RES + "/ce{ce}/schedule.parquet", "waits": CELL_RES + "/ce{ce}/waits.parquet",
                        "meetings": CELL_RES + "/ce{ce}/meetings.parquet", "cell": CELL_RES + "/ce{ce}/cell.parquet",
                        "text": CELL_RES + "/ce{ce}/coordination.txt",
                        "mcap": CELL_RES + "/ce{ce}/cell.mcap", "samples": CELL_RES + "/ce{ce}/samples.parquet",
                        "png": CELL_RES + "/ce{ce}/gantt.png", "svg": CELL_RES + "/ce{ce}/gantt.svg",
                        "log": "results/{cell}/{scenario}/logs/coordinate_cell_ce{ce}.log"},
    "playback_cell": {"html": CELL_RES + "/ce{ce}/playback.html", "mcap": CELL_RES + "/ce{ce}/playback.mcap",
                      "log": "results/{cell}/{scenario}/logs/playback_cell_ce{ce}.log"},
    "coordinate_takt": {"takt": CELL_RES + "/takt/takt.parquet", "cell": CELL_RES + "/takt/cell.parquet",
                        "schedule": CELL_RES + "/takt/schedule.parquet", "text": CELL_RES + "/takt/takt.txt",
                        "png": CELL_RES + "/takt/gantt.png", "svg": CELL_RES + "/takt/gantt.svg",
                        "log": "results/{cell}/{scenario}/logs/coordinate_takt.log"},
    "report_cell": {"cell": CELL_RES + "/cell.parquet", "segments": CELL_RES + "/segments.parquet",
                    "station": CELL_RES + "/station.parquet", "text": CELL_RES + "/comparison.txt",
                    "log": "results/{cell}/{scenario}/logs/report_cell.log"},
    "summarize_stations": {"table": "results/summary.parquet", "html": "results/summary.html",
                           "log": "results/logs/summarize_stations.log"},
    "compare_scenarios": {"table": CMP + "/comparison.parquet", "inputs": CMP + "/inputs.parquet",
                          "html": CMP + "/comparison.html",
                          "log": "results/comparisons/{station}/logs/{scenario_a}-vs-{scenario_b}.log"},
    # the review page's own path is config review_page (default results/review.html), its log beside the others
    "review_run": {"log": "results/logs/review_run_{page}.log"},
}

# The inputs of the per-segment jobs: input name -> (rule, output key). The robot and the cell come
# from the cell record of the geometry digest in their params (ecomotion.station.build.load_cell), which
# the Snakemake process writes when it reads the workflow: no file of a station edit is their input.
SEGMENT_INPUTS = {
    "plan_path": {},
    "tune_velocity": {"path": ("plan_path", "path")},
    "solve_ocp": {"trajectory": ("tune_velocity", "trajectory")},
}


def outputs(rule: str) -> dict[str, str]:
    """The output templates of a rule (its log and nothing else left out)."""
    return {k: v for k, v in PATHS[rule].items() if k != "log"}


# A sequenced station's (sequence.order optimise) segments take their paths from their pairs (order_path).
SEQUENCED_INPUTS = {**SEGMENT_INPUTS, "tune_velocity": {"path": ("order_path", "path")}}


def inputs(rule: str, sequenced: bool = False) -> dict[str, str]:
    """The input templates of a per-segment rule, by input name (of a sequenced station's segments)."""
    return {name: PATHS[r][key] for name, (r, key) in (SEQUENCED_INPUTS if sequenced else SEGMENT_INPUTS)[rule].items()}


def ce_label(c: float) -> str:
    """An energy weight as it appears in file names: 0, 1e-09, 1e-08, ..."""
    return f"{c:g}"


def station_robot(name: str) -> str | None:
    """The robot of a station name ``<station>.<robot>`` (one robot of a station with several), else None."""
    return split_name(name)[1]
