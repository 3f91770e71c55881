"""A checked station as data: its robot, cell, home and welds as configurations, and its settings.

:class:`Station` is what :func:`ecomotion.station.check.load_station` returns for a station file and
:func:`ecomotion.station.build.build_station` for a prepared record; :func:`segments` splits its cycle
into rest-to-rest moves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dynamics.objective import Objective
from ..geometry import selfcollision
from ..geometry.collision import CollisionModel
from ..robot.bodies import Body
from ..robot.robot import Robot
from ..sequencing.settings import GIVEN
from .approach import DEFAULT_APPROACH_M, WeldApproach
from .cycle import Segment, cycle_segments

#: settings.process of a station that gives none: no process or fixed time, no takt
NO_PROCESS = {"weld_times_s": [], "fixed_time_s": 0.0, "takt_s": None}


@dataclass(frozen=True)
class Settings:
    N: int
    clearance_m: float
    energy_weights: tuple[float, ...]
    planner: dict
    objective: str = "paper"  # "paper" (T + c_e int u^T u dt) or "electrical" (T + c_el E_el)
    electrical_weights: tuple[float, ...] = ()
    drives: dict = field(default_factory=dict)  # rotor_inertia, friction (bool), optional braking_recovery
    plant: dict = field(default_factory=dict)  # cycles_per_year, price_per_kwh, currency, co2_kg_per_kwh

    @property
    def weights(self) -> tuple[float, ...]:
        """The weights swept: c_e [1/(N^2 m^2)] (objective paper) or c_el [s/J] (objective electrical)."""
        return self.electrical_weights if self.objective == "electrical" else self.energy_weights

    @property
    def weight_name(self) -> str:
        return "c_el" if self.objective == "electrical" else "c_e"
    approach_m: float = DEFAULT_APPROACH_M  # approach and depart distance along the tool axis [m]
    allow_zero_approach: bool = False
    # the cycle besides the motions: weld_times_s (per weld, in weld order), fixed_time_s, takt_s (None: no takt)
    process: dict = field(default_factory=lambda: dict(NO_PROCESS))
    sequence: dict = field(default_factory=lambda: dict(GIVEN))  # the weld order (ecomotion.sequencing)
    torque_rate: dict = field(default_factory=dict)  # enabled, ramp_time_s, limits (ecomotion.dynamics.torque_rate)
    optimization: dict = field(default_factory=dict)  # step (iii)'s settings over the built-in ones
    tracking: dict = field(default_factory=dict)  # settings.tracking, checked (ecomotion.tracking.evaluate)

    @property
    def closed(self) -> bool:
        """The cycle returns home after the last weld (sequence.tour closed)."""
        return self.sequence.get("tour", "closed") == "closed"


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
    approaches: tuple[WeldApproach, ...] = ()  # per weld: its approach/depart point and the tip's contact
    tips: tuple[str, ...] = ()  # the tool bodies that reach the TCP (exempt against touched bodies at a weld)
    self_collision: selfcollision.SelfCollisionMatrix | None = None  # the derived self pairs and their evidence

    def objective(self, weight: float) -> Objective:
        """The objective of the station's settings at one weight of the sweep (c_e or c_el)."""
        return Objective.of(self.settings.objective, weight, self.robot.motors)

    def collision_model(self, clearance: float | None = None) -> CollisionModel:
        return CollisionModel(self.robot, list(self.environment),
                              self.settings.clearance_m if clearance is None else clearance)

def segments(station: Station) -> list[Segment]:
    """home -> weld 1 -> ... -> weld n -> home, as n + 1 independent rest-to-rest moves.

    A weld's end of a segment is its approach (= depart) point; the short moves between that point
    and the weld itself are the weld's approach and depart moves (:mod:`ecomotion.moves.weld`)."""
    ends = [a.q for a in station.approaches] if station.approaches else list(station.welds)
    return cycle_segments(station.home, station.weld_names, ends, station.settings.closed)
