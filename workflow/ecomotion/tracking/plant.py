"""The arm as a plant: forward and inverse dynamics, nominal or perturbed, and their linearisation.

A :class:`Plant` is the robot's pinocchio model (the rotor inertia as ``armature``) with the drive
model's friction, ``tau_f = F_v qd + F_c tanh(qd / eps)``. The forward dynamics is pinocchio's ABA
with the friction moved to the right side, ``qdd = aba(q, qd, tau - tau_f(qd))``; the inverse
dynamics is the RNEA plus the friction. Both the feedforward (the nominal plant) and the simulated
arm (a perturbed one) use the smooth Coulomb law with the optimisation's ``eps``
(:data:`ecomotion.dynamics.friction.COULOMB_SMOOTHING_RAD_S`, 0.01 rad/s): a sign function makes an
explicit integration chatter at every rest, and the two laws differ only below about 0.03 rad/s.

The linearisation (:meth:`Plant.linearize`) is pinocchio's ``computeABADerivatives`` (armature
included) with the friction's derivative; ``tests/unit/test_tracking_control.py`` checks it against finite
differences of the forward dynamics and against the casadi RNEA of :mod:`ecomotion.dynamics.symbolic`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..dynamics.friction import COULOMB_SMOOTHING_RAD_S


@dataclass(frozen=True)
class Payload:
    """The tool on the flange as the station file gives it: mass [kg], centre of mass and inertia about it
    in the flange frame ([m], [kg m^2] as ixx, iyy, izz, ixy, ixz, iyz)."""

    mass_kg: float
    com: tuple[float, float, float]
    inertia_kgm2: tuple[float, float, float, float, float, float]

    @classmethod
    def of(cls, tool: dict) -> "Payload":
        return cls(float(tool["mass_kg"]), tuple(float(c) for c in tool["com"]),
                   tuple(float(v) for v in tool["inertia_kgm2"]))

    def inertia(self, mass_factor: float = 1.0, com_shift=(0.0, 0.0, 0.0)) -> pin.Inertia:
        """Its spatial inertia in the flange frame, the mass (and the rotational inertia with it) scaled by
        ``mass_factor`` and the centre of mass moved by ``com_shift`` [m]."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia_kgm2
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], float) * mass_factor
        return pin.Inertia(self.mass_kg * mass_factor, np.asarray(self.com, float) + np.asarray(com_shift, float), I)


@dataclass(frozen=True, eq=False)
class Plant:
    """A robot's dynamics for tracking: model (with armature), friction coefficients and the smoothing."""

    model: pin.Model
    viscous: np.ndarray  # F_v per joint [Nm s/rad]
    coulomb: np.ndarray  # F_c per joint [Nm]
    eps: float = COULOMB_SMOOTHING_RAD_S  # [rad/s]
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "data", self.model.createData())
        for name in ("viscous", "coulomb"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float).copy())

    @property
    def n(self) -> int:
        return self.model.nv

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """F_v qd + F_c tanh(qd / eps) [Nm], (..., n)."""
        qd = np.asarray(qd, float)
        return self.viscous * qd + self.coulomb * np.tanh(qd / self.eps)

    def friction_slope(self, qd: np.ndarray) -> np.ndarray:
        """d tau_f / d qd per joint [Nm s/rad] (the friction is joint by joint)."""
        t = np.tanh(np.asarray(qd, float) / self.eps)
        return self.viscous + self.coulomb / self.eps * (1.0 - t * t)  # sech^2 without cosh's overflow

    def forward(self, q, qd, tau) -> np.ndarray:
        """qdd [rad/s^2] under the torques ``tau`` [Nm]: ABA with the friction on the right side."""
        return pin.aba(self.model, self.data, q, qd, np.asarray(tau, float) - self.friction(qd))

    def inverse(self, q, qd, qdd) -> np.ndarray:
        """The torques [Nm] of one state and acceleration: RNEA (armature included) plus the friction."""
        return pin.rnea(self.model, self.data, q, qd, qdd) + self.friction(qd)

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) with the rotor inertia [kg m^2], symmetric."""
        M = pin.crba(self.model, self.data, np.asarray(q, float))
        return np.triu(M) + np.triu(M, 1).T

    def linearize(self, q, qd, tau) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x' = f(x, tau), x = (q, qd), at one state and torque: A = [[0, I], [dqdd/dq, dqdd/dqd]],
        B = [[0], [M^-1]] (computeABADerivatives on tau - tau_f, then the friction's chain rule)."""
        n = self.n
        tau_net = np.asarray(tau, float) - self.friction(qd)
        pin.computeABADerivatives(self.model, self.data, q, qd, tau_net)
        Minv = np.triu(self.data.Minv) + np.triu(self.data.Minv, 1).T
        dq, dv = self.data.ddq_dq.copy(), self.data.ddq_dv.copy() - Minv * self.friction_slope(qd)[None, :]
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n], A[n:, n:] = dq, dv
        B = np.zeros((2 * n, n))
        B[n:] = Minv
        return A, B


def nominal_plant(robot) -> Plant:
    """The plant the motions were planned on: the robot's model (its armature, if the drive model is on)
    and its friction (none if off)."""
    n = robot.model.nv
    f = robot.friction
    return Plant(robot.model.copy(), np.zeros(n) if f is None else f.viscous, np.zeros(n) if f is None else f.coulomb)


def flange_joint(robot) -> tuple[int, pin.SE3]:
    """The joint that carries the tool, and the flange's placement in it."""
    fr = robot.model.frames[robot.model.getFrameId(robot.flange)]
    return fr.parentJoint, fr.placement


def with_payload(model: pin.Model, robot, nominal: Payload, mass_factor: float, com_shift) -> pin.Model:
    """``model`` with the payload replaced: the nominal tool's inertia taken off the flange's joint and the
    perturbed one put on (dynamic parameters are linear in the inertia, so this is exact)."""
    joint, placement = flange_joint(robot)
    out = model.copy()
    old = placement.act(nominal.inertia())
    new = placement.act(nominal.inertia(mass_factor, com_shift))
    pi = out.inertias[joint].toDynamicParameters() - old.toDynamicParameters() + new.toDynamicParameters()
    out.inertias[joint] = pin.Inertia.FromDynamicParameters(pi)
    return out
