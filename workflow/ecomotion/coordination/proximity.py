"""Two robots' distance, and how far a robot's points can move: what the certificates of a cell use."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from ..geometry.collision import GJK_TOLERANCE, CollisionModel, bounding_spheres


class Placed:
    """One robot's collision bodies (links and tool) placed at configurations, with bounding spheres."""

    def __init__(self, robot, name: str):
        self.robot, self.name = robot, name
        self.model, self.data = robot.model, robot.model.createData()
        self.gm = robot.geometry
        self.gd = pin.GeometryData(self.gm)
        self.objs = list(self.gm.geometryObjects)
        self.names = [f"{name}/{g.name}" for g in self.objs]
        self.sc, self.sr = bounding_spheres(self.objs)
        self.sj = np.array([g.parentJoint for g in self.objs])
        self.bound_model = CollisionModel(robot, [], 0.0)  # its motion bound B(q, V) (no cell needed)

    def place(self, q: np.ndarray) -> np.ndarray:
        """Places every body at q; returns the spheres' centres (world)."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        pin.updateGeometryPlacements(self.model, self.data, self.gm, self.gd)
        self._tf = [None] * len(self.objs)
        oMi = self.data.oMi.tolist()  # copies: faster than indexing pinocchio's vector element by element
        R = np.array([oMi[int(j)].rotation for j in self.sj])
        T = np.array([oMi[int(j)].translation for j in self.sj])
        return np.einsum("oij,oj->oi", R, self.sc) + T

    def transform(self, k: int) -> coal.Transform3s:
        tf = self._tf[k]
        if tf is None:
            M = self.gd.oMg[k]
            tf = self._tf[k] = coal.Transform3s(M.rotation, M.translation)
        return tf

    def bound(self, q: np.ndarray, V: np.ndarray) -> float:
        """Largest displacement of any of the robot's points for joint travels V from q [m]."""
        if not np.any(V > 0):
            return 0.0
        return self.bound_model.motion_bound(self.bound_model.weights(q), V)


class RobotPair:
    """The distance between two robots' bodies (every link and tool body of one against the other's)."""

    def __init__(self, a: Placed, b: Placed):
        self.a, self.b = a, b
        self.req = coal.DistanceRequest()
        self.req.gjk_tolerance = GJK_TOLERANCE
        self.res = coal.DistanceResult()
        self._fn = {}
        self.queries = 0

    def _compute(self, i, j):
        f = self._fn.get((i, j))
        if f is None:
            f = self._fn[(i, j)] = coal.ComputeDistance(self.a.objs[i].geometry, self.b.objs[j].geometry)
        return f

    def exact(self, i: int, j: int) -> float:
        self.res.clear()
        self.queries += 1
        return float(self._compute(i, j)(self.a.transform(i), self.b.transform(j), self.req, self.res))

    def distance(self, qa: np.ndarray, qb: np.ndarray, need: float = np.inf) -> tuple[float, tuple[str, str]]:
        """A lower bound of the distance at (qa, qb) that is exact wherever it is below ``need``, with the
        closest pair (bounding spheres first: pairs whose sphere bound reaches ``need`` or the smallest
        distance found are not queried)."""
        ca, cb = self.a.place(qa), self.b.place(qb)
        lb = np.linalg.norm(ca[:, None, :] - cb[None, :, :], axis=2) - self.a.sr[:, None] - self.b.sr[None, :]
        flat = np.argsort(lb, axis=None)
        nb = lb.shape[1]
        best, pair, lower, lower_pair = np.inf, (0, 0), np.inf, (0, 0)
        for f in flat:
            i, j = divmod(int(f), nb)
            L = float(lb[i, j])
            if L >= best:
                break
            if L >= need:  # this and every later pair are at least `need` apart
                lower, lower_pair = L, (i, j)
                break
            d = self.exact(i, j)
            if d < best:
                best, pair = d, (i, j)
        if lower < best:
            best, pair = lower, lower_pair
        return best, (self.a.names[pair[0]], self.b.names[pair[1]])

    def dense(self, qa: np.ndarray, qb: np.ndarray) -> float:
        """The distance at (qa, qb) from every pair of bodies (no bounding volume, no pruning)."""
        self.a.place(qa)
        self.b.place(qb)
        return min(self.exact(i, j) for i in range(len(self.a.objs)) for j in range(len(self.b.objs)))
