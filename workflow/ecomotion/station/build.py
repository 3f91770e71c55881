"""What the jobs build from the prepared records: a segment job's robot and cell, the whole station.

No inverse kinematics and no configuration checks: the robot and the cell are built from the
checked definition (:mod:`ecomotion.station.prepared`), the configurations taken as they were solved, and a
record whose files (URDF, meshes) changed since is refused.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import StationError
from .prepared import PreparedStation, cell_entry, file_digest, read_prepared


@dataclass(frozen=True)
class Cell:
    """The robot and the cell of a segment job, built from a cell record: what the steps use of a station."""

    name: str
    robot: object  # ecomotion.robot.robot.Robot
    environment: tuple
    clearance_m: float
    objective_kind: str = "paper"  # settings.objective: "paper" or "electrical"

    def objective(self, weight: float):
        """The objective at one weight of the sweep, as :meth:`ecomotion.station.station.Station.objective`."""
        from ..dynamics.objective import Objective

        return Objective.of(self.objective_kind, weight, self.robot.motors)

    def collision_model(self, clearance: float | None = None):
        from ..geometry.collision import CollisionModel

        return CollisionModel(self.robot, list(self.environment), self.clearance_m if clearance is None else clearance)


def _build(definition: dict, files: dict, where: str, clearance_m: float, drives: dict | None = None,
           torque_rate: dict | None = None):
    from ..geometry.selfcollision import with_derived_pairs
    from ..robot.robot import build_robot
    from .environment import build_environment

    for f, d in files.items():
        if not Path(f).is_file() or file_digest(f) != d:
            raise StationError(where, "(prepared)", f"{f} changed since the station was prepared",
                               "run the workflow again: it prepares the station anew")
    raw = json.loads(json.dumps(definition))
    # the drive model and the torque-rate limit of the job's params (a cell record has no settings)
    if drives is not None:
        raw.setdefault("settings", {})["drives"] = dict(drives)
    if torque_rate is not None:
        raw.setdefault("settings", {})["torque_rate"] = dict(torque_rate)
    meshes: dict = {}
    robot, _ = with_derived_pairs(where, raw["robot"], build_robot(raw, meshes), float(clearance_m))
    return raw, robot, tuple(build_environment(raw, meshes))


def load_cell(geometry: str, clearance_m: float, cache_dir: str | Path, drives: dict | None = None,
              objective: str = "paper", torque_rate: dict | None = None) -> Cell:
    """The robot and the cell of a segment job from the cell record of its geometry digest (which the
    Snakemake process wrote when it read the workflow): no inverse kinematics, no configuration checks.
    ``drives``, ``objective`` and ``torque_rate``: the station's settings.drives (resolved), settings.objective
    and settings.torque_rate (from the params; a planning job, which needs none of them, gives none)."""
    import logging
    import time

    t = time.perf_counter()
    entry = cell_entry(cache_dir, geometry)
    if not entry.is_file():
        raise StationError(str(entry), "(prepared)", "no cell record of this geometry",
                           "run the workflow again: the Snakemake process prepares the stations")
    d = json.loads(entry.read_text())
    raw, robot, env = _build(d["definition"], d["files"], raw_file(d["definition"]), clearance_m, drives, torque_rate)
    logging.getLogger("ecomotion").info("cell %s built from %s in %.3f s (no inverse kinematics)", geometry, entry,
                                        time.perf_counter() - t)
    return Cell(raw["name"], robot, env, float(clearance_m), objective)


def load_station_part(part: dict, cache_dir: str | Path):
    """The :class:`~ecomotion.station.station.Station` of a job that needs the whole station (the approach and
    depart moves, the figures, the export, a cell's coordination), from its params' ``part`` (the
    configurations as solved, the settings it uses: :func:`ecomotion.jobs.params.station_part`) and the cell
    record of its geometry. No inverse kinematics and no configuration checks."""
    import numpy as np

    from .approach import WeldApproach
    from .station import NO_PROCESS, Settings, Station

    s = part["settings"]
    cell = load_cell(part["geometry"], float(s["clearance_m"]), cache_dir, s["drives"], s["objective"],
                     s["torque_rate"])
    settings = Settings(int(s["N"]), float(s["clearance_m"]), (), {}, s["objective"], (), dict(s["drives"]), {},
                        float(s["approach_m"]), True, dict(part.get("process") or NO_PROCESS), dict(s["sequence"]),
                        dict(s["torque_rate"]))
    approaches = tuple(WeldApproach(float(a["distance_m"]), np.array(a["q"], float), np.array(a["T_weld"], float),
                                    tuple(a["touched"])) for a in part["approaches"])
    return Station(part["name"], part["file"], "", cell.robot, tuple(cell.environment), np.array(part["home"], float),
                   tuple(part["weld_names"]), tuple(np.array(q, float) for q in part["welds"]), settings, {},
                   approaches, tuple(part["tips"]))


def raw_file(definition: dict) -> str:
    return str(definition.get("_file", "(station)"))


def build_station(p: PreparedStation):
    """The :class:`~ecomotion.station.station.Station` of a prepared station: robot and cell built from its
    checked definition, configurations as solved. No inverse kinematics and no configuration checks;
    a file read by the station (URDF, mesh) that changed since it was prepared is refused."""
    import numpy as np

    from .station import NO_PROCESS, Settings, Station

    s = p.settings
    raw, robot, env = _build(p.definition, p.files, p.file, float(s["clearance_m"]), s.get("drives"),
                             s.get("torque_rate"))
    settings = Settings(int(s["N"]), float(s["clearance_m"]), tuple(float(c) for c in s["energy_weights"]),
                        dict(s["planner"]), s.get("objective", "paper"),
                        tuple(float(c) for c in s.get("electrical_weights", ())), dict(s.get("drives", {})),
                        dict(s.get("plant", {})), float(s.get("approach_m", 0.0)), bool(s.get("allow_zero_approach")),
                        dict(s.get("process") or NO_PROCESS), p.sequence, dict(s.get("torque_rate") or {}),
                        dict(s.get("optimization") or {}), dict(s.get("tracking") or {}))
    from .approach import WeldApproach

    approaches = tuple(WeldApproach(float(a["distance_m"]), np.array(a["q"], float), np.array(a["T_weld"], float),
                                    tuple(a["touched"])) for a in p.approaches)
    return Station(p.name, p.file, p.description, robot, tuple(env), np.array(p.home), p.weld_names,
                   tuple(np.array(q) for q in p.welds), settings, raw, approaches, tuple(p.tips))


def load_prepared(path: str | Path, geometry: str | None = None):
    """The station of a ``prepare_station`` output file (:func:`build_station` of :func:`read_prepared`).

    ``geometry``: the digest the job's params name; a record of another geometry is refused (the
    station changed after the job was made: run the workflow again).
    """
    import logging
    import time

    t = time.perf_counter()
    p = read_prepared(path)
    if geometry is not None and p.geometry_digest != geometry:
        raise StationError(p.file, "(prepared)", f"{path} has geometry {p.geometry_digest}, the job was made for "
                                                 f"{geometry}", "run the workflow again: it prepares the station anew")
    station = build_station(p)
    logging.getLogger("ecomotion").info("station %s built from %s in %.3f s (no inverse kinematics)", p.name, path,
                                        time.perf_counter() - t)
    return station
