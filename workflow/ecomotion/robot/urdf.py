"""A URDF as ROS tools read it: its collision mesh URIs resolved to files, xacro refused.

Mesh ``filename`` attributes of ``<collision>`` elements may be

- ``package://<name>/<path>``: ``<path>`` inside the folder of package ``<name>``, found, in this
  order, in the station's ``robot.packages`` mapping (``{name: folder}``, folders relative to the
  station file), among the URDF's parent folders (a parent folder called ``<name>``, or a folder
  ``<name>`` beside one; a description package's ``urdf/`` folder sits inside its package, and a
  workspace's packages sit side by side), and in ``ROS_PACKAGE_PATH`` (an entry called ``<name>``, a
  folder ``<name>`` in an entry, or a folder of that name holding a ``package.xml`` up to three levels
  below one), as ``rospack`` and RViz find packages;
- ``file://<absolute path>``, an absolute path, or a path relative to the URDF's folder.

:func:`read_urdf` returns the URDF text with every collision mesh made an absolute path, for
pinocchio's ``buildModelFromXML`` and ``buildGeomFromUrdfString``; a mesh that cannot be found is
one :class:`~ecomotion.errors.StationError` naming the URI and where it was looked for. Visual
meshes are left alone here: :mod:`ecomotion.robot.visuals` resolves them (with :func:`resolve_uri`) when
the robot is drawn. A xacro file (``.xacro``, ``xacro:`` elements,
``${...}`` or ``$(...)`` substitutions) is refused with the command that expands it.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote

from ..errors import StationError

XACRO_NAMESPACES = ("http://wiki.ros.org/xacro", "http://www.ros.org/wiki/xacro")
ROS_SEARCH_DEPTH = 3  # levels below a ROS_PACKAGE_PATH entry searched for a package.xml


@dataclass(frozen=True)
class UrdfText:
    """A URDF's text with its collision meshes resolved, and the files it reads."""

    path: Path
    xml: str
    meshes: tuple[Path, ...]  # every collision mesh file, absolute, in the order of the URDF


def read_urdf(file, field: str, urdf: Path, packages: dict[str, Path] | None = None) -> UrdfText:
    """The URDF at ``urdf`` with its collision mesh URIs resolved (see the module doc); ``packages``
    maps package names to folders (the station's ``robot.packages``, already absolute)."""
    urdf = Path(urdf)
    text = urdf.read_text(encoding="utf-8", errors="replace")
    _refuse_xacro(file, field, urdf, text)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise StationError(file, field, f"URDF {urdf.name} does not parse: not well-formed XML: {e}") from None
    meshes = []
    for coll in root.iter("collision"):
        for mesh in coll.iter("mesh"):
            uri = mesh.get("filename", "")
            path = resolve_uri(file, field, urdf, uri, packages or {})
            mesh.set("filename", str(path))
            meshes.append(path)
    return UrdfText(urdf, ET.tostring(root, encoding="unicode"), tuple(meshes))


def _refuse_xacro(file, field: str, urdf: Path, text: str) -> None:
    hint = f"expand it first: xacro {urdf.name} > {urdf.name.removesuffix('.xacro').removesuffix('.urdf')}.urdf"
    if urdf.suffix == ".xacro":
        raise StationError(file, field, f"URDF {urdf.name} is a xacro file", hint)
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return  # read_urdf names the XML error
    for el in root.iter():
        tag = el.tag if isinstance(el.tag, str) else ""
        if any(tag.startswith("{" + ns + "}") for ns in XACRO_NAMESPACES) or tag.startswith("xacro:"):
            raise StationError(file, field, f"URDF {urdf.name} is a xacro file (element <{tag.split('}')[-1]}>)",
                               hint)
        for value in el.attrib.values():
            if "${" in value or "$(" in value:
                raise StationError(file, field, f"URDF {urdf.name} is a xacro file (substitution '{value}')", hint)


def resolve_uri(file, field: str, urdf: Path, uri: str, packages: dict[str, Path]) -> Path:
    """The file of one mesh URI of ``urdf`` (see the module doc); refuses what is not found."""
    where = f"URDF {urdf.name}: mesh '{uri}'"
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        name, _, inner = rest.partition("/")
        if not name or not inner:
            raise StationError(file, field, f"{where} is not of the form package://<package>/<path>")
        folder, searched = find_package(name, urdf, packages)
        if folder is None:
            raise StationError(file, field, f"{where}: package '{name}' not found ({searched})",
                               f"map it in the station file: robot: packages: {{{name}: <its folder>}}")
        path = folder / unquote(inner)
        if not path.is_file():
            raise StationError(file, field, f"{where}: no file {inner} in package '{name}' at {folder}")
        return path.resolve()
    if uri.startswith("file://"):
        path = Path(unquote(uri[len("file://"):]))
    elif "://" in uri:
        raise StationError(file, field, f"{where}: only package://, file:// and plain paths are supported")
    else:
        path = Path(uri)
    path = path if path.is_absolute() else urdf.parent / path
    if not path.is_file():
        raise StationError(file, field, f"{where}: file not found: {path}",
                           "a relative mesh path is read from the URDF's folder")
    return path.resolve()


def find_package(name: str, urdf: Path, packages: dict[str, Path]) -> tuple[Path | None, str]:
    """The folder of package ``name`` and, if not found, a note of where it was looked for."""
    if name in packages:
        return Path(packages[name]), ""
    for parent in Path(urdf).resolve().parents:
        if parent.name == name:
            return parent, ""
        if (parent / name).is_dir():
            return parent / name, ""
    ros = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    for entry in ros:
        if entry.name == name and entry.is_dir():
            return entry, ""
        if (entry / name).is_dir():
            return entry / name, ""
    for entry in ros:
        found = _crawl(entry, name, ROS_SEARCH_DEPTH)
        if found is not None:
            return found, ""
    searched = "searched robot.packages, the URDF's parent folders" + \
        (" and ROS_PACKAGE_PATH" if ros else "; ROS_PACKAGE_PATH is not set")
    return None, searched


def _crawl(entry: Path, name: str, depth: int) -> Path | None:
    """A folder ``name`` holding a package.xml at most ``depth`` levels below ``entry``."""
    if depth < 0 or not entry.is_dir():
        return None
    try:
        children = sorted(p for p in entry.iterdir() if p.is_dir() and not p.name.startswith("."))
    except OSError:
        return None
    for c in children:
        if c.name == name and (c / "package.xml").is_file():
            return c
    for c in children:
        found = _crawl(c, name, depth - 1)
        if found is not None:
            return found
    return None
