"""Energy at takt: each segment's time-energy front and the least energy that meets the takt (issue 30).

A segment's candidates are the verified motions the run already has: the optimised motion at every
weight of the sweep (a fallback is the velocity-tuned motion of its weight, a candidate as such), the
velocity-tuned ones and the time-constrained motions where the sweep's front has a gap (method
``time_bounded``, :mod:`ecomotion.report.takt_points`), each with its travel time and its electrical
energy (the drive model's, :mod:`ecomotion.dynamics.energy`). :func:`fronts_table` keeps per segment the Pareto-optimal ones;
:func:`allocate` picks one point of every front so that the cycle time (travel + approach/depart +
process + fixed, :mod:`~ecomotion.report.cycle_time`) meets the takt with the least electrical energy: a
multiple-choice knapsack, solved exactly by CP-SAT with every time in whole microseconds rounded up (so
a chosen set never exceeds the takt) and every energy in microjoules. :func:`takt_table` reports it
against the best single weight that meets the takt (optimised, and velocity tuned).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..results.columns import TAKT, TAKT_FRONTS
from ..results.statuses import FALLBACK

US = 1_000_000  # times in whole microseconds, energies in microjoules
TIME_BOUNDED = "time_bounded"  # the method of a time-constrained motion (steps.time_bound)
METHOD_ORDER = {"optimized": 0, "velocity_tuned": 1, TIME_BOUNDED: 2}


def ticks_up(t_s: float) -> int:
    """A duration in whole microseconds, rounded up (a 1e-9 s guard against binary noise of exact values)."""
    return int(math.ceil(t_s * US - 1e-3))


def budget_ticks(budget_s: float) -> int:
    """The travel-time budget in whole microseconds, rounded down."""
    return int(math.floor(budget_s * US + 1e-3))


# -- the fronts ----------------------------------------------------------------------------------
def motion_key(row) -> tuple[str, int, float]:
    """(method, segment, c_e) of a motion, the time bound in place of c_e for a time-bounded one: the key of
    its trajectory file (the rules' takt_trajectory_keys)."""
    m = str(row["method"])
    return m, int(row["segment"]), float(row["time_bound_s"] if m == TIME_BOUNDED else row["c_e"])


_CANDIDATE = ["segment", "start", "end", "c_e", "time_bound_s", "method", "status", "valid", "travel_time_s",
              "electrical_energy_j"]


def time_bounded_rows(points: pd.DataFrame, segments: pd.DataFrame) -> pd.DataFrame:
    """The time-constrained solves (:data:`~ecomotion.results.columns.TAKT_POINT` rows) as rows of the
    segments table: method time_bounded, no weight, the segment's start and end names."""
    names = segments.drop_duplicates("segment").set_index("segment")[["start", "end"]]
    df = points.assign(method=TIME_BOUNDED, c_e=np.nan)
    df["start"] = [names.loc[s, "start"] if s in names.index else "" for s in df["segment"]]
    df["end"] = [names.loc[s, "end"] if s in names.index else "" for s in df["segment"]]
    return df[_CANDIDATE]


def candidates(segments: pd.DataFrame, points: pd.DataFrame | None = None) -> pd.DataFrame:
    """The rows of the station's segments table (:data:`~ecomotion.results.columns.SEGMENTS`) and of the
    time-constrained solves (``points``, :func:`time_bounded_rows`) with ``candidate``: the motion is
    verified (valid) and has a travel time and an electrical energy."""
    df = segments.assign(time_bound_s=np.nan)[_CANDIDATE]
    if points is not None and len(points):
        df = pd.concat([df, time_bounded_rows(points, segments)], ignore_index=True)
    t, e = df["travel_time_s"].to_numpy(float), df["electrical_energy_j"].to_numpy(float)
    df["candidate"] = df["valid"].astype(bool).to_numpy() & np.isfinite(t) & np.isfinite(e) & (t > 0)
    return df


def _front_mask(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Non-dominated points in (t, e); of equal points only the first is kept."""
    keep = np.ones(len(t), bool)
    for i in range(len(t)):
        worse = (t <= t[i]) & (e <= e[i]) & ((t < t[i]) | (e < e[i]))
        same = (t == t[i]) & (e == e[i]) & (np.arange(len(t)) < i)
        keep[i] = not (worse.any() or same.any())
    return keep


def fronts_table(segments: pd.DataFrame, points: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every motion of every segment (:data:`~ecomotion.results.columns.TAKT_FRONTS`), the time-constrained
    ones (``points``) included, with ``on_front``: a candidate no other candidate of its segment is at least
    as fast and as low in electrical energy (ties: the optimised motion, then the velocity-tuned, then the
    time-bounded; the smaller weight or bound); ``chosen`` is False until :func:`mark_chosen`."""
    df = candidates(segments, points)
    df["_o"] = df["method"].map(METHOD_ORDER)
    df = df.sort_values(["segment", "_o", "c_e", "time_bound_s"], kind="stable").drop(columns="_o")
    df = df.reset_index(drop=True)
    df["on_front"] = False
    # times as the allocation sees them (whole microseconds, rounded up)
    for _, g in df[df["candidate"]].groupby("segment"):
        t = np.array([ticks_up(v) for v in g["travel_time_s"]], float)
        df.loc[g.index[_front_mask(t, g["electrical_energy_j"].to_numpy(float))], "on_front"] = True
    df["chosen"] = False
    return df[TAKT_FRONTS.names]


# -- the allocation ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Allocation:
    """One point per segment: ``choice[k]`` indexes segment k's list of (time, energy) points."""

    status: str  # optimal, infeasible (then the fastest choice), best_found (CP-SAT stopped by its time limit)
    choice: tuple[int, ...]
    time_s: float
    energy_j: float
    solve_time_s: float


def _fastest(points: list[list[tuple[float, float]]]) -> tuple[int, ...]:
    return tuple(min(range(len(p)), key=lambda j: (ticks_up(p[j][0]), p[j][1])) for p in points)


def allocate(points: list[list[tuple[float, float]]], budget_s: float, time_limit_s: float = 30.0) -> Allocation:
    """The least-energy choice of one (travel time [s], energy [J]) point per segment whose travel times,
    each rounded up to whole microseconds, sum to at most ``budget_s`` (rounded down): a multiple-choice
    knapsack solved by CP-SAT (one worker, fixed seed). ``infeasible``: even the fastest choice exceeds the
    budget (it is returned). Energies count in whole microjoules (rounded to the nearest)."""
    t0 = time.perf_counter()
    if not points or any(not p for p in points):
        raise ValueError("allocate: every segment needs at least one point")
    B = budget_ticks(budget_s)
    T = [[ticks_up(t) for t, _ in p] for p in points]
    E = [[int(round(e * US)) for _, e in p] for p in points]

    def result(status, choice):
        return Allocation(status, tuple(choice), float(sum(points[k][j][0] for k, j in enumerate(choice))),
                          float(sum(points[k][j][1] for k, j in enumerate(choice))), time.perf_counter() - t0)

    fast = _fastest(points)
    if not np.isfinite(budget_s) or sum(T[k][j] for k, j in enumerate(fast)) > B:
        return result("infeasible", fast)
    from ortools.sat.python import cp_model

    m = cp_model.CpModel()
    x = [[m.NewBoolVar(f"x{k}_{j}") for j in range(len(p))] for k, p in enumerate(points)]
    for xs in x:
        m.AddExactlyOne(xs)
    m.Add(sum(T[k][j] * x[k][j] for k in range(len(x)) for j in range(len(x[k]))) <= B)
    m.Minimize(sum(E[k][j] * x[k][j] for k in range(len(x)) for j in range(len(x[k]))))
    for k, j in enumerate(fast):  # a feasible start: the fastest choice
        for i, v in enumerate(x[k]):
            m.AddHint(v, i == j)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    solver.parameters.random_seed = 0
    solver.parameters.max_time_in_seconds = float(time_limit_s)
    st = solver.Solve(m)
    if st not in (cp_model.OPTIMAL, cp_model.FEASIBLE):  # cannot happen: the fastest choice is feasible
        raise RuntimeError(f"allocate: CP-SAT ended with {solver.StatusName(st)} on a feasible knapsack")
    choice = [next(j for j, v in enumerate(xs) if solver.Value(v)) for xs in x]
    return result("optimal" if st == cp_model.OPTIMAL else "best_found", choice)


def front_points(fronts: pd.DataFrame) -> tuple[list[int], list[pd.DataFrame], list[list[tuple[float, float]]]]:
    """Per segment (in order) its front rows and their (time, energy) points; segments without any
    candidate have an empty list."""
    segs = sorted(fronts["segment"].unique())
    rows = [fronts[(fronts["segment"] == s) & fronts["on_front"]] for s in segs]
    return segs, rows, [list(zip(r["travel_time_s"].astype(float), r["electrical_energy_j"].astype(float)))
                        for r in rows]


@dataclass(frozen=True)
class Fixed:
    """The parts of the cycle the allocation does not change, from the station table [s]."""

    approach_depart_s: float
    process_s: float
    fixed_s: float
    complete: bool  # every approach/depart move verified

    @property
    def total_s(self) -> float:
        return self.approach_depart_s + self.process_s + self.fixed_s


def fixed_parts(station: pd.DataFrame) -> Fixed:
    """The approach/depart, process and fixed times of a station table (the same on every row)."""
    r = station.iloc[0]
    ad = float(r["approach_depart_time_s"])
    return Fixed(ad, float(r["process_time_s"]), float(r["fixed_time_s"]),
                 bool(np.isfinite(ad) and int(r["approach_depart_failed"]) == 0))


def at_takt(fronts: pd.DataFrame, fixed: Fixed, takt_s: float) -> tuple[str, Allocation | None, list]:
    """The allocation at ``takt_s``: (status, allocation, the chosen front row of every segment).
    status: optimal, best_found, infeasible (the takt cannot be met: the fastest choice), incomplete (a
    segment without any verified motion, or approach/depart moves missing: no allocation)."""
    segs, rows, points = front_points(fronts)
    if not segs or any(not p for p in points) or not fixed.complete:
        return "incomplete", None, []
    a = allocate(points, takt_s - fixed.total_s)
    return a.status, a, [r.iloc[j] for r, j in zip(rows, a.choice)]


def mark_chosen(fronts: pd.DataFrame, chosen: list) -> pd.DataFrame:
    out = fronts.copy()
    for r in chosen:
        out.loc[r.name, "chosen"] = True
    return out


# -- single weights ------------------------------------------------------------------------------
def single_weight(fronts: pd.DataFrame, method: str, ce: float) -> list | None:
    """The motion of every segment at one weight as the exported cycle has it: the optimised motion, or the
    velocity-tuned one where the optimisation fell back (method optimized); None: a segment has none."""
    g = fronts[fronts["c_e"] == ce]
    out = []
    for s in sorted(fronts["segment"].unique()):
        r = g[(g["segment"] == s) & (g["method"] == method) & g["candidate"]]
        if not len(r) and method == "optimized":
            fell = g[(g["segment"] == s) & (g["method"] == "optimized") & (g["status"] == FALLBACK)]
            r = g[(g["segment"] == s) & (g["method"] == "velocity_tuned") & g["candidate"]] if len(fell) else r
        if not len(r):
            return None
        out.append(r.iloc[0])
    return out


def best_single_weight(fronts: pd.DataFrame, fixed: Fixed, takt_s: float, method: str) -> tuple[str, float, list]:
    """(status, weight, motions) of the weight whose cycle meets the takt (the same microsecond rule as the
    allocation) with the least electrical energy; status met, infeasible (no weight meets it: the fastest
    complete weight), incomplete (no weight has every segment, or approach/depart moves missing)."""
    options = []
    for ce in sorted(fronts["c_e"].dropna().unique()):
        rows = single_weight(fronts, method, ce)
        if rows is not None:
            ticks = sum(ticks_up(float(r["travel_time_s"])) for r in rows)
            options.append((ticks, sum(float(r["electrical_energy_j"]) for r in rows), ce, rows))
    if not options or not fixed.complete:
        return "incomplete", float("nan"), []
    ok = [o for o in options if np.isfinite(takt_s) and o[0] <= budget_ticks(takt_s - fixed.total_s)]
    if ok:
        best = min(ok, key=lambda o: (o[1], o[2]))
        return "met", float(best[2]), best[3]
    best = min(options, key=lambda o: (o[0], o[1]))
    return "infeasible", float(best[2]), best[3]


# -- the takt table ------------------------------------------------------------------------------
def _plan_rows(plan: str, status: str, ce: float, rows: list, fixed: Fixed, takt_s: float, source: str,
               solve_s: float) -> list[dict]:
    out = [{"plan": plan, "segment": int(r["segment"]), "start": r["start"], "end": r["end"], "c_e": float(r["c_e"]),
            "time_bound_s": float(r["time_bound_s"]), "method": r["method"], "status": r["status"],
            "travel_time_s": float(r["travel_time_s"]),
            "electrical_energy_j": float(r["electrical_energy_j"])} for r in rows]
    travel = float(sum(r["travel_time_s"] for r in rows)) if rows else float("nan")
    cycle = travel + fixed.total_s
    methods = {r["method"] for r in rows}
    out.append({"plan": plan, "segment": -1, "start": "cycle", "end": "", "c_e": ce,
                "method": methods.pop() if len(methods) == 1 else ("mixed" if methods else ""), "status": status,
                "travel_time_s": travel,
                "electrical_energy_j": float(sum(r["electrical_energy_j"] for r in rows)) if rows else float("nan"),
                "approach_depart_time_s": fixed.approach_depart_s, "process_time_s": fixed.process_s,
                "fixed_time_s": fixed.fixed_s, "cycle_time_s": cycle, "takt_s": takt_s,
                "takt_margin_s": takt_s - cycle,
                "meets_takt": status in ("optimal", "best_found", "met"), "takt_source": source,
                "solve_time_s": solve_s})
    return out


def takt_table(fronts: pd.DataFrame, station: pd.DataFrame, takt_s: float | None,
               source: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(fronts with the allocation's ``chosen`` marked, the takt table :data:`~ecomotion.results.columns.TAKT`):
    per plan (allocation; single_weight: the optimised motions at the best single weight that meets the
    takt; velocity_tuned: the velocity-tuned ones at theirs) a row per segment and a cycle row (segment -1).
    Without a takt (``takt_s`` None) the table has one cycle row per plan with status no_takt."""
    fixed = fixed_parts(station)
    if takt_s is None or not np.isfinite(takt_s):
        rows = [{"plan": p, "segment": -1, "start": "cycle", "end": "", "status": "no_takt", "takt_source": source}
                for p in ("allocation", "single_weight", "velocity_tuned")]
        return fronts, pd.DataFrame(rows, columns=TAKT.names)
    status, a, chosen = at_takt(fronts, fixed, takt_s)
    rows = _plan_rows("allocation", status, float("nan"), chosen, fixed, takt_s, source,
                      a.solve_time_s if a else float("nan"))
    for plan, method in (("single_weight", "optimized"), ("velocity_tuned", "velocity_tuned")):
        st, ce, ch = best_single_weight(fronts, fixed, takt_s, method)
        rows += _plan_rows(plan, st, ce, ch, fixed, takt_s, source, float("nan"))
    df = pd.DataFrame(rows, columns=TAKT.names)
    cyc = df[df["segment"] == -1].set_index("plan")
    for ref in ("single_weight", "velocity_tuned"):
        base = float(cyc.loc[ref, "electrical_energy_j"]) if cyc.loc[ref, "meets_takt"] else float("nan")
        sel = (df["segment"] == -1) & df["meets_takt"].fillna(False).astype(bool)
        df.loc[sel, f"saving_vs_{ref}_pct"] = 100.0 * (1.0 - df.loc[sel, "electrical_energy_j"] / base)
    return mark_chosen(fronts, chosen), df


def format_takt(station: str, df: pd.DataFrame) -> str:
    """The takt table's cycle rows as text lines."""
    cyc = df[df["segment"] == -1]
    if not len(cyc) or (cyc["status"] == "no_takt").all():
        return f"{station}: energy at takt: no takt given (settings.process.takt_s or config takt_targets)"
    takt = float(cyc["takt_s"].iloc[0])
    out = [f"{station}: least electrical energy at the takt of {takt:.2f} s ({cyc['takt_source'].iloc[0]})"]
    names = {"allocation": "allocation per segment", "single_weight": "best single weight, optimised",
             "velocity_tuned": "best single weight, velocity tuned"}
    for _, r in cyc.iterrows():
        w = "" if r["plan"] == "allocation" or not np.isfinite(r["c_e"]) else f" (c_e = {r['c_e']:g})"
        if r["status"] == "incomplete":
            out.append(f"  {names[r['plan']]:<48} incomplete (a segment or move without a verified motion)")
            continue
        note = {"infeasible": "  CANNOT MEET THE TAKT (fastest shown)", "best_found": "  (not proved optimal)"}
        refs = {"allocation": ("single_weight", "velocity_tuned"), "single_weight": ("velocity_tuned",)}
        sv = "".join(f", saves {r[f'saving_vs_{k}_pct']:.1f}% against {k}" for k in refs.get(r["plan"], ())
                     if np.isfinite(r[f"saving_vs_{k}_pct"]))
        out.append(f"  {names[r['plan']] + w:<48} cycle {r['cycle_time_s']:7.3f} s, margin {r['takt_margin_s']:+.3f} s, "
                   f"{r['electrical_energy_j'] / 1e3:.3f} kJ{sv}{note.get(r['status'], '')}")
    alloc = df[(df["plan"] == "allocation") & (df["segment"] >= 0)]
    if len(alloc):  # how many segments at each (method, weight); per segment: takt.parquet
        what = [f"{m} within {tb:.3f} s" if m == TIME_BOUNDED else f"{m} c_e = {ce:g}"
                for m, ce, tb in zip(alloc["method"], alloc["c_e"], alloc["time_bound_s"])]
        counts = pd.Series(what).value_counts(sort=False).sort_index()
        out.append("  allocation: " + ", ".join(f"{w} on {k} segment{'s' if k != 1 else ''}" for w, k in counts.items()))
    return "\n".join(out)


def allocation_choice(table: pd.DataFrame) -> tuple[str, list[tuple[int, str, float]]]:
    """(status, the chosen (segment, method, c_e) per segment in cycle order, the time bound in place of
    c_e for a time-bounded motion: :func:`motion_key`) of the takt table's allocation; infeasible: the
    fastest choice; no segments for incomplete and no_takt."""
    a = table[table["plan"] == "allocation"]
    cyc, segs = a[a["segment"] == -1], a[a["segment"] >= 0].sort_values("segment")
    status = str(cyc["status"].iloc[0]) if len(cyc) else "no_takt"
    return status, [(k, m, v) for m, k, v in (motion_key(r) for _, r in segs.iterrows())]


# -- a line's station at the line's takt ---------------------------------------------------------
def line_columns(fronts: pd.DataFrame, station: pd.DataFrame, takt_s: float) -> dict:
    """What the line table's at_takt row of a station holds (:data:`~ecomotion.results.columns.LINE`): the
    allocation at the line's takt, its cycle parts and energy [kJ], the slack (takt minus the fastest cycle
    of the fronts), the allocation's energy at the takt 1 s shorter and longer (empty where it is not met),
    and the best single weights' energies (optimised, velocity tuned)."""
    fixed = fixed_parts(station)
    status, a, chosen = at_takt(fronts, fixed, takt_s)
    travel = a.time_s if a is not None else float("nan")
    kj = (a.energy_j / 1e3) if a is not None and status != "infeasible" else float("nan")
    fast = float("nan")
    if status != "incomplete":
        _, _, points = front_points(fronts)
        fast = sum(points[k][j][0] for k, j in enumerate(_fastest(points))) + fixed.total_s

    def energy_at(t):
        st, al, _ = at_takt(fronts, fixed, t)
        return al.energy_j / 1e3 if al is not None and st in ("optimal", "best_found") else float("nan")

    def single(method):
        st, _, rows = best_single_weight(fronts, fixed, takt_s, method)
        return sum(float(r["electrical_energy_j"]) for r in rows) / 1e3 if st == "met" else float("nan")

    return {"status": status, "cycle_travel_time_s": travel, "approach_depart_time_s": fixed.approach_depart_s,
            "process_time_s": fixed.process_s, "fixed_time_s": fixed.fixed_s, "cycle_time_s": travel + fixed.total_s,
            "electrical_energy_kj": kj, "slack_s": takt_s - fast, "takt_minus_1s_energy_kj": energy_at(takt_s - 1.0),
            "takt_plus_1s_energy_kj": energy_at(takt_s + 1.0), "single_weight_energy_kj": single("optimized"),
            "velocity_tuned_energy_kj": single("velocity_tuned"), "complete": status != "incomplete"}
