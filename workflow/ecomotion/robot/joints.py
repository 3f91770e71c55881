"""The joints of a pinocchio model: their kinds, their chain lengths' bounds, their placements at many q at once.

Used where the robot is built (:mod:`ecomotion.robot.robot`, :mod:`ecomotion.robot.tool`) and by the motion
bound and the lever arms of :mod:`ecomotion.geometry.collision`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def joint_kind(model: pin.Model, jid: int) -> str:
    """'revolute', 'prismatic', or the pinocchio joint type of anything else."""
    s = model.joints[jid].shortname()
    return "revolute" if s in REVOLUTE else "prismatic" if s in PRISMATIC else s


def chain_bound(model: pin.Model, k: int, j: int) -> float:
    """Largest distance, over the joint ranges, between the origins of joint k's and joint j's frames,
    j at or below k in the tree [m]: the offsets between them plus the travel of prismatic joints."""
    total, m = 0.0, j
    while m > k:
        total += float(np.linalg.norm(model.jointPlacements[m].translation))
        if joint_kind(model, m) == "prismatic":
            i = model.joints[m].idx_q
            total += max(abs(model.lowerPositionLimit[i]), abs(model.upperPositionLimit[i]))
        m = model.parents[m]
    return total


def joint_axis(model: pin.Model, jid: int) -> np.ndarray:
    """The unit axis of a one-axis joint in its own frame (RX/RY/RZ, PX/PY/PZ, or the unaligned joints' axis)."""
    axis = {"X": [1.0, 0.0, 0.0], "Y": [0.0, 1.0, 0.0], "Z": [0.0, 0.0, 1.0]}.get(model.joints[jid].shortname()[-1])
    return np.asarray(model.joints[jid].extract().axis if axis is None else axis, float)


def fk_chain(model: pin.Model) -> list | None:
    """Per joint 1..n: (parent, placement rotation, translation, unit axis, revolute, q index) for
    :func:`placements_many`; None where a joint is not a one-coordinate revolute or prismatic one."""
    out = []
    for jid in range(1, model.njoints):
        kind, jm = joint_kind(model, jid), model.joints[jid]
        if kind not in ("revolute", "prismatic") or jm.nq != 1 or jm.nv != 1:
            return None
        M = model.jointPlacements[jid]
        out.append((int(model.parents[jid]), np.array(M.rotation), np.array(M.translation),
                    joint_axis(model, jid), kind == "revolute", int(jm.idx_q)))
    return out


def placements_many(model: pin.Model, data: pin.Data, chain: list | None,
                    Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The joints' world placements of every row of Q: rotations (rows, njoints, 3, 3), origins (rows, njoints,
    3); pinocchio's oMi, computed for all rows at once along ``chain`` (:func:`fk_chain`; Rodrigues' formula for
    a revolute joint's motion; equal to pinocchio's to about 1e-15, tests/unit/test_collision.py), or by
    pinocchio's forward kinematics row by row where ``chain`` is None."""
    Q = np.atleast_2d(np.asarray(Q, float))
    N = len(Q)
    R = np.empty((N, model.njoints, 3, 3))
    T = np.empty((N, model.njoints, 3))
    if chain is None:
        for i, q in enumerate(Q):
            pin.forwardKinematics(model, data, q)
            for j, m in enumerate(data.oMi.tolist()):
                R[i, j], T[i, j] = m.rotation, m.translation
        return R, T
    R[:, 0], T[:, 0] = np.eye(3), 0.0
    for jid, (parent, Rpl, tpl, axis, revolute, iq) in enumerate(chain, start=1):
        q = Q[:, iq]
        Rp, Tp = R[:, parent], T[:, parent]
        base = np.matmul(Rp, Rpl)  # the joint's frame at q = 0
        T[:, jid] = np.matmul(Rp, tpl) + Tp
        if revolute:  # Rodrigues: I + sin K + (1 - cos) K^2, K the axis' cross-product matrix
            K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
            R[:, jid] = np.matmul(base, np.eye(3) + np.sin(q)[:, None, None] * K
                                  + (1.0 - np.cos(q))[:, None, None] * (K @ K))
        else:
            R[:, jid] = base
            T[:, jid] += np.matmul(base, axis) * q[:, None]
    return R, T
