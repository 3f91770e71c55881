"""The approach points at the welds: the tool's tip, the exempt contact, the straight TCP lines' limits.

A stud or spot gun touches the part at the weld and nowhere else. Every weld
therefore gets an *approach point*: the weld's TCP pose moved back along the
tool axis by ``approach_m`` (along the outward surface normal, away from the
part), solved by inverse kinematics from the weld's configuration (the same
arm branch). The moves between welds run from one weld's approach point (its
depart point: the gun retracts along the line it came in on) to the next
weld's, with the whole tool, tip included, at clearance >= d_c. The short
moves in and out are straight TCP lines along the normal.

The tip and its contact:

* :func:`tip_bodies`: the tool's collision bodies that reach the TCP (within
  :data:`TIP_REACH_TOL_M`); a tool whose geometry stops short of its TCP is
  refused (:func:`check_tip`) unless the station says the TCP lies in free
  space on purpose (``tool.tcp_outside_geometry``).
* :func:`touched_bodies`: the cell bodies the tip touches at a weld (within
  :data:`TOUCH_TOL_M`) and those behind the touched surface (deeper along the
  tool axis than the weld point, e.g. the fixture under a panel), from the TCP
  pose alone (the tip is rigid with the TCP).
* :func:`exempt_models`: the collision models of the contact: every pair
  except (tip body, touched body), as two :class:`CollisionModel` s whose
  minimum is that clearance (the whole robot against the other cell bodies;
  the robot without its tip against the touched ones). Only the last
  :func:`exempt_length` = d_c + :data:`EXEMPT_MARGIN_M` of a move, measured
  along the normal from the weld, uses them; the rest of the move, like every
  segment, uses the full model.

A move (:func:`ecomotion.moves.weld.weld_moves`): the joint path is the straight joint-space line
between the approach and the weld configurations, bisected with IK points on
the TCP line until the TCP of every piece stays within :data:`LINE_TOL_M` and
its orientation within :data:`LINE_TOL_RAD` of the line (measured on samples
at most 0.5 mm apart); step (ii) times it at c_e = 0 (time-optimal under the
same limits); :func:`ecomotion.acceptance.verdict.judge` checks the limits densely and the
clearance certificate runs on the two time windows with their models.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from ..errors import StationError
from ..geometry.collision import CollisionModel
from ..geometry.kinematics import solve_ik, tcp_pose
from ..robot.robot import Robot

DEFAULT_APPROACH_M = 0.05  # stations that do not set settings.approach_mm
TIP_REACH_TOL_M = 1e-3  # the tool's collision geometry must come this close to the TCP
TOUCH_TOL_M = 1e-3  # a cell body this close to the tip at the weld is touched by it
EXEMPT_MARGIN_M = 5e-3  # the exempt stretch at the weld is d_c + this, along the normal
LINE_TOL_M = 5e-4  # TCP position off the straight line, at most
LINE_TOL_RAD = 1e-3  # TCP orientation off the weld's, at most (0.057 deg)
SAMPLE_SPACING_M = 5e-4  # TCP samples along a piece when the deviation is measured
MAX_PIECES = 64
APPROACH_ROOM_M = 1e-4  # a weld's IK solution is taken only if its approach point has d_c + 0.1 mm: the
# certificates of the segment and of the moves that end there need slack (they fail below 1e-5 m)
MOVES = ("approach", "depart")


# -- the tip -------------------------------------------------------------------------------
def _tcp_local(robot: Robot) -> pin.SE3:
    """The TCP frame in its parent joint's frame."""
    return robot.model.frames[robot.tcp_frame].placement


def _point_distance(geometry, placement: pin.SE3, point: np.ndarray) -> float:
    """coal distance from ``point`` to a geometry placed at ``placement`` (0 inside or on it)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = 1e-9
    dot = coal.Sphere(1e-9)
    d = coal.distance(geometry, coal.Transform3s(placement.rotation, placement.translation), dot,
                      coal.Transform3s(np.eye(3), np.asarray(point, float)), req, res)
    return max(float(d), 0.0)


def tool_gap(robot: Robot) -> list[tuple[str, float]]:
    """(tool body name, distance from the TCP [m]) of every tool collision body, nearest first."""
    tcp = _tcp_local(robot).translation
    out = [(g.name, _point_distance(g.geometry, g.placement, tcp))
           for g in robot.geometry.geometryObjects if g.name.startswith("tool/")]
    return sorted(out, key=lambda x: x[1])


def tip_bodies(robot: Robot) -> tuple[str, ...]:
    """Names (``tool/<name>``) of the tool bodies that reach the TCP."""
    return tuple(n for n, d in tool_gap(robot) if d <= TIP_REACH_TOL_M)


def check_tip(file: str, robot: Robot, tool: dict) -> tuple[str, ...]:
    """The tip bodies; refuses a tool whose collision geometry stops short of its TCP.

    With ``tool.tcp_outside_geometry: true`` the TCP may lie in free space (a laser focus, a
    camera's working point): no body touches at the welds then, and none is exempt."""
    tips = tip_bodies(robot)
    if tool.get("tcp_outside_geometry", False):
        return ()
    if not tips:
        gaps = tool_gap(robot)
        near = (f"the nearest body, '{gaps[0][0][5:]}', ends {gaps[0][1] * 1000:.1f} mm short of it"
                if gaps else "the tool has no collision bodies")
        raise StationError(file, "tool.collision", f"no collision body reaches the TCP: {near}",
                           f"model the tool to its tip (within {TIP_REACH_TOL_M * 1000:.0f} mm of tool.tcp), or set "
                           "tool.tcp_outside_geometry: true if the TCP lies in free space on purpose")
    return tips


# -- the contact at a weld -----------------------------------------------------------------
def _tip_world(robot: Robot, tip: str, T_tcp: pin.SE3) -> tuple[object, pin.SE3]:
    g = robot.geometry.geometryObjects[robot.geometry.getGeometryId(tip)]
    return g.geometry, T_tcp * _tcp_local(robot).inverse() * g.placement


def touched_bodies(robot: Robot, environment, tips: tuple[str, ...], T_tcp: pin.SE3,
                   d_c: float) -> dict[str, float]:
    """{cell body name: distance [m]} of the bodies the tip touches with the TCP at ``T_tcp``: within
    :data:`TOUCH_TOL_M` of a tip body (negative: penetrating by that much), and the bodies behind
    them, within d_c of the tip but nearest to it more than :data:`TOUCH_TOL_M` deeper along the
    tool axis than the weld point (under the part's surface, e.g. the fixture a panel lies on)."""
    out: dict[str, float] = {}
    req = coal.DistanceRequest()
    req.gjk_tolerance = 1e-9
    z, p0 = T_tcp.rotation[:, 2], T_tcp.translation
    for tip in tips:
        geom, M = _tip_world(robot, tip, T_tcp)
        tf = coal.Transform3s(M.rotation, M.translation)
        for b in environment:
            res = coal.DistanceResult()
            d = float(coal.distance(geom, tf, b.geometry, coal.Transform3s(b.placement.rotation,
                                                                            b.placement.translation), req, res))
            behind = d < d_c and float(z @ (np.asarray(res.getNearestPoint2()) - p0)) > TOUCH_TOL_M
            if d <= TOUCH_TOL_M or behind:
                out[b.name] = min(d, out.get(b.name, np.inf))
    return out


def normal_into(body, point, normal, depth: float = 0.01) -> bool:
    """Whether a weld's ``normal`` points into ``body`` rather than out of its surface: a point ``depth`` (10 mm)
    out along the normal from the weld lies inside the body, and the point as far the other way does not."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    probe = coal.Sphere(1e-4)
    req = coal.DistanceRequest()
    tf_b = coal.Transform3s(body.placement.rotation, body.placement.translation)

    def inside(x):
        return float(coal.distance(probe, coal.Transform3s(np.eye(3), np.asarray(x, float)), body.geometry, tf_b,
                                   req, coal.DistanceResult())) < 0

    p = np.asarray(point, float)
    return inside(p + depth * n) and not inside(p - depth * n)


def tip_neighbours(robot: Robot, environment, tips: tuple[str, ...], T_tcp: pin.SE3, d_c: float,
                   touched) -> list[tuple[str, float]]:
    """(cell body, distance [m]) of the untouched bodies within d_c of a tip body at ``T_tcp``, nearest
    first: no configuration of the arm can give such a weld its clearance."""
    req = coal.DistanceRequest()
    req.gjk_tolerance = 1e-9
    out = []
    for tip in tips:
        geom, M = _tip_world(robot, tip, T_tcp)
        tf = coal.Transform3s(M.rotation, M.translation)
        for b in environment:
            if b.name in touched:
                continue
            d = float(coal.distance(geom, tf, b.geometry, coal.Transform3s(b.placement.rotation, b.placement.translation),
                                    req, coal.DistanceResult()))
            if d < d_c:
                out.append((b.name, d))
    return sorted(out, key=lambda x: x[1])


def _without(robot: Robot, names: tuple[str, ...]) -> Robot:
    """The robot without the named collision bodies and without self-collision pairs."""
    gm = robot.geometry.copy()
    for n in names:
        gm.removeGeometryObject(n)
    link_of = tuple(lk for g, lk in zip(robot.geometry.geometryObjects, robot.link_of) if g.name not in names)
    return dataclasses.replace(robot, geometry=gm, link_of=link_of, self_pairs=())


def exempt_models(robot: Robot, environment, d_c: float, tips: tuple[str, ...],
                  touched) -> tuple[CollisionModel, ...]:
    """Collision models whose smallest clearance is that of every pair except (tip body, touched body).

    With nothing touched, the one full model. Otherwise the whole robot against the untouched cell
    bodies (self pairs included) and the robot without its tip bodies against the touched ones."""
    env = list(environment)
    touched = set(touched)
    if not touched or not tips:
        return (CollisionModel(robot, env, d_c),)
    rest = [b for b in env if b.name not in touched]
    hit = [b for b in env if b.name in touched]
    return CollisionModel(robot, rest, d_c), CollisionModel(_without(robot, tips), hit, d_c)


def exempt_length(d_c: float) -> float:
    """Length of the stretch at the weld, along the normal, where the tip may touch the part [m]."""
    return d_c + EXEMPT_MARGIN_M


def weld_height(robot: Robot, data, q, T_weld: pin.SE3) -> float:
    """The TCP's distance from the weld along the outward normal (-z of the weld's TCP frame) [m]."""
    pin.framesForwardKinematics(robot.model, data, q)
    p = data.oMf[robot.tcp_frame].translation
    return float(-(T_weld.rotation[:, 2] @ (p - T_weld.translation)))


def approach_pose(T_weld: pin.SE3, distance: float) -> pin.SE3:
    """The weld's TCP pose moved back along the tool axis (the tool's z points into the part)."""
    return T_weld * pin.SE3(np.eye(3), np.array([0.0, 0.0, -float(distance)]))


@dataclass(frozen=True)
class WeldApproach:
    """A weld's approach (and depart) point, as the station resolved it."""

    distance_m: float  # from the weld along the normal (0: none)
    q: np.ndarray  # approach/depart configuration [rad] (the weld's own when distance_m is 0)
    T_weld: np.ndarray  # TCP pose at the weld, 4x4 homogeneous
    touched: tuple[str, ...]  # cell bodies the tip touches at the weld (exempt in the last stretch)


def slack(cm: CollisionModel, q: np.ndarray) -> float:
    """``cm.slack(q)``, exactly, querying only the pairs whose bounding volumes can be the nearest
    (:class:`~ecomotion.geometry.collision.ClearanceTracker`): a cell of hundreds of bodies costs a few queries."""
    return cm.slack_of(cm.tracker().clearance(q))


def _approach_ik(robot: Robot, q_weld: np.ndarray, distance: float):
    return solve_ik(robot, approach_pose(tcp_pose(robot, q_weld), distance), q_weld, q_weld, n_random=0)


def solve_approach(file: str, field: str, robot: Robot, cm: CollisionModel, q_weld: np.ndarray,
                   distance: float) -> np.ndarray:
    """The approach configuration: IK from the weld's configuration (no other seed: the same branch),
    clearance >= d_c with the whole tool."""
    res = _approach_ik(robot, q_weld, distance)
    where = f"approach point {distance * 1000:.0f} mm out along the tool axis"
    if res.q is None:
        raise StationError(file, field, f"{where}: {res.reason}",
                           f"{res.position_error_m * 1000:.1f} mm off; a shorter approach_mm may be reachable")
    if slack(cm, res.q) < 0:
        c = cm.clearance(res.q)
        raise StationError(file, field, f"{where}: {c.pair[0]} and {c.pair[1]} are {c.phi * 1000:.1f} mm apart there",
                           f"d_c is {cm.d_c * 1000:.1f} mm")
    return res.q


def approach_room(robot: Robot, cm: CollisionModel, q_weld: np.ndarray, distance: float) -> bool:
    """Whether the weld configuration's approach point (same branch) keeps d_c + :data:`APPROACH_ROOM_M`."""
    res = _approach_ik(robot, q_weld, distance)
    return res.q is not None and slack(cm, res.q) >= APPROACH_ROOM_M


# -- the straight line ---------------------------------------------------------------------
