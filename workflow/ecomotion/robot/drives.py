"""The robot's drives: its motor data and the drive model a station switches on.

The motor data is robot.motors over the built-in defaults; the drive model (settings.drives) is the
rotor inertia as pinocchio's armature and the joint friction."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..dynamics.energy import DRIVE_KEYS, Motors
from ..dynamics.friction import Friction
from ..errors import StationError


def robot_motors(file, r: dict, default_file, n: int) -> Motors | None:
    """robot.motors over the built-in robot's defaults; None if a key has no value (a URDF without motors)."""
    spec = _motor_file(default_file) if default_file is not None else {}
    spec |= r.get("motors", {})
    keys = ("gear_ratio", "torque_constant_nm_a", "resistance_ohm")
    if not all(k in spec for k in keys):
        return None
    for k in keys + DRIVE_KEYS:
        if k in spec and len(spec[k]) != n:
            raise StationError(file, f"robot.motors.{k}", f"has {len(spec[k])} values, the robot has {n} joints")
    return Motors(*(spec[k] for k in keys), spec.get("braking_recovery", False), spec.get("recovery_efficiency", 1.0),
                  **{k: spec[k] for k in DRIVE_KEYS if k in spec})


def _motor_file(path) -> dict:
    """A built-in robot's motor data file as YAML reads it, kept in the store (:mod:`ecomotion.robot.store`)
    as JSON by the file's bytes: every job that builds the robot reads it, and importing and running PyYAML's
    parser costs such a job about 0.015 s of CPU."""
    from . import store

    key = store.key_of("motor data", store.file_digest(path))
    spec = store.load_json("motor_data", key)
    if spec is None:
        import yaml

        with open(path) as f:
            spec = yaml.safe_load(f)
        store.save_json("motor_data", key, spec)
    return dict(spec)


# settings.drives switch -> the robot.motors keys it needs
DRIVE_SWITCHES = {"rotor_inertia": ("rotor_inertia_kgm2",),
                  "friction": ("viscous_friction_nms_rad", "coulomb_friction_nm")}


def resolve_drives(drives: dict, motors: Motors | None) -> dict:
    """settings.drives with every switch a bool: ``auto`` (the default) is on where the robot's motor data
    has the switch's keys (the built-in IRB 6640), off where it has not (a URDF robot without motors);
    braking_recovery is kept only where it is given."""
    out = {}
    for switch, keys in DRIVE_SWITCHES.items():
        v = drives.get(switch, AUTO)
        if v == AUTO:
            v = motors is not None and all(motors.has(k) for k in keys)
        out[switch] = bool(v)
    if drives.get("braking_recovery") is not None:
        out["braking_recovery"] = bool(drives["braking_recovery"])
    return out


#: the default of settings.drives' switches: on where the robot has the motor data
AUTO = "auto"


def apply_drives(file, drives: dict, model: pin.Model, motors: Motors | None) -> tuple[Motors | None, Friction | None]:
    """settings.drives (resolved: :func:`resolve_drives`) applied to the (reduced) model: the rotor inertia
    as pinocchio's armature (k_g^2 J_m), the friction model, and a scenario's braking_recovery over the
    robot's own."""
    for switch, keys in DRIVE_SWITCHES.items():
        if not drives.get(switch, False):
            continue
        if motors is None:
            raise StationError(file, f"settings.drives.{switch}", "is on, but the robot has no motor data",
                               "give robot.motors (gear_ratio, torque_constant_nm_a, resistance_ohm and "
                               + ", ".join(keys) + ")")
        missing = [k for k in keys if not motors.has(k)]
        if missing:
            raise StationError(file, f"settings.drives.{switch}", "is on, but robot.motors gives no "
                                                                  + " and no ".join(missing))
    recovery = drives.get("braking_recovery")
    if recovery is not None:
        if motors is None:
            raise StationError(file, "settings.drives.braking_recovery", "is set, but the robot has no motor data")
        motors = Motors(**{**motors.as_dict(), "braking_recovery": bool(recovery)})
    if drives.get("rotor_inertia", False):
        model.armature = np.asarray(motors.armature(), float).copy()
    friction = motors.friction() if drives.get("friction", False) else None
    return motors, friction
