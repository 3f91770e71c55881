"""The whole cycle of a station or cell as motions to play: travel, approach, weld dwell, depart, waits.

A station's cycle is its blocks back to back (:func:`ecomotion.steps.coordinate.robot_cycle`: each
segment's motion, then the approach move, the weld's process time standing still, the depart move), once
with the optimised motions (the velocity-tuned one where the optimisation fell back or failed, as the
export takes them) and once with the velocity-tuned motions only. A cell's optimised cycle is the one its
coordination job certified, rebuilt from its schedule table (the blocks at their start ticks, waits
standing); its velocity-tuned cycle is coordinated here the same way (:func:`ecomotion.steps.coordinate.
coordinate`). Each variant is an :class:`ecomotion.export.playback.Variant`; one that cannot be built
(a segment without a motion, a failed coordination) is left out and named in the notes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..coordination import certify, schedule
from ..dynamics import motion
from ..export.cycle import cycle_parts
from ..export.playback import Variant
from ..export.timeline import Cycle
from .coordinate import RobotInput, coordinate, robot_cycle


def tuned_parts(tuned: list) -> list:
    """The cycle's parts with the velocity-tuned motion of every segment (None where it failed)."""
    return cycle_parts([(None, {})] * len(tuned), tuned)


def _cycle_motion(cyc: Cycle) -> tuple[motion.Motion, list]:
    parts, phases, t = [], [], 0.0
    for b in cyc.blocks:
        parts.append(b.motion)
        phases += [(kind, f"{b.segment} {label}" if kind == "move" else label, t + a, t + e)
                   for kind, label, a, e in b.pieces]
        t += b.duration
    return motion.joined(parts), phases


def station_variants(ri_optimized: RobotInput, ri_tuned: RobotInput) -> tuple[dict, list[str]]:
    """{"optimized": Variant, "velocity_tuned": Variant} of one robot's station (the ones that exist), notes."""
    return cycle_variants({"optimized": ri_optimized, "velocity_tuned": ri_tuned})


def cycle_variants(named: dict[str, RobotInput]) -> tuple[dict, list[str]]:
    """{name: Variant} of one robot's station, one per cycle of ``named`` that can be built, and notes naming
    the ones that cannot (the allocation at takt is the variant "takt")."""
    out, notes = {}, []
    for name, ri in named.items():
        cyc, why = robot_cycle(ri)
        if cyc is None:
            notes.append(f"no {name.replace('_', '-')} cycle: {why}")
            continue
        m, phases = _cycle_motion(cyc)
        out[name] = Variant({ri.name: m}, {ri.name: phases})
    return out, notes


def schedule_variant(robots: list[RobotInput], sched: pd.DataFrame) -> Variant:
    """The cell's coordinated cycle from its schedule table (CELL_SCHEDULE rows): every robot's blocks at
    the start ticks the coordination chose, standing in its waits and after its last block."""
    motions, phases = {}, {}
    end = int(round(sched["end_s"].max() / schedule.TICK_S))
    for ri in robots:
        cyc, why = robot_cycle(ri)
        if cyc is None:
            raise ValueError(f"the cell's schedule names {ri.name}, whose cycle cannot be built: {why}")
        rows = sched[(sched["robot"] == ri.name) & (sched["block"] >= 0) & (sched["kind"] != "wait")]
        starts = [int(round(rows[rows["block"] == k]["start_s"].min() / schedule.TICK_S))
                  for k in range(len(cyc.blocks))]
        motions[ri.name] = certify.timeline(cyc, starts, end)
        mine = sched[sched["robot"] == ri.name]
        phases[ri.name] = [(r.kind, f"{r.segment} {r.label}" if r.kind == "move" else r.label,
                            float(r.start_s), float(r.end_s)) for r in mine.itertuples()]
    return Variant(motions, phases)


def cell_variants(optimized: list[RobotInput], tuned: list[RobotInput], sched: pd.DataFrame, coordination: dict,
                  d_c: float, c_e: float, fixed_time_s: float, takt_s) -> tuple[dict, list[str]]:
    """{"optimized": the certified cycle of the cell's job, "velocity_tuned": coordinated here}, notes."""
    out, notes = {}, []
    if len(sched):
        out["optimized"] = schedule_variant(optimized, sched)
    else:
        notes.append("no optimised cycle: the cell's coordination failed")
    res = coordinate(tuned, d_c, c_e, coordination["resolution_s"], coordination["time_limit_s"], fixed_time_s, takt_s)
    if res.ok:
        rows = pd.DataFrame(res.rows["schedule"])
        out["velocity_tuned"] = Variant(dict(res.timelines),
                                        {r: [(x.kind, f"{x.segment} {x.label}" if x.kind == "move" else x.label,
                                              float(x.start_s), float(x.end_s))
                                             for x in rows[rows["robot"] == r].itertuples()] for r in res.timelines})
    else:
        cell = next(r for r in res.rows["cell"] if r["robot"] == "cell")
        notes.append(f"no velocity-tuned cycle: its coordination failed ({cell['reason']})")
    return out, notes


def sample_variant(variant: Variant, rate_hz: float) -> tuple[np.ndarray, dict]:
    """The variant's times every 1/rate from 0 and its end, and (q, qd) per robot at them."""
    from ..export.playback import keyframe_times

    duration = max(float(m.duration) for m in variant.motions.values())
    times = keyframe_times(duration, rate_hz)
    return times, {r: m.sample(np.minimum(times, m.duration)) for r, m in variant.motions.items()}


def render(title: str, robots: list[RobotInput], environment, variants: dict, notes: list[str], html_path,
           mcap_path, fps: float, rate_hz: float, meta: dict) -> dict:
    """Write the playback page (every variant) and the MCAP of the scene (the first variant: the optimised
    cycle where there is one); returns the page's facts and per robot the links drawn from their URDF visuals
    and from their collision bodies (``drawn``). A cell's robots get frame prefixes ``<robot>/``."""
    from ..export.playback import PlaybackRobot, playback_page
    from ..export.scene import write_scene_mcap
    from ..export.shapes import cell_shapes, drawn_bodies
    from ..results.io import write_text

    cell = cell_shapes(environment)
    placed, drawn = [], {}
    for ri in robots:
        bodies = drawn_bodies(ri.robot)
        placed.append(PlaybackRobot(ri.name, ri.robot, bodies.shapes, bodies.tools))
        notes = notes + [(f"{ri.name}: " if len(robots) > 1 else "") + n for n in bodies.notes]
        drawn[ri.name] = {"visual_links": list(bodies.visual_links), "collision_links": list(bodies.collision_links)}
    if not variants:  # a segment without a motion: say so, and show the cell with the robots at home
        write_text(_no_cycle_page(title, notes), html_path)
        single = len(robots) == 1
        write_scene_mcap(mcap_path, [{"name": pr.name, "prefix": "" if single else f"{pr.name}/", "robot": pr.robot,
                                      "shapes": pr.shapes, "tools": pr.tool_names,
                                      "q": np.asarray(ri.station.home, float)[None, :],
                                      "qd": np.zeros((1, pr.robot.nq))} for pr, ri in zip(placed, robots)],
                         cell, np.zeros(1), meta | {"variant": None, "rate_hz": rate_hz, "duration_s": 0.0,
                                                    "notes": notes})
        return {"variants": {}, "notes": notes, "mcap_variant": None, "drawn": drawn}
    page, facts = playback_page(title, placed, cell, variants, fps, note="; ".join(notes))
    write_text(page, html_path)
    first = next(iter(variants))
    times, state = sample_variant(variants[first], rate_hz)
    single = len(robots) == 1
    write_scene_mcap(mcap_path, [{"name": pr.name, "prefix": "" if single else f"{pr.name}/", "robot": pr.robot,
                                  "shapes": pr.shapes, "tools": pr.tool_names, "q": state[pr.name][0],
                                  "qd": state[pr.name][1]} for pr in placed], cell, times,
                     meta | {"variant": first, "rate_hz": rate_hz, "duration_s": float(times[-1]), "notes": notes})
    return facts | {"notes": notes, "mcap_variant": first, "drawn": drawn}


def _no_cycle_page(title: str, notes: list[str]) -> str:
    """The page of a station or cell whose cycle cannot be played (a segment without a motion): the reasons."""
    from html import escape

    items = "".join(f"<li>{escape(n)}</li>" for n in notes)
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{escape(title)}: no playback</title></head>"
            f"<body><h1>{escape(title)}</h1><p>No cycle to play: a motion of the cycle is missing.</p>"
            f"<ul>{items}</ul></body></html>\n")
