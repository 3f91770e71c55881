"""A station with several robots at one weight: every robot's cycle (its optimised motions where valid,
else the velocity-tuned, with its weld moves and process times), the certified meetings between them,
the smallest waits (CP-SAT, exact), the certificate of the coordinated cycle; the schedule, waits and
meetings tables, the cell row, a text summary, the Gantt figure and the MCAP of all robots.

A robot with a missing motion, an infeasible schedule or a failing certificate writes a failed cell
row with the reason (and no schedule, figure rows or samples as if valid).
"""

import json
import math

import pandas as pd

from ecomotion.export.cycle import cycle_parts, timeline_samples, write_cell_mcap
from ecomotion.export.timeline import weld_moves
from ecomotion.jobs.log import start_log
from ecomotion.report.figures import gantt_figure
from ecomotion.results.columns import CELL, CELL_MEETINGS, CELL_SCHEDULE, CELL_WAITS
from ecomotion.results.io import read_meta, read_table, read_trajectory, write_rows, write_table, write_text
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.station.build import load_station_part
from ecomotion.steps.coordinate import RobotInput, coordinate


def _moves(path) -> dict:
    df = read_table(path)
    return weld_moves(df, int(read_meta(path)["N"])) if len(df) else {}


def _text(title: str, rows: dict) -> str:
    cell = next(r for r in rows["cell"] if r["robot"] == "cell")
    out = [f"{title} at c_e = {cell['c_e']:g}: {cell['status']}" + (f" ({cell['reason']})" if cell["reason"] else "")]
    for r in rows["cell"]:
        if r["robot"] != "cell":
            out.append(f"  {r['robot']:<10} busy {r['busy_s']:7.2f} s, waits {r['wait_s']:5.2f} s ({r['waits']}), "
                       f"finishes at {r['finish_s']:7.2f} s")
    if cell["status"] == "ok":
        out.append(f"  cell: travel cycle {cell['finish_s']:.2f} s, cycle time {cell['cycle_time_s']:.2f} s"
                   + (f" (takt {cell['takt_s']:.1f} s, margin {cell['takt_margin_s']:+.2f} s)"
                      if math.isfinite(cell["takt_s"]) else ""))
        out.append(f"  without waits the robots {'meet' if cell['uncoordinated_meet'] else 'never meet'}"
                   + (f" (first at {cell['uncoordinated_meet_at_s']:.2f} s)" if cell["uncoordinated_meet"] else "")
                   + f"; {cell['meetings']} certified meetings; schedule {cell['schedule_status']} ({cell['solver']})")
        out.append(f"  coordinated: closest {cell['min_clearance_m'] * 1000:.1f} mm between the robots "
                   f"({cell['certificate_checks']} certified checks)")
        for w in rows["waits"]:
            out.append(f"  {w['robot']} waits {w['wait_s']:.3f} s before {w['segment']} at {w['at']}: "
                       + (f"else {w['meets']}" if w["needed"] else "not needed alone"))
    return "\n".join(out)


def main(input, output, params, log):
    start_log(log)
    robots, n = [], 0
    for spec in params.robots:
        k = spec["segments"]
        tuned = [read_trajectory(f) for f in input.tuned[n:n + k]]
        optimized = [read_trajectory(f) for f in input.optimized[n:n + k]]
        n += k
        st = load_station_part(spec["station"], CACHE_DIR)
        robots.append(RobotInput(spec["robot"], st, st.robot, cycle_parts(optimized, tuned),
                                 _moves(input.moves[len(robots)])))
    c = params.coordination
    res = coordinate(robots, params.clearance_m, params.c_e, c["resolution_s"], c["time_limit_s"],
                     params.fixed_time_s, params.takt_s)
    write_rows(CELL, res.rows["cell"], output.cell, meta={"cell": params.title})
    write_rows(CELL_SCHEDULE, res.rows["schedule"] if res.ok else [], output.schedule)
    write_rows(CELL_WAITS, res.rows["waits"] if res.ok else [], output.waits)
    write_rows(CELL_MEETINGS, res.rows["meetings"], output.meetings)
    text = _text(params.title, res.rows)
    write_text(text + "\n", output.text)
    print(text)
    sched = pd.DataFrame(res.rows["schedule"] if res.ok else [], columns=CELL_SCHEDULE.names)
    gantt_figure(sched, f"{params.title}, c_e = {params.c_e:g}: "
                        + (f"coordinated cycle {res.rows['cell'][-1]['finish_s']:.2f} s" if res.ok else "not coordinated"),
                 output.png.removesuffix(".png"))
    samples = {ri.name: timeline_samples(ri.robot, res.timelines[ri.name], params.rate_hz) for ri in robots} \
        if res.ok else {}
    frames = [df.assign(robot=r) for r, df in samples.items()]
    write_table(pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(), output.samples,
                meta={"cell": params.title, "c_e": params.c_e, "status": "ok" if res.ok else "failed"})
    write_cell_mcap(samples, {ri.name: ri.robot.joint_names for ri in robots}, output.mcap,
                    {"cell": params.title, "c_e": params.c_e, "status": "ok" if res.ok else "failed",
                     "robots": json.dumps([ri.name for ri in robots])})


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
