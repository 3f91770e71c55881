"""A robot's whole cycle as timed motions with their kinds: travel, approach, weld, depart and waits.

What the robot programs (:mod:`.program`) and the playbacks take of a cycle. A robot's cycle is a
sequence of *blocks* (:class:`Block`), one per segment: the segment's motion (the optimised one where
valid, else the velocity-tuned, as :func:`ecomotion.export.cycle.cycle_parts` chooses), then, if the
segment ends at a weld, that weld's approach move, its process time (the robot stands at the weld) and
its depart move. :func:`station_cycle` builds them for a one-robot station or for one robot of a cell
(the coordination of a cell, :mod:`ecomotion.coordination`, schedules the same blocks). :func:`timeline`
places the blocks in time, back to back (a one-robot station) or at the starts of a cell's schedule
(:func:`schedule_starts`) with the waits between them, as :class:`Piece` s (each a rest-to-rest
motion or a robot standing) and as one :class:`~ecomotion.dynamics.motion.Motion` over the whole cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dynamics import motion as mo
from ..dynamics.motion import Motion
from ..station.station import segments

#: the kinds of a piece, in the order a block runs them (waits go before a block)
KINDS = ("wait", "move", "approach", "weld", "depart")


@dataclass(frozen=True)
class Block:
    """What a robot does between two waits: a segment's motion, then the next weld (approach, process
    time, depart); ``pieces`` are (kind, label, start, end) in the block's time: move, approach, weld,
    depart; ``trajectories`` the planned trajectory of each piece (None: the robot stands)."""

    robot: str
    index: int  # the segment's index in the cycle
    segment: str  # seg00, seg01, ...
    name: str  # "home -> stud_07"
    motion: Motion
    pieces: tuple[tuple[str, str, float, float], ...] = field(default=())
    trajectories: tuple = ()
    method: str = ""  # of the segment's motion: optimized or velocity_tuned

    @property
    def duration(self) -> float:
        return self.motion.duration


@dataclass(frozen=True)
class Cycle:
    """One robot's cycle: its blocks in order (waits go before each); it stands at ``home`` before the
    first and at the last block's end after it."""

    robot: str
    blocks: tuple[Block, ...]
    home: np.ndarray

    @property
    def busy_s(self) -> float:
        return float(sum(b.duration for b in self.blocks))

    def hold_config(self, k: int) -> np.ndarray:
        """Where the robot stands in hold k: before block k (k = len(blocks): after the last)."""
        return self.blocks[k].motion.start if k < len(self.blocks) else self.blocks[-1].motion.end


def block(robot: str, index: int, segment: str, name: str, move, weld: tuple | None, method: str = "") -> Block:
    """A block of a segment's trajectory ``move`` and ``weld`` = (weld name, approach trajectory or None,
    process time [s], depart trajectory or None, q at the weld) for the weld the segment ends at."""
    parts = [mo.of_trajectory(move)]
    pieces = [("move", name, 0.0, parts[0].duration)]
    trajs = [move]
    t = parts[0].duration
    if weld is not None:
        wname, approach, process_s, depart, q_weld = weld
        for kind, tr, m in (("approach", approach, mo.of_trajectory(approach) if approach is not None else None),
                            ("weld", None, mo.standing(q_weld, process_s) if process_s > 0 else None),
                            ("depart", depart, mo.of_trajectory(depart) if depart is not None else None)):
            if m is not None and m.duration > 0:
                parts.append(m)
                pieces.append((kind, wname, t, t + m.duration))
                trajs.append(tr)
                t += m.duration
    return Block(robot, index, segment, name, mo.joined(parts), tuple(pieces), tuple(trajs), method)


def station_cycle(name: str, station, parts: list, moves: dict, names: list | None = None) -> tuple[Cycle | None, str]:
    """The robot's blocks, or None and why not (a segment without a motion, a failed weld move).

    ``parts``: (segment index, method, trajectory or None) per segment in cycle order
    (:func:`ecomotion.export.cycle.cycle_parts`); ``moves``: (weld, "approach" | "depart") -> trajectory;
    ``names``: the segments' (start, end) names (a sequenced station's order), else the station's own."""
    if names is None:
        names = [(sg.start_name, sg.end_name) for sg in segments(station)]
    weld_times = list(station.settings.process.get("weld_times_s", [])) or [0.0] * len(station.weld_names)
    blocks = []
    for k, ((start, end), (_, method, traj)) in enumerate(zip(names, parts)):
        seg = f"seg{k:02d}"
        if traj is None:
            return None, f"{name}: {seg} ({start} -> {end}) has no valid motion"
        weld = None
        if end != "home":
            w = station.weld_names.index(end)
            dist = float(station.approaches[w].distance_m) if station.approaches else 0.0
            app, dep = moves.get((end, "approach")), moves.get((end, "depart"))
            if dist > 0 and (app is None or dep is None):
                return None, f"{name}: the approach or depart move of {end} failed"
            weld = (end, app, float(weld_times[w]), dep, np.asarray(station.welds[w], float))
        blocks.append(block(name, k, seg, f"{start} -> {end}", traj, weld, method))
    if len(blocks) != len(names):
        return None, f"{name}: {len(names)} segments but {len(blocks)} motions"
    return Cycle(name, tuple(blocks), np.asarray(station.home, float)), ""


@dataclass(frozen=True)
class Piece:
    """One piece of a robot's timeline: a rest-to-rest motion (move, approach, depart: its planned
    ``trajectory``) or the robot standing (weld, wait: ``trajectory`` None) from ``start_s`` to ``end_s``."""

    index: int  # in the timeline
    block: int  # the block (segment index) it belongs to; a wait belongs to the block after it
    segment: str
    kind: str  # wait, move, approach, weld, depart
    label: str  # the move (from -> to), the weld, or where the robot waits
    start_s: float
    end_s: float
    method: str  # optimized, velocity_tuned (the segments' fallback, and the approach/depart moves) or standing
    trajectory: object | None  # ecomotion.dynamics.trajectory.MidpointTrajectory
    q: np.ndarray  # the configuration at its start

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s

    @property
    def moving(self) -> bool:
        return self.trajectory is not None

    def motion(self) -> Motion:
        """The piece's own motion, from 0 to its duration."""
        return mo.of_trajectory(self.trajectory) if self.moving else mo.standing(self.q, self.duration_s)

    @property
    def name(self) -> str:
        """The piece in words, for lines and tables: ``seg03 approach stud_04``."""
        return f"{self.segment} {self.kind} {self.label}"

    def stretched(self, factor: float, model, friction=None) -> "Piece":
        """The same path in ``factor`` times the time (a moving piece: its trajectory slowed uniformly,
        :func:`~ecomotion.acceptance.retime.time_scale`, with the robot's ``model`` and ``friction``)."""
        from dataclasses import replace

        from ..acceptance.retime import time_scale

        if not self.moving or factor == 1.0:
            return self
        return replace(self, end_s=self.start_s + factor * self.duration_s,
                       trajectory=time_scale(model, self.trajectory, factor, friction))


@dataclass(frozen=True)
class Timeline:
    """A robot's cycle in time: its pieces back to back from 0 and their motion as one."""

    robot: str
    pieces: tuple[Piece, ...]
    motion: Motion
    scheduled: bool = False  # at the starts of a cell's schedule: its times keep it clear of the other robots

    @property
    def duration_s(self) -> float:
        return self.pieces[-1].end_s if self.pieces else 0.0

    @property
    def wait_s(self) -> float:
        return float(sum(p.duration_s for p in self.pieces if p.kind == "wait"))


def timeline(cycle: Cycle, starts: list[float] | None = None) -> Timeline:
    """The cycle's pieces in time: block k at ``starts[k]`` [s] (default: back to back from 0), the robot
    standing in a wait before a block that starts after the previous one ends."""
    pieces, parts, t = [], [], 0.0
    for k, b in enumerate(cycle.blocks):
        s = t if starts is None else float(starts[k])
        if s < t - 1e-9:
            raise ValueError(f"timeline: block {k} ({b.segment}) starts at {s:.6f} s, before block {k - 1} ends "
                             f"at {t:.6f} s")
        if s > t + 1e-12:
            where = "home" if b.name.startswith("home ->") else b.name.split(" -> ")[0] + " (approach point)"
            pieces.append(Piece(len(pieces), b.index, b.segment, "wait", where, t, s, "standing", None,
                                np.asarray(b.motion.start, float)))
            parts.append(mo.standing(b.motion.start, s - t))
        for (kind, label, a, e), tr in zip(b.pieces, b.trajectories):
            q0 = b.motion.at(a)
            method = b.method if kind == "move" else ("velocity_tuned" if tr is not None else "standing")
            pieces.append(Piece(len(pieces), b.index, b.segment, kind, label, s + a, s + e, method, tr,
                                np.asarray(q0, float)))
        parts.append(b.motion)
        t = s + b.duration
    return Timeline(cycle.robot, tuple(pieces), mo.joined(parts), starts is not None)


def schedule_starts(rows, robot: str) -> list[float]:
    """Every block's start [s] of one robot in a cell's schedule (:data:`~ecomotion.results.columns.CELL_SCHEDULE`
    rows: the start of its block's move)."""
    out = {}
    for r in rows:
        if r["robot"] == robot and r["kind"] == "move":
            out[int(r["block"])] = float(r["start_s"])
    if sorted(out) != list(range(len(out))):
        raise ValueError(f"schedule: the blocks of {robot} are not 0 .. {len(out) - 1}: {sorted(out)}")
    return [out[k] for k in range(len(out))]
