"""The robot's visual bodies: its URDF's visual elements on the robot's model, with their colours and meshes.

What is drawn of a robot (the playback page, the MCAP scene) is what its URDF's ``<visual>`` elements
show. Each becomes a :class:`Visual`, named as pinocchio's visual GeometryModel names it (``<link>_<k>``,
k its order in the link): its kind (box, cylinder, sphere, mesh), sizes, its placement in the frame of
the joint that moves the link (the link's body frame in the robot's model, so after the base placement,
the locked joints and the tool, times the element's ``<origin>``: pinocchio's
``buildGeomFromUrdf(model, urdf, GeometryType.VISUAL)`` places it the same), its colour (the rgba of its
``<material>``, given inline or by name at the robot's top level; None where none is given) and, for a
mesh, its vertices (scaled by the element's ``scale``) and triangles as coal's assimp loader reads the
file (what pinocchio loads: STL, Collada, OBJ, ...). A mesh file is read once per content and scale and
kept in the store (:mod:`ecomotion.robot.store`): a UR10's Collada meshes take seconds to parse.

Mesh URIs resolve as the collision meshes' (:func:`ecomotion.robot.urdf.resolve_uri`: ``package://``,
``file://``, paths, the station's ``robot.packages``). A link whose visual cannot be read (its mesh not
found, unreadable, empty) gets no visuals and a note saying why: it is drawn from its collision bodies.
:func:`visual_mesh_files` lists the mesh files a URDF's visuals read, for the jobs' params.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import StationError
from . import store


@dataclass(frozen=True)
class Visual:
    """One visual element: ``kind`` box (``dims`` = size x, y, z), cylinder (radius, length; axis z), sphere
    (radius,) or mesh (``mesh`` = vertices [m], triangles), at ``placement`` (4 x 4) in the frame of joint
    ``joint``; ``rgba`` its material's colour or None."""

    name: str
    link: str
    joint: int
    kind: str
    dims: tuple
    placement: np.ndarray
    rgba: tuple | None = None
    mesh: tuple | None = None


def _floats(text: str | None, n: int, default: tuple | None) -> tuple:
    if text is None:
        if default is None:
            raise ValueError(f"a size of {n} numbers is missing")
        return default
    v = tuple(float(x) for x in text.split())
    if len(v) != n:
        raise ValueError(f"'{text}' has {len(v)} numbers, not {n}")
    return v


def _origin(el: ET.Element) -> pin.SE3:
    """The element's ``<origin xyz rpy>`` (URDF: R = Rz(yaw) Ry(pitch) Rx(roll))."""
    o = el.find("origin")
    if o is None:
        return pin.SE3.Identity()
    xyz = _floats(o.get("xyz"), 3, (0.0, 0.0, 0.0))
    rpy = _floats(o.get("rpy"), 3, (0.0, 0.0, 0.0))
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))


def _materials(root: ET.Element) -> dict[str, tuple]:
    """Name -> rgba of the robot's top-level materials that give a colour."""
    out = {}
    for m in root.findall("material"):
        c = m.find("color")
        if m.get("name") and c is not None and c.get("rgba"):
            out[m.get("name")] = _floats(c.get("rgba"), 4, (1.0, 1.0, 1.0, 1.0))
    return out


def _rgba(visual: ET.Element, materials: dict[str, tuple]) -> tuple | None:
    m = visual.find("material")
    if m is None:
        return None
    c = m.find("color")
    if c is not None and c.get("rgba"):
        return _floats(c.get("rgba"), 4, (1.0, 1.0, 1.0, 1.0))
    return materials.get(m.get("name", ""))


def load_mesh(path: str | Path, scale=(1.0, 1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) [m], triangles (m, 3)) of a mesh file scaled per axis, as coal's assimp loader (the one
    pinocchio uses) reads it; kept in the store by the file's content and the scale."""
    import coal

    from .hulls import mesh_arrays

    scale = np.asarray(scale, float)
    key = store.key_of("visual mesh", store.source_digest("robot/visuals.py"), store.file_digest(path), scale)
    cached = store.load_arrays("visual_meshes", key)
    if cached is not None:
        return cached[0], cached[1]
    bvh = coal.MeshLoader(coal.NODE_TYPE.BV_AABB).load(str(path), scale)
    v, f = mesh_arrays(bvh)
    store.save_arrays("visual_meshes", key, [v, f])
    return v, f


def _geometry(g: ET.Element, urdf: Path, packages: dict, file) -> tuple[str, tuple, Path | None, tuple]:
    """(kind, dims, mesh file or None, mesh scale) of a ``<geometry>`` element."""
    from .urdf import resolve_uri

    if g.find("box") is not None:
        return "box", _floats(g.find("box").get("size"), 3, None), None, ()
    if g.find("cylinder") is not None:
        c = g.find("cylinder")
        return "cylinder", (float(c.get("radius")), float(c.get("length"))), None, ()
    if g.find("sphere") is not None:
        return "sphere", (float(g.find("sphere").get("radius")),), None, ()
    if g.find("mesh") is not None:
        m = g.find("mesh")
        path = resolve_uri(file, "robot", urdf, m.get("filename", ""), packages)
        return "mesh", (), path, _floats(m.get("scale"), 3, (1.0, 1.0, 1.0))
    raise ValueError("its geometry is none of box, cylinder, sphere, mesh")


def robot_visuals(model: pin.Model, urdf: str | Path, packages: dict | None = None,
                  file="(robot)") -> tuple[list[Visual], dict[str, str]]:
    """Every visual element of the URDF placed on ``model`` (the robot's own, with its body frames named as the
    URDF's links), and per link whose visuals could not be read the reason (drawn from its collision bodies)."""
    urdf = Path(urdf)
    root = ET.parse(urdf).getroot()
    materials = _materials(root)
    out, failed = [], {}
    for link in root.findall("link"):
        name = link.get("name")
        elements = link.findall("visual")
        if not elements:
            continue
        if not model.existFrame(name, pin.FrameType.BODY):
            failed[name] = "the robot's model has no frame of this link"
            continue
        frame = model.frames[model.getFrameId(name, pin.FrameType.BODY)]
        mine = []
        try:
            for k, el in enumerate(elements):
                g = el.find("geometry")
                if g is None:
                    raise ValueError(f"visual {k} has no geometry")
                kind, dims, path, scale = _geometry(g, urdf, dict(packages or {}), file)
                mesh = None
                if path is not None:
                    mesh = load_mesh(path, scale)
                    if len(mesh[1]) == 0:
                        raise ValueError(f"the mesh {path.name} has no triangles")
                M = np.asarray((frame.placement * _origin(el)).homogeneous, float)
                mine.append(Visual(f"{name}_{k}", name, int(frame.parentJoint), kind, dims, M, _rgba(el, materials),
                                   mesh))
        except StationError as e:  # a mesh URI that does not resolve: the reason alone, it names the URI
            failed[name] = e.reason
            continue
        except (ValueError, TypeError, RuntimeError) as e:  # a malformed element, a file assimp cannot read
            failed[name] = str(e)
            continue
        out += mine
    return out, failed


@lru_cache(maxsize=64)
def visual_mesh_files(urdf: str, packages: tuple = ()) -> tuple[tuple[str, str], ...]:
    """(URI, sha256 of the file) of every mesh the URDF's visuals read, in the URDF's order; a URI that does
    not resolve is listed with the digest "missing" (the playback draws that link from its collision bodies)."""
    from .urdf import resolve_uri

    root = ET.parse(urdf).getroot()
    out = []
    for link in root.findall("link"):
        for m in link.iterfind("visual/geometry/mesh"):
            uri = m.get("filename", "")
            try:
                out.append((uri, store.file_digest(resolve_uri("(robot)", "robot", Path(urdf), uri, dict(packages)))))
            except StationError:
                out.append((uri, "missing"))
    return tuple(out)
