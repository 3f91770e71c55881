"""Where a station's time-energy fronts are too coarse: the time-constrained solves to add (issue 30).

From the sweep's fronts (the segments table, as report_takt makes them) the gaps wider than
takt_refine.gap_s, at most takt_refine.max_points of them, those next to the allocation at the station's
takt first, and with takt_refine.slow_end the points beyond the slowest where the allocation leaves slack
(ecomotion.report.takt_points); a checkpoint: each point is a solve_takt_point job.
"""

import json

from ecomotion.jobs.log import start_log
from ecomotion.report.takt import fixed_parts, fronts_table
from ecomotion.report.takt_points import refine_points
from ecomotion.results.io import read_table, write_text


def main(input, output, params, log):
    start_log(log)
    fronts = fronts_table(read_table(input.segments))
    points = refine_points(fronts, fixed_parts(read_table(input.station)), params.takt["takt_s"],
                           params.refine["gap_s"], params.refine["max_points"], params.refine.get("slow_end", False))
    write_text(json.dumps({"refine": params.refine, "points": points}, indent=1) + "\n", output.points)
    for p in points:
        what = "beyond the slowest point" if p["kind"] == "slow_end" else f"gap of {p['gap_s']:.3f} s"
        print(f"{params.station} seg{p['segment']:02d}: {what}, solved within {p['label']} s")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
