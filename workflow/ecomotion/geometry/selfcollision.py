"""The self-collision matrix of a robot with its tool, derived by sampling, with every decision's evidence.

The pairs are decided as MoveIt's setup assistant decides them.

Every pair of links (the tool counts as one link, ``tool``) is decided once:

- ``rigid``: both on the same moving body (their distance never changes);
- ``adjacent``: the two links one joint connects (touching or overlapping by construction); never the
  tool, which can swing back onto the link before its flange's;
- ``never_close``: closer than d_c + margin nowhere in the joint ranges: the smallest distance seen
  over the samples, then refined by a local minimisation from the closest samples, stays above
  d_c + margin (dropped: it can never limit a motion);
- ``always_close``: closer than d_c in every sample (dropped: touching by construction; checking it
  would refuse every configuration);
- ``checked``: everything else, the pairs the clearance checks measure.

A pair's distance depends only on the joints between its two links. Configurations are drawn over
all joint ranges at once (scrambled Sobol points, seeded, so the same robot gives the same matrix),
and each pair is measured in a sample only while it can still change its decision: pairs already
seen both within d_c + margin and beyond d_c are settled as checked, and a bounding-sphere bound
skips the exact distance where it cannot lower the smallest one seen. The matrix is computed on
the geometry the checks use (the convex covers of the meshes, :mod:`ecomotion.robot.hulls`), which contains
the meshes: a pair dropped as never close is at least as far apart on the meshes.

:func:`derive` caches the matrix by content (:mod:`ecomotion.robot.store`: the kinematics, every body's
shape and placement, d_c, the margin, the sampling settings and this code), so it is computed once
per robot and tool. A station can add or remove pairs explicitly (``robot.self_collision.add``,
``remove``), or give the whole list (``robot.self_collision_pairs``) instead of deriving it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from ..errors import StationError
from ..robot import store
from ..robot.robot import TOOL_LINK, Robot
from .collision import bounding_spheres  # the clearance checks' spheres, from the motion bound's points

MARGIN_M = 0.005  # default margin over d_c below which a pair is kept
SAMPLES = 10_000  # default number of sampled configurations (MoveIt's default for "never in collision")
REFINE_STARTS = 3  # local minimisations per dropped-looking pair, from its closest samples
REFINE_EVALS = 400  # distance evaluations per local minimisation
REFINE_GRID = 1024  # grid points over the joints a pair depends on (at most three)
GJK_TOLERANCE = 1e-9

DECISIONS = ("checked", "added", "rigid", "adjacent", "never_close", "always_close", "removed")


@dataclass(frozen=True)
class PairDecision:
    """One link pair's decision and its sampling evidence."""

    links: tuple[str, str]
    decision: str  # one of DECISIONS
    min_distance_m: float = math.nan  # closest distance seen (samples and refinement) [m]; nan if not sampled
    max_distance_m: float = math.nan  # farthest distance seen in a sample [m] (a lower bound where a sample was bounded, not measured)
    q_closest: tuple[float, ...] = ()  # the configuration of the closest distance seen [rad, m]

    @property
    def checked(self) -> bool:
        return self.decision in ("checked", "added")


@dataclass(frozen=True)
class SelfCollisionMatrix:
    """The derived matrix: which link pairs the clearance checks measure, and why the others not."""

    decisions: tuple[PairDecision, ...]
    clearance_m: float  # d_c it was derived for [m]
    margin_m: float
    samples: int
    seed: int
    key: str = ""  # content key of the cache entry
    seconds: float = 0.0  # time the derivation took (0 when read from the cache) [s]

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        return tuple(d.links for d in self.decisions if d.checked)

    def decision(self, a: str, b: str) -> PairDecision:
        key = tuple(sorted((a, b)))
        for d in self.decisions:
            if d.links == key:
                return d
        raise KeyError(f"no link pair {a} / {b}")

    def to_json(self) -> dict:
        return {"clearance_m": self.clearance_m, "margin_m": self.margin_m, "samples": self.samples,
                "seed": self.seed, "key": self.key,
                "pairs": [{"links": list(d.links), "decision": d.decision,
                           "min_distance_m": None if math.isnan(d.min_distance_m) else d.min_distance_m,
                           "max_distance_m": None if math.isnan(d.max_distance_m) else d.max_distance_m,
                           "q_closest": list(d.q_closest)} for d in self.decisions]}

    @classmethod
    def from_json(cls, j: dict) -> "SelfCollisionMatrix":
        nan = (lambda x: math.nan if x is None else float(x))
        return cls(tuple(PairDecision(tuple(p["links"]), p["decision"], nan(p["min_distance_m"]),
                                      nan(p["max_distance_m"]), tuple(p["q_closest"])) for p in j["pairs"]),
                   float(j["clearance_m"]), float(j["margin_m"]), int(j["samples"]), int(j["seed"]), j["key"])

    def with_changes(self, add=(), remove=()) -> "SelfCollisionMatrix":
        """The matrix with pairs added to or removed from the checked ones (a station's explicit choice)."""
        add = {tuple(sorted(p)) for p in add}
        remove = {tuple(sorted(p)) for p in remove}
        out = []
        for d in self.decisions:
            if d.links in remove:
                d = PairDecision(d.links, "removed", d.min_distance_m, d.max_distance_m, d.q_closest)
            elif d.links in add and not d.checked:
                d = PairDecision(d.links, "added", d.min_distance_m, d.max_distance_m, d.q_closest)
            out.append(d)
        return SelfCollisionMatrix(tuple(out), self.clearance_m, self.margin_m, self.samples, self.seed, self.key,
                                   self.seconds)

    def table(self) -> str:
        """The matrix as text: one line per pair, its decision and the distances seen [mm]."""
        mm = (lambda x: "" if math.isnan(x) else f"{1000 * x:8.1f}")
        lines = [f"self-collision matrix: d_c {1000 * self.clearance_m:.1f} mm, margin {1000 * self.margin_m:.1f} mm, "
                 f"{self.samples} samples, seed {self.seed}",
                 f"{'link':<22} {'link':<22} {'decision':<13} {'min mm':>8} {'max mm':>8}"]
        for d in sorted(self.decisions, key=lambda d: (DECISIONS.index(d.decision), d.links)):
            lines.append(f"{d.links[0]:<22} {d.links[1]:<22} {d.decision:<13} {mm(d.min_distance_m):>8} "
                         f"{mm(d.max_distance_m):>8}")
        return "\n".join(lines)


@dataclass(frozen=True)
class Settings:
    """How to derive the matrix (station file: robot.self_collision)."""

    margin_m: float = MARGIN_M
    samples: int = SAMPLES
    seed: int = 0
    add: tuple = field(default_factory=tuple)
    remove: tuple = field(default_factory=tuple)


def _shape_key(g: coal.CollisionGeometry):
    if isinstance(g, coal.Box):
        return ["box", list(np.asarray(g.halfSide, float))]
    if isinstance(g, coal.Sphere):
        return ["sphere", float(g.radius)]
    if isinstance(g, (coal.Capsule, coal.Cylinder)):
        return [type(g).__name__, float(g.radius), float(g.halfLength)]
    if isinstance(g, coal.ConvexBase):
        return ["convex", np.asarray(g.points(), float).round(12).tolist()]
    if isinstance(g, coal.BVHModelBase):
        return ["mesh", np.asarray(g.vertices(), float).round(12).tolist(), int(g.num_tris)]
    return [type(g).__name__]


def cache_key(robot: Robot, clearance: float, s: Settings) -> str:
    m = robot.model
    kin = [[int(m.parents[j]), m.joints[j].shortname(), np.asarray(m.jointPlacements[j].homogeneous).round(12).tolist()]
           for j in range(1, m.njoints)]
    axes = [np.asarray(m.joints[j].extract().axis).tolist() if "Unaligned" in m.joints[j].shortname() else None
            for j in range(1, m.njoints)]
    bodies = [[ln, int(g.parentJoint), np.asarray(g.placement.homogeneous).round(12).tolist(), _shape_key(g.geometry)]
              for g, ln in zip(robot.geometry.geometryObjects, robot.link_of)]
    return store.key_of("selfcollision", store.source_digest("geometry/selfcollision.py"), kin, axes,
                        m.lowerPositionLimit.round(12).tolist(), m.upperPositionLimit.round(12).tolist(), bodies,
                        float(clearance), float(s.margin_m), int(s.samples), int(s.seed))


class _Pairs:
    """Every body pair of the robot, their exact distance (pinocchio's geometry model, in C++) and a
    bounding-sphere lower bound at a configuration."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model, self.data = robot.model, robot.model.createData()
        self.objs = list(robot.geometry.geometryObjects)
        self.c, self.r = bounding_spheres(self.objs)
        self.joint = np.array([g.parentJoint for g in self.objs])
        n = len(self.objs)
        self.gm = robot.geometry.copy()
        self.index = -np.ones((n, n), int)
        for i in range(n):
            for k in range(i + 1, n):
                self.index[i, k] = self.index[k, i] = len(self.gm.collisionPairs)
                self.gm.addCollisionPair(pin.CollisionPair(i, k))
        self.gd = pin.GeometryData(self.gm)
        for req in self.gd.distanceRequests:
            req.gjk_tolerance = GJK_TOLERANCE
        self._moving = sorted(set(int(j) for j in self.joint))

    def place(self, q: np.ndarray):
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.gm, self.gd)
        oMi = self.data.oMi.tolist()  # copies: faster than indexing pinocchio's vector element by element
        R = np.empty((self.model.njoints, 3, 3))
        T = np.zeros((self.model.njoints, 3))
        for j in self._moving:
            R[j], T[j] = oMi[j].rotation, oMi[j].translation
        centres = np.einsum("oij,oj->oi", R[self.joint], self.c) + T[self.joint]
        gaps = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=2)
        self.B = gaps - self.r[:, None] - self.r[None, :]  # bounding-sphere lower bounds of every body pair

    def bound(self, i: int, k: int) -> float:
        return float(self.B[i, k])

    def distance(self, i: int, k: int) -> float:
        return float(pin.computeDistance(self.gm, self.gd, int(self.index[i, k])).min_distance)

    def link_distance(self, bodies, below: float = math.inf) -> float:
        """The smallest distance of the body pairs (an index pair of arrays), exact where it can be below
        ``below`` (else a lower bound that is at least ``below``)."""
        ii, kk = bodies
        b = self.B[ii, kk]
        order = np.argsort(b)
        best = math.inf
        for o in order:
            lb = float(b[o])
            if lb >= min(best, below):
                return best if best < math.inf else lb
            best = min(best, self.distance(int(ii[o]), int(kk[o])))
        return best


def _adjacent(model: pin.Model, ja: int, jb: int) -> bool:
    return model.parents[jb] == ja or model.parents[ja] == jb


def derive(robot: Robot, clearance: float, settings: Settings = Settings()) -> SelfCollisionMatrix:
    """The self-collision matrix of the robot with its tool at clearance d_c (see the module doc), from
    the cache when it was derived before; the station's explicit additions and removals applied."""
    import time

    key = cache_key(robot, clearance, settings)
    cached = store.load_json("selfcollision", key)
    if cached is not None:
        try:
            return SelfCollisionMatrix.from_json(cached).with_changes(settings.add, settings.remove)
        except (KeyError, TypeError, ValueError):
            pass
    t0 = time.perf_counter()
    m = _derive(robot, float(clearance), settings, key)
    m = SelfCollisionMatrix(m.decisions, m.clearance_m, m.margin_m, m.samples, m.seed, key,
                            time.perf_counter() - t0)
    store.save_json("selfcollision", key, m.to_json())
    return m.with_changes(settings.add, settings.remove)


def _derive(robot: Robot, d_c: float, s: Settings, key: str) -> SelfCollisionMatrix:
    model = robot.model
    P = _Pairs(robot)
    links = sorted(set(robot.link_of))
    bodies_of = {ln: [i for i, x in enumerate(robot.link_of) if x == ln] for ln in links}
    joint_of = {ln: int(P.joint[bodies_of[ln][0]]) for ln in links}
    threshold = d_c + s.margin_m
    decisions: dict[tuple[str, str], PairDecision] = {}
    sampled: dict[tuple[str, str], list] = {}
    for ia, a in enumerate(links):
        for b in links[ia + 1:]:
            ja, jb = joint_of[a], joint_of[b]
            if ja == jb:
                decisions[(a, b)] = PairDecision((a, b), "rigid")
            elif TOOL_LINK not in (a, b) and _adjacent(model, ja, jb):
                decisions[(a, b)] = PairDecision((a, b), "adjacent")
            else:
                ik = np.array([(i, k) for i in bodies_of[a] for k in bodies_of[b]], int).reshape(-1, 2)
                sampled[(a, b)] = [(ik[:, 0], ik[:, 1]), math.inf, -math.inf, None, False, []]
                # bodies, min, max (a lower bound where skipped), q at min, seen apart, successive minima
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    from scipy.stats import qmc  # here, not at the top: a segment job never samples (0.2 s of imports)

    sobol = qmc.Sobol(d=model.nq, scramble=True, seed=s.seed)
    n2 = 1 << max(0, math.ceil(math.log2(max(1, s.samples))))
    Q = lo + (hi - lo) * sobol.random(n2)[: s.samples]
    open_ = set(sampled)
    for q in Q:
        if not open_:
            break
        P.place(q)
        for pair in list(open_):
            rec = sampled[pair]
            # exact where it can lower the minimum seen, or where the pair was never seen apart yet
            need = rec[1] if rec[4] else math.inf
            d = P.link_distance(rec[0], below=need)
            if d < rec[1]:
                rec[1], rec[3] = d, q.copy()
                rec[5] = (rec[5] + [rec[3]])[-REFINE_STARTS:]
            rec[2] = max(rec[2], d)
            if d >= d_c:
                rec[4] = True
            if rec[1] <= threshold and rec[4]:
                open_.discard(pair)  # within d_c + margin somewhere and apart somewhere: checked
    for pair, (bodies, dmin, dmax, qmin, apart, starts) in sampled.items():
        if dmin > threshold:  # looks never close: refine before dropping it
            dmin, qmin = _refine(P, bodies, starts, dmin, qmin, joint_of[pair[0]], joint_of[pair[1]], threshold)
        decision = "checked" if dmin <= threshold and apart else ("always_close" if not apart else "never_close")
        decisions[pair] = PairDecision(pair, decision, float(dmin), float(dmax),
                                       tuple(float(x) for x in (qmin if qmin is not None else [])))
    return SelfCollisionMatrix(tuple(decisions[p] for p in sorted(decisions)), d_c, float(s.margin_m),
                               int(s.samples), int(s.seed), key)


def _refine(P: _Pairs, bodies, starts, dmin: float, qmin, ja: int, jb: int, threshold: float):
    """The smallest distance of a pair that looks never close, searched harder over the joints between
    its links (the only ones its distance depends on): a grid over those joints where there are at
    most three (``REFINE_GRID`` points in all), then local minimisations (Powell within the joint
    limits) from the best grid points and the last samples that lowered its smallest distance. The
    smallest distance found and its configuration."""
    model = P.model
    lo_j, hi_j = min(ja, jb), max(ja, jb)
    free = [model.joints[j].idx_q for j in range(lo_j + 1, hi_j + 1)]
    lo, hi = model.lowerPositionLimit[free], model.upperPositionLimit[free]
    if not free:
        return dmin, qmin
    best, qbest = dmin, qmin

    def f(x, base):
        nonlocal best, qbest
        q = base.copy()
        q[free] = np.clip(x, lo, hi)
        P.place(q)
        d = P.link_distance(bodies)
        if d < best:
            best, qbest = d, q
        return d

    starts = list(reversed(starts))  # the closest sample first
    if len(free) <= 3:
        g = int(REFINE_GRID ** (1 / len(free)))
        axes = [np.linspace(a, b, g) for a, b in zip(lo, hi)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(free))
        d = np.array([f(x, qmin) for x in grid])
        for i in np.argsort(d)[:REFINE_STARTS]:
            q0 = qmin.copy()
            q0[free] = grid[i]
            starts.insert(0, q0)
    from scipy.optimize import minimize  # here, not at the top (as qmc above)

    for q0 in starts:
        if best <= threshold:
            break
        minimize(f, q0[free], args=(q0,), method="Powell", bounds=list(zip(lo, hi)),
                 options={"xtol": 1e-5, "ftol": 1e-8, "maxfev": REFINE_EVALS})
    return best, qbest


def settings_of(file, r: dict, robot: Robot) -> Settings | None:
    """robot.self_collision of a station as derivation settings, its pairs checked against the robot's
    links; None where the station lists the pairs itself or turns the derivation off."""
    sc = r.get("self_collision", {})
    if "self_collision_pairs" in r:
        # the schema fills in robot.self_collision's defaults: only a value a station set conflicts
        defaults = {"derive": True, "margin_m": MARGIN_M, "samples": SAMPLES, "seed": 0, "add": [], "remove": []}
        if any(k not in defaults or v != defaults[k] for k, v in sc.items()):
            raise StationError(file, "robot.self_collision", "give either self_collision_pairs (the whole list) "
                                                            "or self_collision (a derivation), not both")
        return None
    if not sc.get("derive", True):
        if sc.get("add") or sc.get("remove"):
            raise StationError(file, "robot.self_collision", "add and remove change a derived list; derive is false")
        return None
    links = set(robot.link_of)
    for key in ("add", "remove"):
        for i, pair in enumerate(sc.get(key, [])):
            for x in pair:
                if x not in links:
                    raise StationError(file, f"robot.self_collision.{key}[{i}]", f"no link '{x}' with collision "
                                       "geometry", f"links: {', '.join(sorted(links))}")
    return Settings(float(sc.get("margin_m", MARGIN_M)), int(sc.get("samples", SAMPLES)), int(sc.get("seed", 0)),
                    tuple(tuple(p) for p in sc.get("add", [])), tuple(tuple(p) for p in sc.get("remove", [])))


def with_derived_pairs(file, r: dict, robot: Robot, clearance: float) -> tuple[Robot, SelfCollisionMatrix | None]:
    """The robot with the self pairs a station asks for: derived (the default, :func:`derive`) or its
    own list; and the derived matrix (None where not derived)."""
    import dataclasses

    s = settings_of(file, r, robot)
    if s is None:
        return robot, None
    matrix = derive(robot, clearance, s)
    return dataclasses.replace(robot, self_pairs=matrix.pairs), matrix
