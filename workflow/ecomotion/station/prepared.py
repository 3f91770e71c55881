"""The prepared station: a station checked once, as plain data that every other job loads without solving.

Checking a station (:func:`ecomotion.station.check.load_station`: the file, the robot, the cell, the
inverse kinematics of every TCP weld, the clearance and static torque of every configuration)
happens once per station content: :func:`prepared_station` looks the result up in a
content-addressed cache, ``results/.cache/stations/<key>.json``, whose key hashes the station
file's bytes, the scenario's overrides and the code that checks a station (:data:`CHECK_CODE`,
with the versions of the libraries it calls), and whose entry records the digests of the other
files the station reads (URDF, meshes); only on a miss (or a changed file) is the station
checked. The Snakemake master calls it at parse time (a bad station is refused before any job
runs, and the segment definitions become the jobs' params) and writes, besides the station's
record, a cell record ``results/.cache/cells/<geometry>.json`` keyed by the geometry digest alone
(robot, tool, environment: what a segment's motion depends on besides its end points). The
segment jobs build their robot and cell from the cell record of the digest in their params
(:func:`ecomotion.station.build.load_cell`), so editing a weld changes no file they read; the job ``prepare_station``
writes the station's record to ``results/<station>/<scenario>/prepare_station/station.json``, from
which the figure and export jobs build the whole station (:func:`ecomotion.station.build.load_prepared`). Either way the
robot and the cell are built from the checked definition and the configurations are taken as
they were solved.

Nothing in this module imports pinocchio or coal until a station is checked or built, so the
master reads a cached record with json and hashlib only.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from ..errors import EcomotionError, StationError
from .cycle import Segment, cycle_segments

FORMAT = 2  # of the JSON record; part of the cache key
PACKAGE_DIR = Path(__file__).resolve().parents[1]  # the ecomotion package
# Every module and data file whose change can change a station's verdict or its configurations.
# tests/unit/test_prepared.py checks that it covers every ecomotion module load_station imports.
CHECK_CODE = ("__init__.py", "errors.py", "messages.py",
              "dynamics/__init__.py", "dynamics/energy.py", "dynamics/friction.py", "dynamics/objective.py",
              "dynamics/torque_rate.py", "dynamics/trajectory.py",
              "sequencing/__init__.py", "sequencing/settings.py", "sequencing/tsp.py",
              "robot/__init__.py", "robot/bodies.py", "robot/builtin_robots.py", "robot/drives.py", "robot/hulls.py",
              "robot/joints.py", "robot/limits.py", "robot/robot.py", "robot/store.py", "robot/tool.py", "robot/urdf.py",
              "robot/robots",
              "geometry/__init__.py", "geometry/certificate.py", "geometry/collision.py", "geometry/kinematics.py",
              "geometry/selfcollision.py",
              "station/__init__.py", "station/approach.py", "station/cell.py", "station/check.py", "station/cycle.py",
              "station/environment.py", "station/parked.py", "station/prepared.py", "station/schema.py",
              "station/station.py", "station/yamlfile.py",
              "../schemas/station.schema.yaml")
CHECK_LIBRARIES = ("pin", "coal", "numpy", "PyYAML", "jsonschema", "trimesh")


def file_digest(path: str | Path) -> str:
    """sha256 of a file's bytes (16 hex digits)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def digest(*parts) -> str:
    """A stable short sha256 of JSON-serialisable parts."""
    s = json.dumps(parts, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(s.encode()).hexdigest()[:16]


_CODE_DIGEST: str | None = None


def code_digest() -> str:
    """Digest of :data:`CHECK_CODE` (file contents, recursively for folders) and the library versions."""
    global _CODE_DIGEST
    if _CODE_DIGEST is None:
        from importlib import metadata  # here: a job that reads a record (15 ms to import) needs no digest

        h = hashlib.sha256()
        for name in CHECK_CODE:
            p = (PACKAGE_DIR / name).resolve()
            files = sorted(f for f in p.rglob("*") if f.is_file() and "__pycache__" not in f.parts) \
                if p.is_dir() else [p]
            for f in files:
                h.update(str(f.relative_to(PACKAGE_DIR.parent)).encode())
                h.update(f.read_bytes())
        for lib in CHECK_LIBRARIES:
            try:
                h.update(f"{lib}=={metadata.version(lib)}".encode())
            except metadata.PackageNotFoundError:
                h.update(f"{lib} missing".encode())
        _CODE_DIGEST = h.hexdigest()[:16]
    return _CODE_DIGEST


def station_file(path: str | Path) -> Path:
    """The station's YAML file: ``<path>/station.yaml`` for a folder."""
    path = Path(path)
    return path / "station.yaml" if path.is_dir() else path


def cache_key(path: str | Path, overrides: dict | None = None, robot: str | None = None) -> str:
    """The content address of a station and scenario: the file's bytes, the overrides, the checking code
    (and, of a station with several robots, the robot's name)."""
    f = station_file(path)
    if not f.is_file():
        raise StationError(f, "(file)", "station file not found")
    parts = (FORMAT, file_digest(f), overrides or {}, code_digest())
    return digest(*parts) if robot is None else digest(*parts, robot)


@dataclass(frozen=True)
class PreparedStation:
    """A checked station and scenario as plain data (JSON): what the jobs need, solved once.

    ``definition`` is the station file as checked (schema defaults filled in, the scenario's
    overrides applied); the robot and the cell are built from it. ``home`` and ``welds`` are the
    configurations [rad, m] that the checks accepted (TCP welds solved by inverse kinematics).
    ``digests``: ``robot`` (robot section and URDF), ``tool`` (tool section and its meshes),
    ``environment`` (cell bodies and meshes) and ``geometry`` (the three: everything a segment's
    motion depends on besides its end points). ``files``: sha256 of every other file read.
    """

    key: str
    name: str
    file: str
    description: str
    overrides: dict
    definition: dict
    settings: dict  # N, clearance_m, energy_weights, planner, objective, electrical_weights, drives, plant, process
    joint_names: tuple[str, ...]
    home: tuple[float, ...]
    weld_names: tuple[str, ...]
    welds: tuple[tuple[float, ...], ...]
    digests: dict
    files: dict
    motors: dict | None
    qd_max: tuple[float, ...] = ()  # the robot's velocity limits [rad/s, m/s] (reports)
    # per weld: its approach (= depart) point as the check solved it: distance_m, q, T_weld (4x4 rows),
    # touched (cell bodies the tip touches); and the tool bodies that reach the TCP
    approaches: tuple[dict, ...] = ()
    tips: tuple[str, ...] = ()

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    @property
    def energy_weights(self) -> tuple[float, ...]:
        return tuple(float(c) for c in self.settings["energy_weights"])

    @property
    def weights(self) -> tuple[float, ...]:
        """The weights swept: c_e (objective paper) or c_el (objective electrical), as Settings.weights."""
        key = "electrical_weights" if self.settings.get("objective", "paper") == "electrical" else "energy_weights"
        return tuple(float(c) for c in self.settings[key])

    @property
    def robot(self) -> str | None:
        """Of one robot of a station with several (:mod:`ecomotion.station.cell`), its name; else None."""
        return self.definition.get("_robot")

    @property
    def geometry_digest(self) -> str:
        return self.digests["geometry"]

    @property
    def planning_digest(self) -> str:
        """What planning depends on of the robot, tool and cell (:func:`planning_digest`)."""
        return self.digests["planning"]

    def segment_ends(self) -> list:
        """Every weld's end of a segment: its approach (= depart) point, or the weld without approaches."""
        return [a["q"] for a in self.approaches] if self.approaches else list(self.welds)

    def segments(self) -> list[Segment]:
        """The cycle's segments in the file's order; a weld's end of a segment is its approach point."""
        return cycle_segments(self.home, self.weld_names, self.segment_ends(), self.sequence["tour"] == "closed")

    @property
    def sequence(self) -> dict:
        """settings.sequence as checked (the file's order, closed, for a record without one)."""
        from ..sequencing.settings import GIVEN

        return {**GIVEN, **self.settings.get("sequence", {})}

    def to_json(self) -> str:
        return json.dumps({"format": FORMAT, **asdict(self)}, indent=1, sort_keys=True) + "\n"

    @classmethod
    def from_json(cls, text: str) -> "PreparedStation":
        d = json.loads(text)
        if d.pop("format", None) != FORMAT:
            raise ValueError("not a prepared station of this version")
        return cls(key=d["key"], name=d["name"], file=d["file"], description=d["description"],
                   overrides=d["overrides"], definition=d["definition"], settings=d["settings"],
                   joint_names=tuple(d["joint_names"]), home=tuple(d["home"]), weld_names=tuple(d["weld_names"]),
                   welds=tuple(tuple(w) for w in d["welds"]), digests=d["digests"], files=d["files"],
                   motors=d["motors"], qd_max=tuple(d.get("qd_max", ())),
                   approaches=tuple(d.get("approaches", ())), tips=tuple(d.get("tips", ())))


def _where(path: str | Path) -> str:
    """A file as the record names it: relative to the working directory when inside it (so that a copy of
    the project with its results keeps valid records), else absolute."""
    p = Path(path).resolve()
    try:
        return str(p.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def _files_unchanged(files: dict) -> bool:
    return all(Path(p).is_file() and file_digest(p) == d for p, d in files.items())


def prepare(path: str | Path, overrides: dict | None = None, robot: str | None = None) -> PreparedStation:
    """Check a station (every check, the IK of every TCP weld) and return its prepared form; ``robot``:
    one robot of a station with several (:mod:`ecomotion.station.cell`)."""
    from .check import load_station

    station = load_station(path, overrides, robot)
    return from_station(station, cache_key(path, overrides, robot), overrides)


def from_station(station, key: str, overrides: dict | None = None) -> PreparedStation:
    """The prepared form of a checked :class:`~ecomotion.station.station.Station`."""
    raw = station.raw
    here = Path(station.file).parent
    urdf = _where(station.robot.urdf)
    tool_meshes = [_where(here / b["file"]) for b in raw["tool"]["collision"] if b["type"] == "mesh"]
    env_meshes = [_where(here / b["file"]) for b in raw["environment"] if b["type"] == "mesh"]
    parked = raw.get("parked_robots") or []  # other robots standing still (a station with several robots)
    for r in parked:
        env_meshes += [_where(here / b["file"]) for b in r["tool"]["collision"] if b["type"] == "mesh"]
        if r["robot"].get("urdf"):
            env_meshes.append(_where(here / r["robot"]["urdf"]))
    urdf_meshes = [_where(m) for m in station.robot.mesh_files]
    files = {p: file_digest(p) for p in [urdf, *urdf_meshes, *tool_meshes, *env_meshes]}
    digests = {"robot": digest(raw["robot"], files[urdf], [files[p] for p in urdf_meshes]),
               "tool": digest(raw["tool"], [files[p] for p in tool_meshes]),
               "environment": digest(raw["environment"], [files[p] for p in env_meshes])}
    if parked:  # (a one-robot station's digest as before)
        digests["environment"] = digest(digests["environment"], parked)
    digests["geometry"] = digest(digests["robot"], digests["tool"], digests["environment"])
    digests["planning"] = planning_digest(raw, urdf, [files[p] for p in urdf_meshes + tool_meshes + env_meshes])
    settings = station.settings
    motors = station.robot.motors.as_dict() if station.robot.motors is not None else None
    p = PreparedStation(
        key=key, name=station.name, file=station.file, description=station.description,
        overrides=dict(overrides or {}), definition=raw,
        settings={"N": settings.N, "clearance_m": settings.clearance_m, "energy_weights": list(settings.energy_weights),
                  "planner": dict(settings.planner), "objective": settings.objective,
                  "electrical_weights": list(settings.electrical_weights), "drives": dict(settings.drives),
                  "plant": dict(settings.plant), "approach_m": settings.approach_m,
                  "allow_zero_approach": settings.allow_zero_approach, "process": dict(settings.process),
                  "sequence": dict(settings.sequence), "torque_rate": dict(settings.torque_rate),
                  "optimization": dict(settings.optimization), "tracking": dict(settings.tracking),
                  "dynamics": station.robot.dynamics},
        joint_names=tuple(station.robot.joint_names), home=tuple(float(x) for x in station.home),
        weld_names=tuple(station.weld_names), welds=tuple(tuple(float(x) for x in q) for q in station.welds),
        digests=digests, files=files, motors=motors, qd_max=tuple(float(v) for v in station.robot.qd_max),
        approaches=tuple({"distance_m": float(a.distance_m), "q": [float(x) for x in a.q],
                          "T_weld": [[float(x) for x in row] for row in a.T_weld], "touched": list(a.touched)}
                         for a in station.approaches),
        tips=tuple(station.tips))
    # The record as every later reader sees it (sorted keys, lists): params made from a fresh check and
    # from the cache must be equal, for Snakemake compares them as written.
    return PreparedStation.from_json(p.to_json())


def cache_entry(cache_dir: str | Path, key: str) -> Path:
    return Path(cache_dir) / "stations" / f"{key}.json"


def cell_entry(cache_dir: str | Path, geometry: str) -> Path:
    return Path(cache_dir) / "cells" / f"{geometry}.json"


def cell_record(p: PreparedStation) -> str:
    """What the segment jobs build the robot and the cell from, keyed by the geometry digest alone:
    the robot, tool and environment sections as checked, and the digests of the files they read."""
    d = p.definition
    keep = {k: d[k] for k in ("robot", "tool", "environment", "_file", "name", "parked_robots") if k in d}
    return json.dumps({"format": FORMAT, "geometry": p.geometry_digest, "definition": keep, "files": p.files},
                      indent=1, sort_keys=True) + "\n"


#: the parts of a station's sections that planning (step i, purely geometric) does not read
_DYNAMICS_ONLY = {"robot": ("motors",), "tool": ("mass_kg", "com", "inertia_kgm2")}
_LIMIT_KEYS_OF_PLANNING = ("position_deg", "position_m")


def planning_digest(raw: dict, urdf: str | Path, mesh_digests: list) -> str:
    """The digest of what a segment's planning depends on besides its end points and settings: the robot,
    tool and cell sections without their dynamics (motors; the tool's mass, centre of mass and inertia;
    velocity and torque limits), the URDF's kinematics and collision geometry (:func:`urdf_geometry`) and
    the collision meshes. A change of the tool mass, a drive parameter or a velocity limit leaves it,
    and so the planning jobs, as they are."""
    robot = {k: v for k, v in raw["robot"].items() if k not in _DYNAMICS_ONLY["robot"]}
    robot["limits"] = {j: {k: v for k, v in lim.items() if k in _LIMIT_KEYS_OF_PLANNING}
                       for j, lim in (robot.get("limits") or {}).items()}
    tool = {k: v for k, v in raw["tool"].items() if k not in _DYNAMICS_ONLY["tool"]}
    parked = raw.get("parked_robots") or []
    return digest("planning", robot, urdf_geometry(urdf), tool, raw["environment"], parked, mesh_digests)


def urdf_geometry(urdf: str | Path) -> str:
    """A URDF's text without what planning does not read: inertial, visual and dynamics elements, and the
    velocity and effort of the joint limits (canonical XML)."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(Path(urdf).read_text(encoding="utf-8", errors="replace"))
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("inertial", "visual", "dynamics", "transmission", "gazebo"):
                parent.remove(child)
        if parent.tag == "limit":
            for attr in ("velocity", "effort"):
                parent.attrib.pop(attr, None)
    return ET.canonicalize(ET.tostring(root, encoding="unicode"), strip_text=True)


def cached(path: str | Path, overrides: dict | None, cache_dir: str | Path,
           robot: str | None = None) -> PreparedStation | None:
    """The cached prepared station, if its entry exists and the files it read are unchanged (its cell
    record is written again if it went missing)."""
    entry = cache_entry(cache_dir, cache_key(path, overrides, robot))
    if not entry.is_file():
        return None
    try:
        p = PreparedStation.from_json(entry.read_text())
    except (ValueError, KeyError, TypeError):  # a damaged or foreign entry is a miss
        return None
    if not _files_unchanged(p.files):
        return None
    if not (cell_entry(cache_dir, p.geometry_digest).is_file() and cell_entry(cache_dir, p.planning_digest).is_file()):
        store(p, cache_dir)
    return p


def store(p: PreparedStation, cache_dir: str | Path) -> Path:
    """Write a prepared station and its cell record into the cache (atomically); returns the entry's path."""
    from ..results.io import write_text

    entry = cache_entry(cache_dir, p.key)
    write_text(p.to_json(), entry)
    record = cell_record(p)
    write_text(record, cell_entry(cache_dir, p.geometry_digest))
    # the planning jobs read the same record by the planning digest: any geometry with that digest plans alike
    write_text(record, cell_entry(cache_dir, p.planning_digest))
    return entry


def prepared_station(path: str | Path, overrides: dict | None, cache_dir: str | Path,
                     write: bool = True, robot: str | None = None) -> PreparedStation:
    """The prepared station from the cache, else checked now (and cached, unless ``write`` is False)."""
    import logging

    p = cached(path, overrides, cache_dir, robot)
    if p is not None:
        logging.getLogger("ecomotion").info("station %s: prepared record %s from the cache", p.name, p.key)
        return p
    p = prepare(path, overrides, robot)
    logging.getLogger("ecomotion").info("station %s: checked now (inverse kinematics of its TCP welds)", p.name)
    if write:
        store(p, cache_dir)
    return p


class CheckFailed(Exception):
    """Checking a station raised an unexpected error (a bug, not a bad file): names the file."""

    def __init__(self, path, error: Exception):
        super().__init__(f"{path}: {type(error).__name__}: {error}")
        self.path, self.error = str(path), error


def prepared_stations(pairs, cache_dir: str | Path) -> dict:
    """``{(station, scenario): PreparedStation}`` for ``pairs`` of ((station, scenario), (path, overrides)),
    or (path, overrides, robot) for one robot of a station with several.

    Stations missing from the cache are checked; nothing is written until every station has
    passed, so a run refused for a bad station leaves no file behind. A bad station raises its
    :class:`StationError`; an unexpected error is raised as :class:`CheckFailed`.
    """
    out, fresh = {}, []
    for key, (path, overrides, *robot) in pairs:
        robot = robot[0] if robot else None
        try:
            p = cached(path, overrides, cache_dir, robot)
            if p is None:
                p = prepare(path, overrides, robot)
                fresh.append(p)
        except EcomotionError:
            raise
        except Exception as e:
            raise CheckFailed(path, e) from e
        out[key] = p
    for p in fresh:
        store(p, cache_dir)
    return out


def write_prepared(p: PreparedStation, path: str | Path) -> None:
    from ..results.io import write_text

    write_text(p.to_json(), path)


def read_prepared(path: str | Path) -> PreparedStation:
    return PreparedStation.from_json(Path(path).read_text())
