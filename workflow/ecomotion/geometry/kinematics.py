"""TCP poses and inverse kinematics (pinocchio).

IK is damped least squares on the SE(3) log error of the TCP frame, started
from several seeds: the previous weld's configuration first (to stay on its
arm branch), then the home configuration, then seeded random configurations.
Among the converged solutions within the joint limits, the one closest to the
previous weld (joint-space distance) wins; a caller-supplied filter (collision)
can reject candidates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..robot.robot import Robot


def tcp_target(spec: dict) -> pin.SE3:
    """The TCP target of a weld's ``tcp`` entry (rpy_deg or normal + spin_deg)."""
    p = np.asarray(spec["xyz"], float)
    if "rpy_deg" in spec:
        return pin.SE3(pin.rpy.rpyToMatrix(*np.radians(spec["rpy_deg"])), p)
    n = np.asarray(spec["normal"], float)
    z = -n / np.linalg.norm(n)
    ref = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = ref - z * (ref @ z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R0 = np.column_stack([x, y, z])
    s = np.radians(spec.get("spin_deg", 0.0))
    Rz = np.array([[np.cos(s), -np.sin(s), 0], [np.sin(s), np.cos(s), 0], [0, 0, 1]])
    return pin.SE3(R0 @ Rz, p)


def tcp_pose(robot: Robot, q: np.ndarray, data: pin.Data | None = None) -> pin.SE3:
    data = data or robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, float))
    return data.oMf[robot.tcp_frame]


def tcp_positions(robot: Robot, configurations) -> np.ndarray:
    """The TCP position (station frame) at each configuration, one row each (the joints' placements and the
    TCP frame's only: the same values as :func:`tcp_pose`'s, in 0.7 of its time for the built-in IRB 6640)."""
    model, data, frame = robot.model, robot.model.createData(), robot.tcp_frame
    out = np.empty((len(configurations), 3))
    for k, q in enumerate(configurations):
        pin.forwardKinematics(model, data, q)
        out[k] = pin.updateFramePlacement(model, data, frame).translation
    return out


@dataclass(frozen=True)
class IKResult:
    q: np.ndarray | None
    position_error_m: float  # of the best attempt
    rotation_error_rad: float
    reason: str  # "" when solved


def _error(robot: Robot, data, target: pin.SE3, q: np.ndarray, jacobian: bool = True):
    """SE(3) log error of the TCP at q against the target, and its Jacobian in q."""
    pin.framesForwardKinematics(robot.model, data, q)
    err_se3 = target.actInv(data.oMf[robot.tcp_frame])
    err = pin.log6(err_se3).vector
    if not jacobian:
        return err, None
    J = pin.computeFrameJacobian(robot.model, data, q, robot.tcp_frame, pin.LOCAL)
    return err, pin.Jlog6(err_se3) @ J


def _solve_from(robot: Robot, data, target: pin.SE3, q0: np.ndarray, iters: int, tol: float):
    q = q0.copy()
    for _ in range(iters):
        err, J = _error(robot, data, target, q)
        if np.linalg.norm(err[:3]) < tol and np.linalg.norm(err[3:]) < tol:
            return _polish(robot, data, target, q), err
        lam = 1e-6 + 1e-2 * float(err @ err)
        dq = -J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), err)
        step = np.max(np.abs(dq))
        if step > 0.3:
            dq *= 0.3 / step
        q = np.clip(q + dq, robot.q_lower, robot.q_upper)
    return q, _error(robot, data, target, q, jacobian=False)[0]


def _polish(robot: Robot, data, target: pin.SE3, q: np.ndarray, steps: int = 4) -> np.ndarray:
    """Undamped Gauss-Newton steps from a converged solution: the result no longer depends on the
    seed it came from (to rounding), so an edit of one weld does not move the next weld's solution."""
    for _ in range(steps):
        err, J = _error(robot, data, target, q)
        q = q - np.linalg.lstsq(J, err, rcond=None)[0]
    return q


def solve_ik(robot: Robot, target: pin.SE3, previous: np.ndarray, home: np.ndarray,
             accept: Callable[[np.ndarray], bool] | None = None, seed: int = 0,
             n_random: int = 24, tol: float = 1e-9, iters: int = 200) -> IKResult:
    """A configuration within limits whose TCP is at ``target`` (position and orientation)."""
    data = robot.model.createData()
    rng = np.random.default_rng(seed)
    seeds = [np.asarray(previous, float), np.asarray(home, float)]
    seeds += [rng.uniform(robot.q_lower, robot.q_upper) for _ in range(n_random)]
    best_err = (np.inf, np.inf)
    found = []
    rejected = 0
    for k, q0 in enumerate(seeds):
        q, err = _solve_from(robot, data, target, np.clip(q0, robot.q_lower, robot.q_upper), iters, 1e-10)
        pe, re = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
        if pe + re < sum(best_err):
            best_err = (pe, re)
        if pe < 1e-6 and re < 1e-6:
            if np.all(q >= robot.q_lower - 1e-12) and np.all(q <= robot.q_upper + 1e-12):
                if accept is None or accept(q):
                    found.append(q)
                    if k == 0:  # converged from the previous weld: same branch, nearest
                        break
                else:
                    rejected += 1
        if len(found) >= 3:
            break
    if found:
        prev = np.asarray(previous, float)
        q = min(found, key=lambda x: float(np.linalg.norm(x - prev)))
        return IKResult(q, 0.0, 0.0, "")
    if rejected:
        return IKResult(None, *best_err, "every solution found is in collision or within the clearance")
    return IKResult(None, *best_err, "unreachable within the joint limits")
