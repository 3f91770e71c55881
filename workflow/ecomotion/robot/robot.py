"""The robot of a station: a built-in or URDF model as pinocchio model and collision geometry.

With its joint kinds, limits, base pose, locked joints and tool.

:func:`build_robot` does it in steps with one job each (load the URDF, check the joint kinds, set the
limits, place the base, lock joints, check the chain and the inertias, attach the tool, list the
self-collision pairs); each refuses what it cannot use with a one-line
:class:`~ecomotion.errors.StationError`. Joint values in a station file are degrees for a revolute
joint and metres for a prismatic one (a linear track or gantry axis); inside, q is in radians and
metres, and :class:`Robot` converts and prints them.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..dynamics.energy import Motors
from ..dynamics.friction import Friction
from ..errors import StationError
from ..messages import captured_stderr, first_error
from . import hulls, tool
from .bodies import Body, se3_from
from .builtin_robots import BUILTIN_ROBOTS
from .drives import apply_drives, resolve_drives, robot_motors
from .joints import joint_kind
from .limits import LOCK_KEYS, kind_name, set_limits
from ..dynamics.torque_rate import TorqueRateLimit
from .urdf import read_urdf

TOOL_LINK = "tool"


@dataclass(frozen=True)
class Robot:
    """The robot with its tool: dynamics model, collision bodies and limits.

    ``model`` includes the tool's inertia on the last link and a frame "tcp";
    the base pose is applied to the first joint, so the model's world is the
    station frame. ``geometry`` holds the links' and the tool's collision
    bodies (pinocchio GeometryModel over coal shapes); ``link_of`` maps each
    geometry object to its link name ("tool" for the tool's bodies).
    Configurations are in radians (revolute joints) and metres (prismatic
    joints, flagged in ``prismatic``); velocities per second; efforts in Nm
    and N.
    """

    name: str
    model: pin.Model
    geometry: pin.GeometryModel
    link_of: tuple[str, ...]
    joint_names: tuple[str, ...]
    q_lower: np.ndarray  # [rad] or [m]
    q_upper: np.ndarray  # [rad] or [m]
    qd_max: np.ndarray  # [rad/s] or [m/s]
    u_max: np.ndarray  # [Nm] or [N]
    tcp_frame: int
    self_pairs: tuple[tuple[str, str], ...]
    urdf: str
    tool_bodies: tuple[Body, ...]
    motors: Motors | None = None  # motor and gearbox data of the moving joints (None: not given)
    prismatic: tuple[bool, ...] = ()  # per joint: a linear axis (q in metres); () means all revolute
    reach_m: float = math.inf  # bound over all configurations of any robot point's distance from the base [m]
    friction: Friction | None = None  # joint friction in the dynamics (settings.drives.friction), None: off
    flange: str = "tool0"  # the frame the tool is mounted on
    covers: tuple = ()  # (geometry object name, hulls.Cover) of every link mesh replaced by its convex cover
    torque_rate: TorqueRateLimit | None = None  # the drives' torque-rate limit (settings.torque_rate), None: off
    drives: dict = field(default_factory=dict)  # settings.drives as applied (every switch a bool)
    mesh_files: tuple[str, ...] = ()  # the URDF's collision mesh files, resolved
    packages: tuple[tuple[str, str], ...] = ()  # robot.packages as resolved: package name -> folder

    @property
    def dynamics(self) -> str:
        """Which dynamics the robot's motions are computed with, in words (tables and reports)."""
        parts = ["drive model" if self.drives.get("rotor_inertia") or self.drives.get("friction") else "rigid body"]
        if self.drives.get("rotor_inertia") or self.drives.get("friction"):
            parts[0] += " (" + ", ".join(n for k, n in (("rotor_inertia", "rotor inertia"), ("friction", "friction"))
                                          if self.drives.get(k)) + ")"
        if self.torque_rate is not None:
            parts.append("torque rate" + (f" ramp {self.torque_rate.ramp_time_s:g} s" if self.torque_rate.ramp_time_s
                                          else " limited"))
        return ", ".join(parts)

    @property
    def nq(self) -> int:
        return self.model.nq

    def is_prismatic(self, k: int) -> bool:
        return bool(self.prismatic and self.prismatic[k])

    def unit(self, k: int) -> str:
        """Unit of joint k's values in station files and messages: 'deg' or 'm'."""
        return "m" if self.is_prismatic(k) else "deg"

    def effort_unit(self, k: int) -> str:
        return "N" if self.is_prismatic(k) else "Nm"

    def from_station(self, values) -> np.ndarray:
        """A configuration as a station file writes it (deg for revolute, m for prismatic joints) in rad and m."""
        q = np.asarray(values, float).copy()
        rev = ~np.array([self.is_prismatic(k) for k in range(len(q))], bool)
        q[rev] = np.radians(q[rev])
        return q

    def show_range(self, k: int) -> str:
        """Joint k's position range as a station file writes it, with its unit."""
        if self.is_prismatic(k):
            return f"[{self.q_lower[k]:.3f}, {self.q_upper[k]:.3f}] m"
        return f"[{math.degrees(self.q_lower[k]):.1f}, {math.degrees(self.q_upper[k]):.1f}] deg"


def configuration(file, field, values, robot: Robot) -> np.ndarray:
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


@dataclass(frozen=True)
class _Source:
    """Where a robot comes from: its name, URDF, the station field naming it, default self pairs."""

    name: str
    urdf: Path
    field: str
    default_pairs: list | None
    motors: Path | None
    flange: str = "tool0"
    packages: tuple[tuple[str, Path], ...] = ()  # robot.packages: package name -> folder


def build_robot(raw: dict, meshes: dict | None = None) -> Robot:
    """The robot of a station: URDF, joint kinds, limits, base pose, locked joints, tool, self pairs.
    ``meshes``: the station's mesh cache (see _load_mesh), shared with build_environment."""
    file = raw["_file"]
    r = raw["robot"]
    src = _robot_source(file, r)
    model, geom, covers, mesh_files = _load_urdf(file, src, r.get("hull_tolerance_m", hulls.TOLERANCE_M))
    prismatic = _joint_kinds(file, src, model)
    joint_names = tuple(model.names[1:])
    motors = robot_motors(file, r, src.motors, model.nq)
    set_limits(file, r, model, joint_names, prismatic)
    tool_bodies = tool.tool_bodies(file, raw["tool"], {} if meshes is None else meshes)
    flange_id = _flange(file, src, model, r)
    reach = tool.check_tool_reach(file, raw["tool"], model, geom, flange_id, tool_bodies)
    _place_base(model, geom, se3_from(r["base"]["xyz"], r["base"]["rpy_deg"]))
    model, geom, motors = _lock_joints(file, r, model, geom, joint_names, prismatic, motors)
    _check_serial(file, src, model, bool(r["locked_joints_deg"] or r.get("locked_joints_m")))
    _check_inertias(file, src, model)
    drives = resolve_drives(raw.get("settings", {}).get("drives", {}), motors)
    motors, friction = apply_drives(file, drives, model, motors)
    tcp_frame = tool.attach_tool(file, raw["tool"], model, geom, tool_bodies, model.frames[flange_id].name)
    link_of, pairs = _self_pairs(file, r, model, geom, src.default_pairs)
    prismatic = tuple(joint_kind(model, j) == "prismatic" for j in range(1, model.njoints))
    rate = torque_rate_limit(file, raw.get("settings", {}).get("torque_rate"), model.effortLimit)
    return Robot(src.name, model, geom, link_of, tuple(model.names[1:]), model.lowerPositionLimit.copy(),
                 model.upperPositionLimit.copy(), model.velocityLimit.copy(), model.effortLimit.copy(), tcp_frame,
                 pairs, str(src.urdf), tool_bodies, motors, prismatic, reach, friction, model.frames[flange_id].name,
                 tuple(covers.items()), rate, drives, tuple(str(m) for m in mesh_files),
                 tuple((n, str(p)) for n, p in src.packages))


def torque_rate_limit(file, spec: dict | None, u_max) -> TorqueRateLimit | None:
    """settings.torque_rate as the robot's limit: rho = u_max / ramp_time_s per joint, or the joints' own
    ``limits`` [Nm/s]; None when off (``enabled: false`` or no setting)."""
    if not spec or not spec.get("enabled", True):
        return None
    u_max = np.asarray(u_max, float)
    if spec.get("limits") is not None:
        lim = np.asarray(spec["limits"], float)
        if lim.shape != u_max.shape:
            raise StationError(file, "settings.torque_rate.limits",
                               f"has {lim.size} values, the robot has {u_max.size} moving joints")
        return TorqueRateLimit(lim)
    return TorqueRateLimit.from_ramp(u_max, float(spec.get("ramp_time_s", 0.1)))


def robot_urdf(file, r: dict) -> tuple[Path, tuple[tuple[str, str], ...]]:
    """The URDF file of a station's ``robot`` section and its ``robot.packages`` (name, folder), resolved."""
    src = _robot_source(file, r)
    return src.urdf, tuple((n, str(p)) for n, p in src.packages)


def _robot_source(file, r: dict) -> _Source:
    if ("model" in r) == ("urdf" in r):
        raise StationError(file, "robot", "give exactly one of 'model' (built-in name) and 'urdf' (a path)")
    if "model" in r:
        if r["model"] not in BUILTIN_ROBOTS:
            import difflib  # only for a bad name (a job that reads good input does not load it)

            close = difflib.get_close_matches(r["model"], BUILTIN_ROBOTS, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"built-in robots: {', '.join(BUILTIN_ROBOTS)}"
            raise StationError(file, "robot.model", f"unknown built-in robot '{r['model']}'", hint)
        b = BUILTIN_ROBOTS[r["model"]]
        urdf = Path(b["urdf"]() if callable(b["urdf"]) else b["urdf"])
        if not urdf.is_file():
            raise StationError(file, "robot.model", f"the built-in robot '{r['model']}' needs its URDF at {urdf}",
                               "pip install the project again: example-robot-data is one of its dependencies")
        return _Source(r["model"], urdf, "robot.model", b["self_collision_pairs"], b["motors"], b["flange"],
                       _packages(file, r))
    urdf = (Path(file).parent / r["urdf"]).resolve()
    if not urdf.is_file():
        raise StationError(file, "robot.urdf", f"URDF file not found: {urdf}")
    return _Source(urdf.stem, urdf, "robot.urdf", None, None, "tool0", _packages(file, r))


def _packages(file, r: dict) -> tuple[tuple[str, Path], ...]:
    """robot.packages: package name -> folder (relative to the station file), each folder existing."""
    out = []
    for name, folder in r.get("packages", {}).items():
        path = (Path(file).parent / folder).resolve()
        if not path.is_dir():
            raise StationError(file, f"robot.packages.{name}", f"folder not found: {path}")
        out.append((name, path))
    return tuple(out)


def _load_urdf(file, src: _Source, tolerance: float) -> tuple[pin.Model, pin.GeometryModel, dict, tuple]:
    """pinocchio's model and collision geometry of the URDF, its mesh URIs resolved as ROS tools do
    (:mod:`ecomotion.robot.urdf`) and every mesh replaced by its convex cover (:mod:`ecomotion.robot.hulls`);
    urdfdom's error lines become one line. Also returns the resolved mesh files."""
    text = read_urdf(file, src.field, src.urdf, dict(src.packages))
    captured: list[str] = []
    try:
        with captured_stderr(captured):
            model = pin.buildModelFromXML(text.xml)
            geom = pin.buildGeomFromUrdfString(model, text.xml, pin.GeometryType.COLLISION,
                                               package_dirs=[str(src.urdf.parent)])
    except (RuntimeError, ValueError) as e:
        raise StationError(file, src.field,
                           f"URDF {src.urdf.name} does not parse: {first_error(captured, e)}") from None
    if model.njoints < 2:
        raise StationError(file, src.field, f"URDF {src.urdf.name} has no movable joints")
    if not (isinstance(tolerance, (int, float)) and 0 < tolerance <= 1):
        raise StationError(file, "robot.hull_tolerance_m", f"must be in (0, 1] m, got {tolerance!r}")
    geom, covers = hulls.cover_meshes(geom, float(tolerance))
    return model, geom, covers, text.meshes


def _urdf_joints(src: _Source) -> dict[str, ET.Element]:
    try:
        return {j.get("name"): j for j in ET.parse(src.urdf).getroot().iter("joint")}
    except ET.ParseError:  # pinocchio read it, so this does not happen; without the XML, names suffice
        return {}


def _joint_kinds(file, src: _Source, model: pin.Model) -> tuple[bool, ...]:
    """Per joint: prismatic? Anything but 1-dof revolute and prismatic joints is refused, by name."""
    xml = _urdf_joints(src)
    out = []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        el = xml.get(name)
        urdf_type = el.get("type") if el is not None else None
        kind = joint_kind(model, jid)
        where = f"URDF {src.urdf.name}: joint '{name}'"
        if urdf_type == "continuous" or kind.startswith(("JointModelRUB", "JointModelRevoluteUnbounded")):
            raise StationError(file, src.field, f"{where} is continuous (unbounded rotation), which the planner "
                                                "and the position limits cannot handle",
                               'make it type="revolute" with <limit lower=... upper=... effort=... velocity=...> '
                               "in the URDF")
        if kind not in ("revolute", "prismatic"):
            raise StationError(file, src.field, f"{where} is {urdf_type or kind}: only revolute and prismatic joints "
                                                "are supported")
        if el is not None and el.find("mimic") is not None:
            raise StationError(file, src.field, f"{where} mimics joint '{el.find('mimic').get('joint')}': "
                                                "mimic joints are not supported",
                               "remove the <mimic> element, so that the joint moves on its own, or lock the joint")
        out.append(kind == "prismatic")
    return tuple(out)


def _place_base(model: pin.Model, geom: pin.GeometryModel, base: pin.SE3) -> None:
    """The world of the model becomes the station frame."""
    for jid in range(1, model.njoints):
        if model.parents[jid] == 0:
            model.jointPlacements[jid] = base * model.jointPlacements[jid]
    for f in model.frames:
        if f.parentJoint == 0 and f.name != "universe":
            f.placement = base * f.placement
    for g in geom.geometryObjects:
        if g.parentJoint == 0:
            g.placement = base * g.placement


def _lock_joints(file, r: dict, model, geom, joint_names, prismatic, motors):
    """A reduced model in which only the joints not locked move (locked values: deg or m by kind)."""
    locks = [(key, jname, val) for key in LOCK_KEYS.values() for jname, val in r.get(key, {}).items()]
    if not locks:
        return model, geom, motors
    q_ref = pin.neutral(model)
    ids = []
    for key, jname, val in locks:
        lf = f"robot.{key}.{jname}"
        if jname not in joint_names:
            raise StationError(file, lf, f"the robot has no joint '{jname}'",
                               f"the robot's joints: {', '.join(joint_names)}")
        k = joint_names.index(jname)
        kind = "prismatic" if prismatic[k] else "revolute"
        if key != LOCK_KEYS[kind]:
            raise StationError(file, lf, f"{jname} is a {kind_name(kind)}",
                               f"lock it in robot.{LOCK_KEYS[kind]}, in {'metres' if prismatic[k] else 'degrees'}")
        jid = model.getJointId(jname)
        if jid in ids:
            raise StationError(file, lf, f"{jname} is locked twice")
        x = float(val) if prismatic[k] else math.radians(val)
        lo, hi = model.lowerPositionLimit[k], model.upperPositionLimit[k]
        if not lo <= x <= hi:
            unit, show = ("m", float) if prismatic[k] else ("deg", math.degrees)
            raise StationError(file, lf, f"{val} {unit} is outside the joint's range "
                                         f"[{show(lo):.6g}, {show(hi):.6g}] {unit}")
        q_ref[k] = x
        ids.append(jid)
    if len(ids) >= len(joint_names):
        raise StationError(file, "robot.locked_joints_deg", "locks every joint; at least one must move")
    reduced, rgeom = pin.buildReducedModel(model, geom, sorted(ids), q_ref)
    if motors is not None:  # keep the motors of the moving joints
        motors = motors.select([joint_names.index(jn) for jn in reduced.names[1:]])
    return reduced, rgeom, motors


def _body_name(model: pin.Model, jid: int) -> str:
    """The link that joint jid moves (the root link for 0)."""
    for f in model.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint == jid:
            return f.name
    return model.names[jid]


def _check_serial(file, src: _Source, model: pin.Model, locked: bool) -> None:
    """The motion bound and the planner assume one serial chain of moving joints."""
    children: dict[int, list[int]] = {}
    for jid in range(1, model.njoints):
        children.setdefault(model.parents[jid], []).append(jid)
    for parent, kids in sorted(children.items()):
        if len(kids) > 1:
            names = " and ".join(f"'{model.names[j]}'" for j in kids)
            hint = "lock the joints of every branch but one with robot.locked_joints_deg"
            raise StationError(file, src.field, f"URDF {src.urdf.name}: the kinematic tree branches at link "
                                                f"'{_body_name(model, parent)}' into joints {names}; only a serial "
                                                "chain of moving joints is supported",
                               hint + (" (the locked joints leave it branched)" if locked else ""))


def _check_inertias(file, src: _Source, model: pin.Model) -> None:
    """Every moving link has a positive mass and a physical inertia (the torques and energy need them)."""
    for jid in range(1, model.njoints):
        inertia = model.inertias[jid]
        m, com, I = float(inertia.mass), np.asarray(inertia.lever), np.asarray(inertia.inertia)
        where = f"URDF {src.urdf.name}: link '{_body_name(model, jid)}' (moved by {model.names[jid]})"
        if m == 0.0:
            raise StationError(file, src.field, f"{where} has no mass (no <inertial>, or mass 0)",
                               "every moving link needs its mass and inertia for the torques and the energy")
        if not (math.isfinite(m) and m > 0):
            raise StationError(file, src.field, f"{where} has mass {m:g} kg; a mass must be positive")
        if not (np.isfinite(com).all() and np.isfinite(I).all()):
            raise StationError(file, src.field, f"{where} has a centre of mass or inertia that is not finite")
        if not _physical_inertia(I):
            raise StationError(file, src.field,
                               f"{where} has an inertia that is not physical (principal moments "
                               f"{', '.join(f'{x:.4g}' for x in np.linalg.eigvalsh(I))} kg m^2)",
                               "the moments must be >= 0 and each at most the sum of the other two")


def _physical_inertia(I: np.ndarray) -> bool:
    """Positive semidefinite and the triangle inequality of the principal moments (to rounding)."""
    ev = np.linalg.eigvalsh(0.5 * (I + I.T))
    tol = 1e-9 * max(1.0, float(np.abs(ev).max()))
    return bool(ev[0] >= -tol and ev[0] + ev[1] >= ev[2] - tol)


def _flange(file, src: _Source, model: pin.Model, r: dict) -> int:
    """The frame the tool is mounted on: robot.flange, else the robot's own (tool0 for a URDF)."""
    name = r.get("flange", src.flange)
    frames = [f.name for f in model.frames if f.name != "universe"]
    if name not in frames:
        import difflib

        close = difflib.get_close_matches(name, frames, n=1)
        hint = f"did you mean '{close[0]}'?" if close else "name the frame the tool is mounted on in robot.flange"
        raise StationError(file, "robot.flange" if "flange" in r else src.field,
                           f"URDF {src.urdf.name} has no flange frame '{name}'", hint)
    return model.getFrameId(name)


def _self_pairs(file, r: dict, model, geom, default_pairs) -> tuple[tuple[str, ...], tuple[tuple[str, str], ...]]:
    """The link of every geometry object and the link pairs checked for self collision."""
    link_of = []
    for g in geom.geometryObjects:
        link_of.append(TOOL_LINK if g.name.startswith("tool/") else model.frames[g.parentFrame].name)
    links = set(link_of)
    pairs = r.get("self_collision_pairs", default_pairs)
    if pairs is None:  # a URDF: every pair of bodies two or more joints apart
        pj = {ln: max(g.parentJoint for g, l2 in zip(geom.geometryObjects, link_of) if l2 == ln) for ln in links}
        pairs = [[a, b] for a in sorted(links) for b in sorted(links) if a < b and abs(pj[a] - pj[b]) >= 2]
    for i, (a, b) in enumerate(pairs):
        for x in (a, b):
            if x not in links:
                raise StationError(file, f"robot.self_collision_pairs[{i}]", f"no link '{x}' with collision geometry",
                                   f"links: {', '.join(sorted(links))}")
    return tuple(link_of), tuple((a, b) for a, b in pairs)
