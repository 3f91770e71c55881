"""Clearance phi(q) with coal, the sensitivity weights w(q), and continuous certificates.

phi(q) (paper II-F) is the smallest coal distance between the robot's bodies
(links and tool) and the environment, and between the link pairs listed for
self collision. Distances of penetrating primitives are negative.

Motion bound. For a revolute joint j with axis a_j through o_j, a robot point p
downstream of j moves at |a_j x (p - o_j)| per radian. Over any motion in which
joint k travels a total variation V_k, every robot point moves at most

    B(q, V) = sum_j ( w_j(q) + sum_{k>j} R_k V_k ) V_j,

where w_j(q) = max over points downstream of j of their distance from axis j
at q (the paper's weight: for a revolute joint the 1-norm bound of dp/dq_j by
the Euclidean length, computed exactly over each body's support points), and
R_k is a configuration-independent bound of the distance of any point
downstream of k from o_k (the chain lengths, with the full travel of any
prismatic joint between k and the point), which bounds how much the lever
arms can grow during the motion. A prismatic joint moves every point beyond it
by exactly its travel: its w_j and R_j are 1 (m per m). Each body is covered by support points plus a
radius (box corners; capsule, sphere centres with their radius; cylinder and
mesh by their bounding-box corners), and the distance from an axis is convex,
so its maximum over a body is attained at a support point.

A distance to the environment changes by at most B. So does a distance between
two robot bodies: it depends only on the pose of the later body's link relative
to the earlier one's, that is on the joints between them, and relative to the
earlier link no point of the later one moves more than those joints' terms of
B (a serial chain; bodies of one link never change their distance). Hence
:meth:`CollisionModel.slack` = min(phi_env, phi_self) - d_c and a motion from q
whose bound B stays below the slack keeps clearance >= d_c everywhere along it. The
certificates step along a motion with the largest step this allows, which is
a continuous guarantee, not a sampled one.

Along such a scan :class:`ClearanceTracker` keeps a lower bound of every pair's distance, so that
only the pairs that can be the nearest are queried.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from ..robot.bodies import Body
from ..robot.joints import chain_bound, fk_chain, joint_axis, placements_many
from ..robot.robot import Robot


#: GJK convergence tolerance of every distance query (coal's default 1e-6 can overestimate by ~1e-6 m)
GJK_TOLERANCE = 1e-9


def _local_box(geom: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """(centre, half extents) of a geometry's local axis-aligned bounding box."""
    if isinstance(geom, coal.Box):
        return np.zeros(3), np.asarray(geom.halfSide, float)
    geom.computeLocalAABB()
    lo, hi = np.asarray(geom.aabb_local.min_, float), np.asarray(geom.aabb_local.max_, float)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def _support(geom: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Points (local frame) and a radius whose swept hull covers the geometry."""
    if isinstance(geom, coal.Sphere):
        return np.zeros((1, 3)), float(geom.radius)
    if isinstance(geom, coal.Capsule):
        h = float(geom.halfLength)
        return np.array([[0, 0, -h], [0, 0, h]], float), float(geom.radius)
    if isinstance(geom, coal.Box):
        hx, hy, hz = np.asarray(geom.halfSide, float)
        return np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]), 0.0
    if isinstance(geom, coal.Cylinder):
        r, h = float(geom.radius), float(geom.halfLength)
        return np.array([[sx * r, sy * r, sz * h] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]), 0.0
    geom.computeLocalAABB()
    lo, hi = np.asarray(geom.aabb_local.min_), np.asarray(geom.aabb_local.max_)
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]), 0.0


def bounding_spheres(objs) -> tuple[np.ndarray, np.ndarray]:
    """A sphere around each geometry object (centre in its parent joint's frame, radius) from its
    support points."""
    cen, rad = [], []
    for g in objs:
        p, r = _support(g.geometry)
        p = (g.placement.rotation @ p.T).T + g.placement.translation
        c = 0.5 * (p.min(axis=0) + p.max(axis=0))
        cen.append(c)
        rad.append(float(np.max(np.linalg.norm(p - c, axis=1))) + r)
    return np.array(cen).reshape(-1, 3), np.array(rad)


#: rows of :meth:`CollisionModel.weights_many` computed together
_ROWS_AT_ONCE = 1024


@dataclass(frozen=True)
class Clearance:
    """phi at one configuration, with the closest pairs."""

    phi_env: float  # [m], smallest robot-environment distance (negative: penetration depth)
    phi_self: float  # [m], smallest distance between the listed link pairs
    pair_env: tuple[str, str]
    pair_self: tuple[str, str]

    @property
    def phi(self) -> float:
        return min(self.phi_env, self.phi_self)

    @property
    def pair(self) -> tuple[str, str]:
        """The two bodies of the overall smallest distance."""
        return self.pair_env if self.phi_env <= self.phi_self else self.pair_self


class CollisionModel:
    """Distance queries of one robot (with tool) in one cell."""

    def __init__(self, robot: Robot, environment: list[Body], clearance: float):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.d_c = float(clearance)
        self.env = environment
        self.robot_objs = list(robot.geometry.geometryObjects)
        self.link_of = robot.link_of
        nr = len(self.robot_objs)
        # Two pinocchio geometry models over the same bodies: robot x environment, and the
        # listed self-collision pairs; computeDistances returns the closest pair of each.
        self._gm_env = robot.geometry.copy()
        for b in environment:
            self._gm_env.addGeometryObject(pin.GeometryObject(f"env/{b.name}", 0, 0, b.placement, b.geometry))
        for i in range(nr):
            if self.robot_objs[i].parentJoint == 0:
                continue  # the fixed base does not move: its distance to the cell is no motion's concern
            for k in range(nr, self._gm_env.ngeoms):
                self._gm_env.addCollisionPair(pin.CollisionPair(i, k))
        self._gm_self = robot.geometry.copy()
        pairs = {tuple(sorted(p)) for p in robot.self_pairs}
        for i in range(nr):
            for k in range(i + 1, nr):
                if tuple(sorted((self.link_of[i], self.link_of[k]))) in pairs:
                    self._gm_self.addCollisionPair(pin.CollisionPair(i, k))
        self.names = [g.name for g in self._gm_env.geometryObjects]
        self._gd_env = pin.GeometryData(self._gm_env)
        self._gd_self = pin.GeometryData(self._gm_self)
        for gd in (self._gd_env, self._gd_self):  # coal's default 1e-6 leaves distances ~1e-6 m too large
            for req in gd.distanceRequests:
                req.gjk_tolerance = GJK_TOLERANCE
        # Support points per robot body, in its parent joint's frame.
        pts, rad, jnt = [], [], []
        for g in self.robot_objs:
            p, r = _support(g.geometry)
            p = (g.placement.rotation @ p.T).T + g.placement.translation
            pts.append(p)
            rad.append(np.full(len(p), r))
            jnt.append(np.full(len(p), g.parentJoint))
        self._pts = np.vstack(pts)
        self._rad = np.concatenate(rad)
        self._jnt = np.concatenate(jnt)
        self.n = self.model.nv
        joints = range(1, self.model.njoints)
        self._axes = np.array([joint_axis(self.model, jid) for jid in joints])
        self._revolute = np.array([self.model.joints[jid].shortname().startswith("JointModelR") for jid in joints])
        self._down = np.array([self._jnt >= jid for jid in range(1, self.model.njoints)])  # serial chain
        self._jids = np.unique(self._jnt)
        self._chain = fk_chain(self.model)
        self.R_global = self._global_radii()
        self._init_bounds()

    def _init_bounds(self):
        """Bounding volumes for pruning pair queries: a sphere per robot body (in its joint's frame),
        an oriented box per obstacle (world), and the pair index of every (body, obstacle)."""
        self._bs_c, self._bs_r = bounding_spheres(self.robot_objs)
        self._bs_joint = np.array([g.parentJoint for g in self.robot_objs])
        nr = len(self.robot_objs)
        objs = self._gm_env.geometryObjects
        boxes = [(*_local_box(objs[e].geometry), objs[e].placement) for e in range(nr, self._gm_env.ngeoms)]
        self._ob_c = np.array([M.rotation @ c + M.translation for c, h, M in boxes]).reshape(-1, 3)
        self._ob_R = np.array([np.asarray(M.rotation) for c, h, M in boxes]).reshape(-1, 3, 3)
        self._ob_h = np.array([h for c, h, M in boxes]).reshape(-1, 3)
        self._env_pairs = np.array([(cp.first, cp.second - nr) for cp in self._gm_env.collisionPairs], int).reshape(-1, 2)
        self._self_pairs = np.array([(cp.first, cp.second) for cp in self._gm_self.collisionPairs], int).reshape(-1, 2)

    def pair_lower_bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower bounds of every robot-cell and every listed self pair's distance at q (aligned with
        the pairs' order), from the bounding spheres and boxes; valid for every pair that does not
        penetrate (a penetrating pair's bound is <= 0). Leaves the forward kinematics at q in data."""
        pin.forwardKinematics(self.model, self.data, q)
        M = self.data.oMi.tolist()  # copies: about 8 times faster than indexing pinocchio's vector element by element
        R = np.array([m.rotation for m in M])[self._bs_joint]
        T = np.array([m.translation for m in M])[self._bs_joint]
        c = np.einsum("oij,oj->oi", R, self._bs_c) + T
        e = self._env_pairs
        if len(e):
            d = np.einsum("pji,pj->pi", self._ob_R[e[:, 1]], c[e[:, 0]] - self._ob_c[e[:, 1]])
            lb_env = np.linalg.norm(np.maximum(np.abs(d) - self._ob_h[e[:, 1]], 0.0), axis=1) - self._bs_r[e[:, 0]]
        else:
            lb_env = np.zeros(0)
        s = self._self_pairs
        lb_self = (np.linalg.norm(c[s[:, 0]] - c[s[:, 1]], axis=1) - self._bs_r[s[:, 0]] - self._bs_r[s[:, 1]]
                   if len(s) else np.zeros(0))
        return lb_env, lb_self

    # -- geometry ---------------------------------------------------------------------------
    def _query(self, gm, gd, q) -> tuple[float, tuple[str, str]]:
        if not gm.collisionPairs:
            return np.inf, ("", "")
        k = pin.computeDistances(self.model, self.data, gm, gd, q)
        cp = gm.collisionPairs[k]
        return float(gd.distanceResults[k].min_distance), (self.names[cp.first], self.names[cp.second])

    def clearance(self, q: np.ndarray) -> Clearance:
        """phi_env, phi_self and the closest pair at q."""
        q = np.asarray(q, float)
        de, pe = self._query(self._gm_env, self._gd_env, q)
        ds, ps = self._query(self._gm_self, self._gd_self, q)
        return Clearance(de, ds, pe, ps)

    def phi(self, q: np.ndarray) -> float:
        return self.clearance(q).phi

    def tracker(self) -> ClearanceTracker:
        """A :class:`ClearanceTracker` over this model, for a scan of nearby configurations."""
        return ClearanceTracker(self)

    def slack(self, q: np.ndarray) -> float:
        """Largest motion bound B that keeps clearance >= d_c from q (negative: q violates d_c)."""
        return self.slack_of(self.clearance(q))

    def slack_of(self, c: Clearance) -> float:
        return min(c.phi_env, c.phi_self) - self.d_c

    # -- sensitivity ------------------------------------------------------------------------
    def weights(self, q: np.ndarray, norm: int = 2) -> np.ndarray:
        """w_j(q) [m/rad]: max over points downstream of joint j of ||dp/dq_j|| (paper II-F).

        norm=2: the distance from the axis (the point's speed per rad); norm=1: the paper's
        1-norm ||a_j x (p - o_j)||_1 (a body's radius r adds sqrt(3) r, a bound over its ball)."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        M = self.data.oMi.tolist()
        R = np.array([m.rotation for m in M])
        T = np.array([m.translation for m in M])
        world = np.einsum("mij,mj->mi", R[self._jnt], self._pts) + T[self._jnt]
        A = np.einsum("jik,jk->ji", R[1:], self._axes)  # world axes of joints 1..n
        rel = world[None, :, :] - T[1:, None, :]
        if norm == 1:
            dist = np.abs(np.cross(A[:, None, :], rel)).sum(axis=2) + np.sqrt(3.0) * self._rad[None, :]
        else:  # |a x r|^2 = |r|^2 - (a . r)^2 for a unit axis a
            ar = np.einsum("jk,jpk->jp", A, rel)
            dist = np.sqrt(np.maximum(np.einsum("jpk,jpk->jp", rel, rel) - ar * ar, 0.0)) + self._rad[None, :]
        w = np.where(self._down, dist, 0.0).max(axis=1)
        return np.where(self._revolute, w, 1.0)

    def weights_many(self, Q: np.ndarray) -> np.ndarray:
        """:meth:`weights` (norm 2) of every row of Q at once, (len(Q), n) [m/rad]: one forward kinematics per
        row, the lever arms of all rows in one pass (a replay's check asks for hundreds of thousands).
        |a x r|^2 = |r|^2 - (a . r)^2 with r = p - o expanded, so that no (rows, joints, points, 3) array is
        formed; equal to :meth:`weights` to about 1e-13 relative."""
        Q = np.atleast_2d(np.asarray(Q, float))
        if len(Q) > _ROWS_AT_ONCE:  # a few (rows, points, n) arrays at a time: memory stays ~10 MB each
            return np.vstack([self.weights_many(Q[i:i + _ROWS_AT_ONCE]) for i in range(0, len(Q), _ROWS_AT_ONCE)])
        R, T = placements_many(self.model, self.data, self._chain, Q)
        world = np.empty((len(Q), len(self._pts), 3))  # the points in the world, by the joint they move with
        for j in np.unique(self._jnt):
            idx = np.nonzero(self._jnt == j)[0]
            world[:, idx] = np.matmul(R[:, j], self._pts[idx].T).transpose(0, 2, 1) + T[:, j, None, :]
        A = np.matmul(R[:, 1:], self._axes[:, :, None])[..., 0]  # world axes of joints 1..n: (rows, n, 3)
        O = T[:, 1:]  # their origins
        rr = (np.square(world).sum(axis=2)[:, :, None] - 2.0 * np.matmul(world, O.transpose(0, 2, 1))
              + np.square(O).sum(axis=2)[:, None, :])  # |p - o_j|^2: (rows, points, n)
        ar = np.matmul(world, A.transpose(0, 2, 1)) - (A * O).sum(axis=2)[:, None, :]  # a_j . (p - o_j)
        dist = np.sqrt(np.maximum(rr - ar * ar, 0.0)) + self._rad[None, :, None]
        w = np.where(self._down.T[None], dist, 0.0).max(axis=1)
        return np.where(self._revolute[None], w, 1.0)

    def step_bounds(self, Q: np.ndarray) -> np.ndarray:
        """How far any robot point can move between consecutive rows of Q, (len(Q) - 1,) [m]: for each step,
        :meth:`motion_bound` of the joint travel with the lever arms at the step's start grown by the step
        (:meth:`grown_weights`), for all steps at once."""
        Q = np.atleast_2d(np.asarray(Q, float))
        if len(Q) < 2:
            return np.zeros(0)
        V = np.abs(np.diff(Q, axis=0))
        tail = self._downstream(V)
        w = self.weights_many(Q[:-1]) + tail  # grown_weights
        return np.sum((w + tail) * V, axis=1)  # motion_bound

    def _global_radii(self) -> np.ndarray:
        """R_k: bound over all configurations of the distance of points downstream of k from o_k."""
        n = self.model.nv
        R = np.zeros(n)
        local = np.linalg.norm(self._pts, axis=1) + self._rad
        for k in range(n):
            kid = k + 1
            best = 0.0
            for idx in np.nonzero(self._jnt >= kid)[0]:  # chains include the travel of prismatic joints
                best = max(best, chain_bound(self.model, kid, int(self._jnt[idx])) + local[idx])
            R[k] = best if self._revolute[k] else 1.0
        return R

    def grown_weights(self, w: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """An upper bound of w(q + dq) from w = w(q): w_j + sum_{k>j} R_k |dq_k| (the lever arms of joint j
        grow by at most the motion of the joints after it)."""
        return w + self._downstream(np.abs(np.asarray(dq, float)))

    def motion_bound(self, w: np.ndarray, V: np.ndarray) -> float:
        """B(q, V): largest displacement of any robot point for joint travels V (see module doc)."""
        V = np.abs(np.asarray(V, float))
        return float(np.sum((w + self._downstream(V)) * V))

    def motion_bounds(self, w: np.ndarray, V: np.ndarray) -> np.ndarray:
        """:meth:`motion_bound` of every row of the lever arms ``w`` and joint travels ``V``, (rows,) [m]."""
        V = np.abs(np.asarray(V, float))
        return np.sum((w + self._downstream(V)) * V, axis=-1)

    def _downstream(self, V: np.ndarray) -> np.ndarray:
        """sum_{k>j} R_k V_k for every joint j, over the last axis of the joint travels V (>= 0)."""
        t = np.cumsum((self.R_global * V)[..., ::-1], axis=-1)[..., ::-1]
        return np.concatenate([t[..., 1:], np.zeros_like(t[..., :1])], axis=-1)

    # -- certificates -----------------------------------------------------------------------
    def certify_segment(self, qa: np.ndarray, qb: np.ndarray, min_slack: float = 1e-5,
                        max_checks: int = 200000) -> tuple[bool, float, int]:
        """Is the straight joint-space motion qa -> qb at clearance >= d_c everywhere?

        Returns (ok, smallest clearance seen at the check points, number of checks).
        Steps so that the motion bound until the next check is at most the slack at
        the current check; fails where the slack drops below ``min_slack`` [m].
        """
        qa, qb = np.asarray(qa, float), np.asarray(qb, float)
        d = qb - qa
        s, checks, lowest = 0.0, 0, np.inf
        track, moved = self.tracker(), None
        while True:
            q = qa + s * d
            c = track.clearance(q, moved)
            checks += 1
            lowest = min(lowest, c.phi)
            sl = self.slack_of(c)
            if sl < min_slack or checks > max_checks:
                return False, lowest, checks
            if s >= 1.0:
                return True, lowest, checks
            w = self.weights(q)
            ds = self._largest_step(w, np.abs(d), sl, 1.0 - s)
            moved = self.motion_bound(w, np.abs(d) * ds)
            s = min(1.0, s + ds)

    def _largest_step(self, w, rate, slack, remaining) -> float:
        """Largest t in (0, remaining] with B(w, rate * t) <= slack (B is increasing in t)."""
        if self.motion_bound(w, rate * remaining) <= slack:
            return remaining
        # B(t) = lin t + quad t^2 for travels rate * t.
        lin = float(np.sum(w * rate))
        quad = self.motion_bound(np.zeros_like(w), rate)
        if quad <= 0:
            return slack / lin
        return (-lin + np.sqrt(lin * lin + 4 * quad * slack)) / (2 * quad)

    def certify_path(self, path: np.ndarray, **kw) -> tuple[bool, float, int]:
        ok_all, lowest, checks = True, np.inf, 0
        for a, b in zip(path[:-1], path[1:]):
            ok, lo, c = self.certify_segment(a, b, **kw)
            ok_all &= ok
            lowest = min(lowest, lo)
            checks += c
            if not ok:
                break
        return ok_all, lowest, checks


class ClearanceTracker:
    """The exact clearance at a sequence of configurations, each at most a known distance from the last.

    Keeps a lower bound of every pair's distance: at the first configuration the bounding-volume
    bounds (:meth:`CollisionModel.pair_lower_bounds`), then the last bound minus the motion bound
    since (no point moved more, so no distance dropped more). At each configuration only the pairs
    whose bound is below the smallest distance found so far are queried (penetrating pairs, bound
    <= 0, always), in increasing order of their bound: the result is the exact minimum of the
    full query (:meth:`CollisionModel.clearance`) at a fraction of its cost along a scan.
    """

    _REFRESH = 6  # queries in one step above which the bounds are refreshed from the bounding volumes

    def __init__(self, cm: CollisionModel):
        self.cm = cm
        self._L = None

    def clearance(self, q: np.ndarray, moved: float | None = None) -> Clearance:
        """The clearance at q; ``moved``: an upper bound of any robot point's displacement since the
        last call (None: a fresh start)."""
        cm = self.cm
        q = np.asarray(q, float)
        pin.forwardKinematics(cm.model, cm.data, q)
        if self._L is None or moved is None:
            self._L = list(cm.pair_lower_bounds(q))
        else:
            self._L = [L - moved for L in self._L]
        out, queries = [], 0
        for w, (gm, gd) in enumerate(((cm._gm_env, cm._gd_env), (cm._gm_self, cm._gd_self))):
            L = self._L[w]
            if not len(L):
                out.append((np.inf, ("", "")))
                continue
            pin.updateGeometryPlacements(cm.model, cm.data, gm, gd)
            best, arg = np.inf, -1
            for k in np.argsort(L, kind="stable"):
                if L[k] > 0.0 and L[k] >= best:
                    break
                d = float(pin.computeDistance(gm, gd, int(k)).min_distance)
                queries += 1
                L[k] = d
                if d < best:
                    best, arg = d, int(k)
            cp = gm.collisionPairs[arg]
            out.append((best, (cm.names[cp.first], cm.names[cp.second])))
        if queries > self._REFRESH:
            fresh = cm.pair_lower_bounds(q)
            self._L = [np.maximum(L, F) for L, F in zip(self._L, fresh)]
        return Clearance(out[0][0], out[1][0], out[0][1], out[1][1])
