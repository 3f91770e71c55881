"""What the figures draw, as plain points: collision bodies, the robot as a stick figure, clipping.

Wireframes and faces of collision bodies, the robot as a stick figure, polygon clipping. numpy and
pinocchio only (no matplotlib); shapes are read from the coal geometry of each body, not from the
station file.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin


def _circle(radius: float, z: float, k: int = 32) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, k + 1)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full_like(a, z)])


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    c = _box_corners(lo, hi)
    return [c[[a, b]] for a in range(8) for b in range(a + 1, 8) if np.sum(np.abs(c[a] - c[b]) > 1e-12) == 1]


def _box_faces(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    c = _box_corners(lo, hi)
    idx = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [c[list(f)] for f in idx]


def _bounding_box(geometry) -> tuple[np.ndarray, np.ndarray]:
    geometry.computeLocalAABB()
    bb = geometry.aabb_local
    return np.asarray(bb.min_), np.asarray(bb.max_)


def _placed(body, pieces: list[np.ndarray]) -> list[np.ndarray]:
    M = body.placement
    return [pts @ M.rotation.T + M.translation for pts in pieces]


def body_lines(body) -> list[np.ndarray]:
    """Wireframe polylines (each (m, 3), station frame) of a collision body (a mesh: its bounding box)."""
    g = body.geometry
    lines: list[np.ndarray] = []
    if isinstance(g, coal.Box):
        h = np.asarray(g.halfSide, float)
        lines = _box_edges(-h, h)
    elif isinstance(g, (coal.Cylinder, coal.Capsule)):
        r, h = float(g.radius), float(g.halfLength)
        lines += [_circle(r, -h), _circle(r, h)]
        for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            lines.append(np.array([[r * np.cos(a), r * np.sin(a), -h], [r * np.cos(a), r * np.sin(a), h]]))
        if isinstance(g, coal.Capsule):
            t = np.linspace(0, np.pi / 2, 9)
            for a in (0.0, np.pi / 2):
                for sgn in (-1, 1):
                    arc = np.column_stack([r * np.cos(t), np.zeros_like(t), sgn * (h + r * np.sin(t))])
                    for flip in (1, -1):
                        p = arc * [flip, 1, 1]
                        lines.append(p @ np.array([[np.cos(a), np.sin(a), 0], [-np.sin(a), np.cos(a), 0], [0, 0, 1]]))
    elif isinstance(g, coal.Sphere):
        c = _circle(float(g.radius), 0.0)
        lines += [c, c[:, [0, 2, 1]], c[:, [2, 0, 1]]]
    else:
        lines = _box_edges(*_bounding_box(g))
    return _placed(body, lines)


def body_faces(body, k: int = 24) -> list[np.ndarray]:
    """Surface polygons (each (m, 3), station frame) of a collision body, for translucent drawing."""
    g = body.geometry
    if isinstance(g, coal.Box):
        h = np.asarray(g.halfSide, float)
        faces = _box_faces(-h, h)
    elif isinstance(g, (coal.Cylinder, coal.Capsule)):
        r, h = float(g.radius), float(g.halfLength)
        if isinstance(g, coal.Capsule):
            h += r / 2  # drawn as a cylinder that covers most of the caps
        a = np.linspace(0, 2 * np.pi, k + 1)
        ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
        faces = [np.array([[*ring[i], -h], [*ring[i + 1], -h], [*ring[i + 1], h], [*ring[i], h]]) for i in range(k)]
        faces += [np.column_stack([ring[:-1], np.full(k, z)]) for z in (-h, h)]
    elif isinstance(g, coal.Sphere):
        r = float(g.radius)
        th, ph = np.linspace(0, np.pi, 9), np.linspace(0, 2 * np.pi, 17)
        P = lambda t, p: r * np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])  # noqa: E731
        faces = [np.array([P(th[i], ph[j]), P(th[i + 1], ph[j]), P(th[i + 1], ph[j + 1]), P(th[i], ph[j + 1])])
                 for i in range(8) for j in range(16)]
    else:
        faces = _box_faces(*_bounding_box(g))
    return _placed(body, faces)


def clip_polygon(poly: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman clipping of a planar polygon (m, 3) to the box [lo, hi]; may return no points."""
    pts = list(poly)
    for axis in range(3):
        for bound, sign in ((lo[axis], 1.0), (hi[axis], -1.0)):
            out = []
            for i, cur in enumerate(pts):
                prev = pts[i - 1]
                din, dprev = sign * (cur[axis] - bound), sign * (prev[axis] - bound)
                if din >= 0:
                    if dprev < 0:
                        out.append(prev + (cur - prev) * (dprev / (dprev - din)))
                    out.append(cur)
                elif dprev >= 0:
                    out.append(prev + (cur - prev) * (dprev / (dprev - din)))
            pts = out
            if not pts:
                return np.empty((0, 3))
    return np.array(pts)


def densify(line: np.ndarray, step: float = 0.01) -> np.ndarray:
    """A polyline with extra points every ``step`` [m], so that clipping at the axes hides only what is outside."""
    out = [line[:1]]
    for a, b in zip(line[:-1], line[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(1, k + 1)[:, None] / k))
    return np.vstack(out)


def robot_points(robot, q: np.ndarray) -> np.ndarray:
    """The robot at q as a stick figure: base on the floor, joint origins, flange, TCP (station frame)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    pts = [data.oMi[i].translation.copy() for i in range(1, robot.model.njoints)]
    pts.append(data.oMf[robot.model.getFrameId("tool0")].translation.copy())
    pts.append(data.oMf[robot.tcp_frame].translation.copy())
    base = robot.model.jointPlacements[1].translation.copy()
    base[2] = 0.0 if base[2] > 0 else base[2]
    return np.vstack([base, pts])

