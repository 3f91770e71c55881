"""A whole station, checked: robot, cell, home and the weld sequence resolved to configurations.

:func:`load_station` reads and validates the file (schema, then semantic
checks), solves every TCP-pose weld by inverse kinematics and checks every
configuration for limits, clearance and static torque. Any problem raises one
:class:`StationError` naming the file, the field and the reason, before any
job runs. :func:`segments` splits the sequence into rest-to-rest moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import selfcollision
from .collision import CollisionModel
from .errors import StationError
from .kinematics import solve_ik, tcp_target
from .model import (UNIT_FACTOR, Body, Robot, build_environment, build_robot, check_sizes, digest,
                    read_station_file, se3_from)

N_RANGE = (2, 500)
CLEARANCE_RANGE = (0.0, 0.5)
TIME_LIMIT_MAX_S = 3600.0  # planning time per segment; beyond it a segment that cannot be planned looks hung
SEED_MAX = 2**32 - 1  # OMPL's seed is an unsigned 32-bit integer
MAX_ENERGY_WEIGHTS = 50  # each weight is a job per segment and step


@dataclass(frozen=True)
class Settings:
    N: int
    clearance_m: float
    energy_weights: tuple[float, ...]
    planner: dict


@dataclass(frozen=True)
class Station:
    name: str
    file: str
    description: str
    robot: Robot
    environment: tuple[Body, ...]
    home: np.ndarray  # [rad]
    weld_names: tuple[str, ...]
    welds: tuple[np.ndarray, ...]  # [rad]
    settings: Settings
    raw: dict
    self_collision: selfcollision.SelfCollisionMatrix | None = None  # the derived self pairs and their evidence

    def collision_model(self, clearance: float | None = None) -> CollisionModel:
        return CollisionModel(self.robot, list(self.environment),
                              self.settings.clearance_m if clearance is None else clearance)

    @property
    def geometry_digest(self) -> str:
        """Digest of everything a segment's motion depends on besides its end points."""
        r = self.raw
        return digest(r["robot"], r["tool"], r["environment"], _file_digest(self.robot.urdf),
                      [_file_digest(Path(self.file).parent / e["file"]) for e in r["environment"] if e["type"] == "mesh"])


def _file_digest(path) -> str:
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


@dataclass(frozen=True)
class Segment:
    """One rest-to-rest move between two consecutive points of the cycle."""

    index: int
    start_name: str
    end_name: str
    q_start: np.ndarray
    q_end: np.ndarray

    @property
    def id(self) -> str:
        return f"seg{self.index:02d}"


def _settings(raw: dict) -> Settings:
    file = raw["_file"]
    s = raw["settings"]
    if not N_RANGE[0] <= s["N"] <= N_RANGE[1]:
        raise StationError(file, "settings.N", f"must be between {N_RANGE[0]} and {N_RANGE[1]}, got {s['N']}")
    dc = s["clearance_m"]
    if not CLEARANCE_RANGE[0] <= dc <= CLEARANCE_RANGE[1]:
        raise StationError(file, "settings.clearance_m",
                           f"must be between {CLEARANCE_RANGE[0]} and {CLEARANCE_RANGE[1]} m, got {dc}")
    ce = s["energy_weights"]
    if not ce:
        raise StationError(file, "settings.energy_weights", "is empty; give at least one weight, e.g. [1.0e-8]")
    for i, c in enumerate(ce):
        if not (math.isfinite(c) and c >= 0):
            raise StationError(file, f"settings.energy_weights[{i}]", f"must be zero or positive, got {c}")
    if len(ce) > MAX_ENERGY_WEIGHTS:
        raise StationError(file, "settings.energy_weights",
                           f"lists {len(ce)} weights, more than the {MAX_ENERGY_WEIGHTS} supported",
                           "each weight is two jobs per segment")
    if len(set(ce)) != len(ce):
        raise StationError(file, "settings.energy_weights", "lists a weight twice")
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
    return Settings(int(s["N"]), float(dc), tuple(float(c) for c in ce), dict(p))


def _config(file, field, values, robot: Robot) -> np.ndarray:
    """A station-file configuration (deg for revolute, m for prismatic joints) in rad and m, within limits."""
    if len(values) != robot.nq:
        units = ", ".join(f"{jn} [{robot.unit(k)}]" for k, jn in enumerate(robot.joint_names))
        raise StationError(file, field, f"has {len(values)} values, the robot has {robot.nq} joints", units)
    q = robot.from_station(values)
    for k, jn in enumerate(robot.joint_names):
        if not robot.q_lower[k] - 1e-12 <= q[k] <= robot.q_upper[k] + 1e-12:
            hint = "values of a prismatic joint are in metres" if robot.is_prismatic(k) else None
            raise StationError(file, f"{field}[{k}]",
                               f"{values[k]} {robot.unit(k)} is outside {jn}'s range {robot.show_range(k)}", hint)
    return q


def check_configuration(file: str, field: str, q: np.ndarray, robot: Robot, cm: CollisionModel) -> None:
    """Clearance and static torque of a configuration where the robot stands still."""
    c = cm.clearance(q)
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


def load_station(path: str | Path, overrides: dict | None = None) -> Station:
    """Load and check a station; ``overrides`` replace keys of its settings block (a scenario)."""
    raw = read_station_file(path)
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
    env = build_environment(raw, meshes)
    base = se3_from(raw["robot"]["base"]["xyz"], raw["robot"]["base"]["rpy_deg"])
    check_sizes(file, robot, env, base)
    # The self pairs derived for this robot, tool and d_c (cached by content). Issue 15's prepare_station
    # job is meant to derive them once and write them with the prepared station; until then each load
    # derives or reads them from the cache here, where the collision model is built.
    robot, matrix = selfcollision.with_derived_pairs(file, raw["robot"], robot, settings.clearance_m)
    cm = CollisionModel(robot, env, settings.clearance_m)
    home = _config(file, "home.joints_deg", raw["home"]["joints_deg"], robot)
    check_configuration(file, "home.joints_deg", home, robot, cm)
    if not raw["welds"]:
        raise StationError(file, "welds", "the weld sequence is empty")
    names, qs = [], []
    prev = home
    for i, w in enumerate(raw["welds"]):
        f = f"welds[{i}]"
        if w["name"] in names:
            raise StationError(file, f"{f}.name", f"duplicate weld name '{w['name']}'")
        if ("joints_deg" in w) == ("tcp" in w):
            raise StationError(file, f, "give exactly one of joints_deg and tcp")
        if "joints_deg" in w:
            q = _config(file, f"{f}.joints_deg", w["joints_deg"], robot)
        else:
            t = w["tcp"]
            if ("rpy_deg" in t) == ("normal" in t):
                raise StationError(file, f"{f}.tcp", "give exactly one of rpy_deg and normal")
            if "normal" in t and np.linalg.norm(t["normal"]) < 1e-9:
                raise StationError(file, f"{f}.tcp.normal", "is the zero vector")
            res = solve_ik(robot, tcp_target(t), prev, home, accept=lambda x: cm.slack(x) >= 0,
                           seed=i)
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
        check_configuration(file, f"{f}", q, robot, cm)
        names.append(w["name"])
        qs.append(q)
        prev = q
    return Station(raw["name"], file, raw["description"], robot, tuple(env), home, tuple(names), tuple(qs),
                   settings, raw, matrix)


def segments(station: Station) -> list[Segment]:
    """home -> weld 1 -> ... -> weld n -> home, as n + 1 independent rest-to-rest moves."""
    pts = [("home", station.home)] + list(zip(station.weld_names, station.welds)) + [("home", station.home)]
    return [Segment(i, a[0], b[0], a[1], b[1]) for i, (a, b) in enumerate(zip(pts[:-1], pts[1:]))]
