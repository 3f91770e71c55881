"""A station file checked: robot, cell, home and the weld sequence resolved to configurations.

:func:`load_station` reads and validates the file (schema, then semantic
checks), solves every TCP-pose weld by inverse kinematics and checks every
configuration for limits, clearance and static torque. Any problem raises one
:class:`StationError` naming the file, the field and the reason, before any
job runs. The result is a :class:`~ecomotion.station.station.Station`. The workflow checks a
station once and keeps the result (:mod:`ecomotion.station.prepared`); its jobs build the station from that
without solving anything.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import StationError
from ..geometry import selfcollision
from ..geometry.collision import CollisionModel
from ..geometry.kinematics import solve_ik, tcp_pose, tcp_target
from ..robot.bodies import se3_from
from ..robot.robot import Robot, build_robot, configuration
from ..sequencing.settings import checked_settings
from .approach import (DEFAULT_APPROACH_M, TOUCH_TOL_M, WeldApproach, approach_room, check_tip, exempt_length,
                       exempt_models, normal_into, slack, solve_approach, tip_neighbours, touched_bodies)
from .cell import cell_field
from .environment import UNIT_FACTOR, build_environment, check_sizes
from .parked import parked_bodies
from .schema import read_station_file
from .station import Settings, Station
from .yamlfile import load_mapping

N_RANGE = (2, 500)
CLEARANCE_RANGE = (0.0, 0.5)
TIME_LIMIT_MAX_S = 3600.0  # planning time per segment; beyond it a segment that cannot be planned looks hung
SEED_MAX = 2**32 - 1  # OMPL's seed is an unsigned 32-bit integer
MAX_ENERGY_WEIGHTS = 50  # each weight is a job per segment and step


def _settings(raw: dict) -> Settings:
    file = raw["_file"]
    s = raw["settings"]
    if not N_RANGE[0] <= s["N"] <= N_RANGE[1]:
        raise StationError(file, "settings.N", f"must be between {N_RANGE[0]} and {N_RANGE[1]}, got {s['N']}")
    dc = s["clearance_m"]
    if not CLEARANCE_RANGE[0] <= dc <= CLEARANCE_RANGE[1]:
        raise StationError(file, "settings.clearance_m",
                           f"must be between {CLEARANCE_RANGE[0]} and {CLEARANCE_RANGE[1]} m, got {dc}")
    for key, example in (("energy_weights", "1.0e-8"), ("electrical_weights", "1.0e-4")):
        ce = s[key]
        if not ce:
            raise StationError(file, f"settings.{key}", f"is empty; give at least one weight, e.g. [{example}]")
        for i, c in enumerate(ce):
            if not (math.isfinite(c) and c >= 0):
                raise StationError(file, f"settings.{key}[{i}]", f"must be zero or positive, got {c}")
        if len(ce) > MAX_ENERGY_WEIGHTS:
            raise StationError(file, f"settings.{key}",
                               f"lists {len(ce)} weights, more than the {MAX_ENERGY_WEIGHTS} supported",
                               "each weight is two jobs per segment")
        if len(set(ce)) != len(ce):
            raise StationError(file, f"settings.{key}", "lists a weight twice")
    plant = s["plant"]
    for key in ("cycles_per_year", "price_per_kwh", "co2_kg_per_kwh"):
        if not plant[key] >= 0 or (key == "cycles_per_year" and not plant[key] > 0):
            raise StationError(file, f"settings.plant.{key}", f"must be {'positive' if key == 'cycles_per_year' else 'zero or positive'}, got {plant[key]}")
    p = s["planner"]
    for key in ("time_limit_s", "simplify_time_limit_s"):
        if not 0 < p[key] <= TIME_LIMIT_MAX_S:
            raise StationError(file, f"settings.planner.{key}",
                               f"must be positive and at most {TIME_LIMIT_MAX_S:.0f} s, got {p[key]}")
    if not 0 <= p["seed"] <= SEED_MAX:
        raise StationError(file, "settings.planner.seed", f"must be between 0 and {SEED_MAX}, got {p['seed']}")
    if not p["range_rad"] >= 0:
        raise StationError(file, "settings.planner.range_rad",
                           f"must be zero (OMPL chooses) or positive, got {p['range_rad']}")
    zero_ok = bool(s["allow_zero_approach"])
    approach = _approach_m(file, "settings.approach_mm", s.get("approach_mm"), float(dc), zero_ok)
    return Settings(int(s["N"]), float(dc), tuple(float(c) for c in s["energy_weights"]), dict(p), s["objective"],
                    tuple(float(c) for c in s["electrical_weights"]), dict(s["drives"]), dict(plant), approach,
                    zero_ok, _process(file, s["process"], raw.get("welds") or []),
                    checked_settings(file, s["sequence"], [w["name"] for w in raw.get("welds") or []]),
                    _torque_rate(file, s["torque_rate"]), dict(s["optimization"]), _tracking(file, s["tracking"]))


RAMP_TIME_RANGE_S = (1e-3, 10.0)


def _torque_rate(file, tr: dict) -> dict:
    """settings.torque_rate checked: the ramp time within :data:`RAMP_TIME_RANGE_S` (a unit slip shows there)."""
    lo, hi = RAMP_TIME_RANGE_S
    if not lo <= tr["ramp_time_s"] <= hi:
        raise StationError(file, "settings.torque_rate.ramp_time_s",
                           f"must be between {lo:g} and {hi:g} s, got {tr['ramp_time_s']}",
                           "the time a joint takes from zero to its full torque, e.g. 0.1 (not milliseconds)")
    out = {"enabled": bool(tr["enabled"]), "ramp_time_s": float(tr["ramp_time_s"])}
    if tr.get("limits") is not None:
        out["limits"] = [float(v) for v in tr["limits"]]
    return out


#: plausible upper ends of the process times [s]; beyond them a value is refused as a unit mistake (a weld
#: takes 0.05-5 s, a part transfer seconds to a minute, a takt seconds to minutes)
PROCESS_MAX_S = {"weld_time_s": 60.0, "process_time_s": 60.0, "fixed_time_s": 1800.0, "takt_s": 3600.0}


def _seconds(file, field: str, value, key: str) -> None:
    """A process time [s] zero or positive and plausible (:data:`PROCESS_MAX_S`): milliseconds are refused."""
    if not (math.isfinite(value) and value >= 0):
        raise StationError(file, field, f"must be zero or positive [s], got {value}")
    if value > PROCESS_MAX_S[key]:
        raise StationError(file, field, f"is {value:g} s, more than {PROCESS_MAX_S[key]:g} s",
                           f"process times are in seconds: {value / 1000:g} for {value:g} ms?")


#: settings.tracking.period_s: 0.1 to 10 ms (a slip into milliseconds shows there)
PERIOD_RANGE_S = (1e-4, 1e-2)


def _tracking(file, tr: dict) -> dict:
    """settings.tracking checked: the controller period, the relative ranges below 1 (an arm keeps a payload
    and a friction), the hold; the defaults filled in by the schema."""
    lo, hi = PERIOD_RANGE_S
    if not lo <= tr["period_s"] <= hi:
        raise StationError(file, "settings.tracking.period_s", f"must be between {lo:g} and {hi:g} s, got "
                                                               f"{tr['period_s']}", "e.g. 0.001 (not milliseconds)")
    for key in ("payload_mass", "friction", "rotor_inertia"):
        if not tr["ranges"][key] < 1:
            raise StationError(file, f"settings.tracking.ranges.{key}",
                               f"must be below 1 (a relative error), got {tr['ranges'][key]}")
    if not tr["hold_s"] <= 10:
        raise StationError(file, "settings.tracking.hold_s", f"must be at most 10 s, got {tr['hold_s']}")
    return json.loads(json.dumps(tr))


def _process(file, pr: dict, welds: list) -> dict:
    """settings.process checked, with every weld's process time (its own or the station's) in weld order."""
    for key in ("weld_time_s", "fixed_time_s"):
        _seconds(file, f"settings.process.{key}", pr[key], key)
    takt = pr.get("takt_s")
    if takt is not None and not (math.isfinite(takt) and takt > 0):
        raise StationError(file, "settings.process.takt_s", f"must be positive [s] (or null: no takt), got {takt}")
    if takt is not None:
        _seconds(file, "settings.process.takt_s", takt, "takt_s")
    times = []
    for i, w in enumerate(welds):
        t = w.get("process_time_s", pr["weld_time_s"])
        _seconds(file, f"welds[{i}].process_time_s" if "process_time_s" in w else "settings.process.weld_time_s", t,
                 "process_time_s")
        times.append(float(t))
    return {"weld_times_s": times, "fixed_time_s": float(pr["fixed_time_s"]),
            "takt_s": None if takt is None else float(takt)}


def _approach_m(file, field, mm, d_c: float, zero_ok: bool) -> float:
    """An approach distance [mm] in m: 0 only with allow_zero_approach, else beyond the exempt stretch."""
    if mm is None:
        return DEFAULT_APPROACH_M
    if not mm >= 0:
        raise StationError(file, field, f"must be zero or positive, got {mm}")
    if mm == 0:
        if not zero_ok:
            raise StationError(file, field, "is 0: the tool would move straight into the weld pose",
                               "set settings.allow_zero_approach: true to allow it")
        return 0.0
    low = exempt_length(d_c) * 1000
    if mm <= low:
        raise StationError(file, field, f"is {mm} mm, must be more than d_c + 5 mm = {low:.0f} mm",
                           "the last d_c + 5 mm at the weld are the tip's contact stretch, and the approach point "
                           "needs the full clearance")
    return mm / 1000.0


def check_configuration(file: str, field: str, q: np.ndarray, robot: Robot, cm: CollisionModel) -> None:
    """Clearance and static torque of a configuration where the robot stands still."""
    c = cm.tracker().clearance(q)  # the exact clearance, querying only the pairs that can be the nearest
    if c.phi < cm.d_c:
        what = f"in collision: {c.pair[0]} and {c.pair[1]} penetrate by {-c.phi * 1000:.1f} mm" if c.phi < 0 else \
            f"too close: {c.pair[0]} and {c.pair[1]} are {c.phi * 1000:.1f} mm apart"
        raise StationError(file, field, what, f"the clearance d_c is {cm.d_c * 1000:.1f} mm")
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    over = np.abs(g) > robot.u_max
    if over.any():
        k = int(np.argmax(np.abs(g) / robot.u_max))
        unit = robot.effort_unit(k)
        raise StationError(file, field, f"gravity alone needs {abs(g[k]):.0f} {unit} on {robot.joint_names[k]}, "
                                        f"above its limit of {robot.u_max[k]:.0f} {unit}")


def load_station(path: str | Path, overrides: dict | None = None, robot: str | None = None) -> Station:
    """Load and check a station; ``overrides`` replace keys of its settings block (a scenario);
    ``robot``: of a station with several robots, the one whose station is loaded (:mod:`ecomotion.station.cell`:
    its errors name the fields as the file writes them)."""
    if robot is None:
        return _load_station(read_station_file(path), overrides)
    raw = read_station_file(path, robot)
    try:
        st = _load_station(raw, overrides)
    except StationError as e:
        cell = load_mapping(Path(raw["_file"]), "station")
        raise StationError(e.file, cell_field(e.file, cell, robot, e.field), e.reason, e.hint) from None
    _check_homes(st, load_mapping(Path(raw["_file"]), "station"), robot)
    if st.settings.sequence["order"] != "given":
        raise StationError(st.file, "settings.sequence.order", "a station with several robots keeps each robot's "
                                                               "welds in the file's order",
                           "optimising the orders of coordinated robots is not supported: use order: given")
    return st


def _check_homes(st: Station, cell: dict, robot: str) -> None:
    """Every robot of a cell starts and ends its cycle at home: at home it must be d_c clear of the others
    at theirs (the coordination cannot separate two robots that stand still together at the start)."""
    others = []
    for r in cell["robots"]:
        if r["name"] != robot:
            d = read_station_file(st.file, r["name"])  # its sections with the schema's defaults
            others.append({"name": r["name"], "robot": d["robot"], "tool": d["tool"],
                           "joints_deg": d["home"]["joints_deg"]})
    bodies = parked_bodies({"_file": st.file, "parked_robots": others})
    cm = CollisionModel(st.robot, bodies, st.settings.clearance_m)
    try:
        check_configuration(st.file, "home.joints_deg", st.home, st.robot, cm)
    except StationError as e:
        raise StationError(st.file, cell_field(st.file, cell, robot, "home.joints_deg"),
                           f"at home, {e.reason} (the other robots at their homes)", e.hint) from None


def _load_station(raw: dict, overrides: dict | None) -> Station:
    for key, value in (overrides or {}).items():
        if key not in raw["settings"]:
            raise StationError(raw["_file"], f"scenario override '{key}'", "is not a settings key",
                               f"settings keys: {', '.join(raw['settings'])}")
        if isinstance(value, dict) and isinstance(raw["settings"][key], dict):
            raw["settings"][key] = {**raw["settings"][key], **value}
        else:
            raw["settings"][key] = value
    file = raw["_file"]
    settings = _settings(raw)
    meshes: dict = {}  # mesh files of the tool and the cell, read once, within one triangle budget
    robot = build_robot(raw, meshes)
    settings = dataclasses.replace(settings, drives=dict(robot.drives))  # the drive model as applied (auto resolved)
    if settings.objective == "electrical" and robot.motors is None:
        raise StationError(file, "settings.objective", "electrical needs the robot's motor data",
                           "give robot.motors (gear_ratio, torque_constant_nm_a, resistance_ohm)")
    env = build_environment(raw, meshes)
    base = se3_from(raw["robot"]["base"]["xyz"], raw["robot"]["base"]["rpy_deg"])
    check_sizes(file, robot, env, base)
    # The self pairs derived for this robot, tool and d_c (cached by content: the check derives them once,
    # the jobs that build the robot from a prepared record read them from the same cache entry).
    robot, matrix = selfcollision.with_derived_pairs(file, raw["robot"], robot, settings.clearance_m)
    cm = CollisionModel(robot, env, settings.clearance_m)
    home = configuration(file, "home.joints_deg", raw["home"]["joints_deg"], robot)
    check_configuration(file, "home.joints_deg", home, robot, cm)
    if not raw["welds"]:
        raise StationError(file, "welds", "the weld sequence is empty")
    tips = check_tip(file, robot, raw["tool"])
    names, qs, approaches = [], [], []
    exempt_cache: dict[tuple[str, ...], tuple[CollisionModel, ...]] = {}
    prev = home
    for i, w in enumerate(raw["welds"]):
        f = f"welds[{i}]"
        if w["name"] in names:
            raise StationError(file, f"{f}.name", f"duplicate weld name '{w['name']}'")
        if ("joints_deg" in w) == ("tcp" in w):
            raise StationError(file, f, "give exactly one of joints_deg and tcp")
        dist = (_approach_m(file, f"{f}.approach_mm", w["approach_mm"], cm.d_c, settings.allow_zero_approach)
                if "approach_mm" in w else settings.approach_m)
        if "joints_deg" in w:
            q = configuration(file, f"{f}.joints_deg", w["joints_deg"], robot)
            target = tcp_pose(robot, q)
        else:
            t = w["tcp"]
            if ("rpy_deg" in t) == ("normal" in t):
                raise StationError(file, f"{f}.tcp", "give exactly one of rpy_deg and normal")
            if "normal" in t and np.linalg.norm(t["normal"]) < 1e-9:
                raise StationError(file, f"{f}.tcp.normal", "is the zero vector")
            target = tcp_target(t)
        # The tip touches the part at the weld: exempt only against the bodies it touches, only with
        # an approach move (the last stretch of a straight line; a zero approach keeps d_c everywhere).
        touched = touched_bodies(robot, env, tips, target, cm.d_c) if dist > 0 else {}
        for body, d in touched.items():
            if d < -TOUCH_TOL_M:
                part = next(b for b in env if b.name == body)
                if "tcp" in w and "normal" in w["tcp"] and normal_into(part, w["tcp"]["xyz"], w["tcp"]["normal"]):
                    raise StationError(file, f"{f}.tcp.normal", f"points into {body}, not out of its surface: the tool "
                                                                "would come from inside the part",
                                       f"flip it to [{', '.join(f'{0.0 - x:g}' for x in w['tcp']['normal'])}]: the "
                                       "normal points from the surface towards the tool")
                raise StationError(file, f, f"the tool's tip penetrates {body} by {-d * 1000:.1f} mm at the weld",
                                   f"at most {TOUCH_TOL_M * 1000:.0f} mm: is the weld position on the part's surface?")
        key = tuple(sorted(touched))
        if key not in exempt_cache:  # most welds share their touched bodies: build each set's models once
            exempt_cache[key] = exempt_models(robot, env, cm.d_c, tips, touched) if key else (cm,)
        models = exempt_cache[key]
        if "tcp" in w:
            def accept(x, models=models, dist=dist):  # the weld, and its approach point with room to move
                return all(slack(m, x) >= 0 for m in models) and (dist == 0 or approach_room(robot, cm, x, dist))

            res = solve_ik(robot, target, prev, home, accept=accept, seed=i)
            if res.q is None and dist == 0 and (hit := touched_bodies(robot, env, tips, target, cm.d_c)):
                raise StationError(file, f"{f}.tcp", f"the tool's tip touches {', '.join(sorted(hit))} at the weld, "
                                                     "and with a zero approach nothing is exempt",
                                   f"give the weld an approach of more than {exempt_length(cm.d_c) * 1000:.0f} mm "
                                   "(approach_mm), or a position clear by d_c")
            if res.q is None and (near := tip_neighbours(robot, env, tips, target, cm.d_c, touched)):
                raise StationError(file, f"{f}.tcp", f"the tool's tip is {near[0][1] * 1000:.1f} mm from {near[0][0]} "
                                                     f"at the weld, within d_c = {cm.d_c * 1000:.1f} mm",
                                   "only the bodies the tip touches, and those behind them, are exempt")
            if res.q is None:
                hint = (f"best attempt {res.position_error_m * 1000:.1f} mm and "
                        f"{math.degrees(res.rotation_error_rad):.2f} deg off the target")
                far = float(np.linalg.norm(np.asarray(t["xyz"], float) - base.translation))
                if far > robot.reach_m:
                    hint += (f"; the target is {far:.3g} m from the robot base, beyond its reach of "
                             f"{robot.reach_m:.2f} m")
                    hint += ": is it in millimetres?" if far > UNIT_FACTOR * robot.reach_m else ""
                raise StationError(file, f"{f}.tcp", f"inverse kinematics failed: {res.reason}", hint)
            q = res.q
        for m in models:
            check_configuration(file, f"{f}", q, robot, m)
        q_app = q
        if dist > 0:
            q_app = solve_approach(file, f"{f}.approach_mm", robot, cm, q, dist)
            try:
                check_configuration(file, f"{f}.approach_mm", q_app, robot, cm)
            except StationError as e:
                raise StationError(file, e.field, f"at the approach point {dist * 1000:.0f} mm out: {e.reason}",
                                   e.hint) from None
        names.append(w["name"])
        qs.append(q)
        approaches.append(WeldApproach(dist, q_app, target.homogeneous.copy(), tuple(sorted(touched))))
        prev = q
    return Station(raw["name"], file, raw["description"], robot, tuple(env), home, tuple(names), tuple(qs),
                   settings, raw, tuple(approaches), tips, matrix)
