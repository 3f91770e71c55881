"""The whole cycle played in 3D in the browser: one self-contained HTML page built with meshcat.

The page is meshcat's own viewer (its bundled three.js build, ``meshcat/viewer/dist/main.min.js``, inlined
as meshcat's static HTML export does) fed with meshcat's own scene commands (``meshcat.commands``,
msgpack-encoded, embedded in base64): the cell's bodies, every robot as its URDF shows it (its links'
visuals in their materials' colours, meshes embedded as triangle lists; a link without visuals drawn from
its collision bodies) with its tool's collision bodies (:func:`ecomotion.export.shapes.drawn_bodies`), and
one animation per variant of the motion (the
optimised cycle, the velocity-tuned one) with a keyframe every 1/fps seconds from 0 and one at the end,
each keyframe every joint's pose from pinocchio's forward kinematics of the planned q(t). Meshcat's
controls play, pause, reset and scrub (its ``time`` slider); a small panel of the page switches the
variant (keeping the time) and reads out the time and what each robot does then (move, approach, weld,
depart, wait). The page loads nothing: no URL but its own data.

:func:`keyframe_times` are the animation's times, :func:`playback_page` the page.
"""

from __future__ import annotations

import base64
import html
import json
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .rates import FPS
from .shapes import Shape, joint_poses

VARIANT_TITLES = {"optimized": "optimised", "velocity_tuned": "velocity tuned", "takt": "allocation at takt"}
ROBOT_COLORS = (0xE8A33D, 0x4F86C6, 0x6AAA64, 0xB565A7)  # one per robot of a cell
TOOL_COLOR = 0x555555
CELL_COLOR = 0x9AA5B1
_NS = uuid.UUID("5b0a4cf2-7f7e-4b0e-8f1e-3d5b1c0c9a11")


@dataclass(frozen=True)
class PlaybackRobot:
    """A robot of the page: its name (a path element), its model and its drawable bodies per joint."""

    name: str
    robot: object  # ecomotion.robot.robot.Robot
    shapes: list  # (joint index, Shape) (ecomotion.export.shapes.drawn_bodies)
    tool_names: frozenset = frozenset()  # the shapes drawn in the tool's colour


@dataclass(frozen=True)
class Variant:
    """One motion of the whole cycle: per robot an object with ``duration`` and ``sample(times) -> (q, qd)``
    (:class:`ecomotion.dynamics.motion.Motion`) and its phases (kind, label, start [s], end [s])."""

    motions: dict
    phases: dict


def keyframe_times(duration: float, fps: float = FPS) -> np.ndarray:
    """0, 1/fps, 2/fps, ... below ``duration``, and ``duration`` itself: the whole cycle, the last frame its end."""
    k = int(np.ceil(duration * fps - 1e-9))
    return np.append(np.arange(k) / fps, duration) if duration > 0 else np.zeros(1)


def _path(*parts: str) -> str:
    return "/" + "/".join(p.replace("/", "_") for p in parts)


def _geometry(shape: Shape):
    """[(meshcat geometry, extra 4x4 in the shape's frame)] of one shape (a capsule: a cylinder and two spheres)."""
    import meshcat.geometry as g

    # meshcat's cylinder runs along y; the shapes' along z
    to_z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
    if shape.kind == "box":
        return [(g.Box(list(shape.dims)), np.eye(4))]
    if shape.kind == "sphere":
        return [(g.Sphere(shape.dims[0]), np.eye(4))]
    if shape.kind == "cylinder":
        return [(g.Cylinder(shape.dims[1], shape.dims[0]), to_z)]
    if shape.kind == "capsule":
        r, length = shape.dims
        ends = []
        for s in (-1.0, 1.0):
            T = np.eye(4)
            T[2, 3] = s * length / 2
            ends.append((g.Sphere(r), T))
        return [(g.Cylinder(length, r), to_z)] + ends if length > 0 else ends
    if shape.kind == "mesh":
        v, f = shape.mesh
        return [(g.TriangularMeshGeometry(v, f), np.eye(4))]
    raise ValueError(f"cannot draw {shape.name}: unknown kind {shape.kind}")


class _Commands:
    """Meshcat commands lowered and msgpack-encoded, in order (what meshcat's server sends a viewer)."""

    def __init__(self):
        self.packets: list[bytes] = []

    def add(self, cmd) -> None:
        import umsgpack

        self.packets.append(umsgpack.packb(cmd.lower()))

    def transform(self, path: str, T: np.ndarray) -> None:
        from meshcat.commands import SetTransform
        from meshcat.path import Path as MPath

        self.add(SetTransform(np.asarray(T, float), MPath().append(path)))

    def shape(self, path: str, shape: Shape, color: int, opacity: float = 1.0) -> None:
        import meshcat.geometry as g
        from meshcat.commands import SetObject
        from meshcat.path import Path as MPath

        self.transform(path, shape.placement)
        for k, (geom, T) in enumerate(_geometry(shape)):
            sub = f"{path}/{k}"
            geom.uuid = str(uuid.uuid5(_NS, sub + "/geometry"))
            mat = g.MeshLambertMaterial(color=color, opacity=opacity)
            mat.uuid = str(uuid.uuid5(_NS, sub + "/material"))
            obj = g.Mesh(geom, mat)
            obj.uuid = str(uuid.uuid5(_NS, sub))
            self.transform(sub, T)
            self.add(SetObject(obj, path=MPath().append(sub)))

    def property(self, path: str, name: str, value) -> None:
        from meshcat.commands import SetProperty
        from meshcat.path import Path as MPath

        self.add(SetProperty(name, value, MPath().append(path)))


def _joint_nodes(pr: PlaybackRobot) -> list[int]:
    """The joints that carry bodies, the universe (0) left out: it does not move."""
    return sorted({j for j, _ in pr.shapes if j > 0} | set(range(1, pr.robot.model.njoints)))


def joint_path(pr: PlaybackRobot, j: int) -> str:
    return _path("robots", pr.name, pr.robot.model.names[j])


def animation_packet(robots: list[PlaybackRobot], variant: Variant, fps: float = FPS) -> tuple[bytes, float, int]:
    """A meshcat ``set_animation`` command of one variant (keyframes :func:`keyframe_times` of the longest
    robot's motion, every robot's joints posed by forward kinematics), its duration and number of frames."""
    import umsgpack
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.commands import SetAnimation
    from meshcat.path import Path as MPath

    duration = max(float(variant.motions[pr.name].duration) for pr in robots)
    times = keyframe_times(duration, fps)
    anim = Animation(default_framerate=fps)
    for pr in robots:
        m = variant.motions[pr.name]
        q, _ = m.sample(np.minimum(times, m.duration))
        poses = np.array([joint_poses(pr.robot, qi) for qi in q])  # (frames, njoints, 4, 4)
        for j in _joint_nodes(pr):
            clip = AnimationClip(fps=fps)
            pos = poses[:, j, :3, 3]
            quat = _quaternions(poses[:, j, :3, :3])  # x, y, z, w as three.js wants
            tr = clip.tracks
            frames = list(times * fps)
            tr["position"] = AnimationTrack("position", "vector3", frames, [list(map(float, p)) for p in pos])
            tr["quaternion"] = AnimationTrack("quaternion", "quaternion", frames, [list(map(float, x)) for x in quat])
            anim.clips[MPath().append(joint_path(pr, j))] = clip
    return umsgpack.packb(SetAnimation(anim, play=False, repetitions=1).lower()), duration, len(times)


def _quaternions(R: np.ndarray) -> np.ndarray:
    """(n, 4) x, y, z, w of rotation matrices, the sign kept continuous from frame to frame."""
    import pinocchio as pin

    out = np.array([pin.Quaternion(r).coeffs() for r in R])
    for i in range(1, len(out)):
        if np.dot(out[i], out[i - 1]) < 0:
            out[i] = -out[i]
    return out


def shape_color(pr: PlaybackRobot, shape: Shape, i: int) -> tuple[int, float]:
    """(0xRRGGBB, opacity) of a robot's shape: the tool's colour for the tool, a URDF material's colour where
    the shape has one, else the colour of robot i of the page."""
    if shape.name in pr.tool_names:
        return TOOL_COLOR, 1.0
    if shape.rgba is not None:
        r, g, b, a = (min(max(float(x), 0.0), 1.0) for x in shape.rgba)
        return (round(r * 255) << 16) | (round(g * 255) << 8) | round(b * 255), a
    return ROBOT_COLORS[i % len(ROBOT_COLORS)], 1.0


def scene_packets(robots: list[PlaybackRobot], cell: list[Shape], q0: dict) -> list[bytes]:
    """The static scene: the cell, every robot's bodies on its joints posed at ``q0[robot]``, the camera."""
    c = _Commands()
    for s in cell:
        c.shape(_path("cell", s.name), s, CELL_COLOR, 0.55)
    centre = []
    for i, pr in enumerate(robots):
        poses = joint_poses(pr.robot, q0[pr.name])
        for j in _joint_nodes(pr):
            c.transform(joint_path(pr, j), poses[j])
        for j, s in pr.shapes:
            color, opacity = shape_color(pr, s, i)
            if j == 0:
                c.shape(_path("robots", pr.name, "base", s.name), s, color, opacity)
            else:
                c.shape(joint_path(pr, j) + _path(s.name), s, color, opacity)
        centre.append(poses[1][:3, 3] if len(poses) > 1 else np.zeros(3))
    points = [s.placement[:3, 3] for s in cell] + centre
    mid = np.mean(points, axis=0) if points else np.zeros(3)
    span = float(np.ptp(np.array(points), axis=0).max()) if len(points) > 1 else 0.0
    reach = max([float(pr.robot.reach_m) for pr in robots if np.isfinite(pr.robot.reach_m)] or [2.0])
    d = 1.0 * max(span, reach, 2.0)
    T = np.eye(4)
    T[:3, 3] = [mid[0], mid[1], 0.8]  # the camera orbits around the cell's middle, 0.8 m up
    c.transform("/Cameras/default", T)
    # the camera's position in meshcat's rotated (y up) frame: from the -y side, a little ahead in x, above
    c.property("/Cameras/default/rotated/<object>", "position", [0.35 * d, 0.75 * d, 1.05 * d])
    return c.packets


def _b64(b: bytes) -> str:
    return base64.b64encode(b).decode("ascii")


def playback_page(title: str, robots: list[PlaybackRobot], cell: list[Shape], variants: dict[str, Variant],
                  fps: float = FPS, note: str = "") -> tuple[str, dict]:
    """The page (HTML text) and its facts (per variant: duration [s], frames; the robots; the cell's bodies).

    ``variants`` maps "optimized" / "velocity_tuned" to its :class:`Variant`; the first one is shown first.
    """
    import meshcat

    if not variants:
        raise ValueError("a playback needs at least one motion")
    first = next(iter(variants.values()))
    q0 = {pr.name: first.motions[pr.name].sample(np.zeros(1))[0][0] for pr in robots}
    scene = scene_packets(robots, cell, q0)
    anims, facts = {}, {"robots": [pr.name for pr in robots], "cell": [s.name for s in cell], "fps": fps,
                        "variants": {}}
    for name, v in variants.items():
        pkt, duration, frames = animation_packet(robots, v, fps)
        anims[name] = _b64(pkt)
        facts["variants"][name] = {"duration_s": duration, "frames": frames}
    phases = {name: {r: [list(p) for p in v.phases.get(r, [])] for r in v.phases} for name, v in variants.items()}
    js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text()
    data = {"scene": [_b64(p) for p in scene], "animations": anims, "phases": phases,
            "titles": {k: VARIANT_TITLES.get(k, k) for k in variants}, "facts": facts}
    return _PAGE.format(title=html.escape(title), note=html.escape(note), viewer=js.replace("</script", "<\\/script"),
                        data=json.dumps(data).replace("</", "<\\/")), facts


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{title}: 3D playback</title>
<style>
body {{margin: 0; font-family: sans-serif;}}
#meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}
#panel {{position: absolute; left: 8px; top: 8px; background: rgba(255,255,255,0.88); padding: 6px 10px;
  border-radius: 4px; font-size: 13px; max-width: 46vw; line-height: 1.4;}}
#panel h1 {{font-size: 15px; margin: 0 0 4px 0;}}
#readout {{font-family: monospace; white-space: pre;}}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="panel"><h1>{title}</h1><div>{note}</div>
<div id="variants"></div>
<div id="readout"></div>
<div style="color:#555">Play, pause, reset and scrub the time with the Animations controls (top right).</div></div>
<script>{viewer}</script>
<script id="playback-data" type="application/json">{data}</script>
<script>
var PLAYBACK = JSON.parse(document.getElementById("playback-data").textContent);
function bytes(b64) {{ return Uint8Array.from(atob(b64), function (c) {{ return c.charCodeAt(0); }}); }}
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
PLAYBACK.scene.forEach(function (p) {{ viewer.handle_command_bytearray(bytes(p)); }});
var current = null;
function showVariant(name) {{
  var t = current === null ? 0 : viewer.animator.time;
  var playing = viewer.animator.playing;
  viewer.handle_command_bytearray(bytes(PLAYBACK.animations[name]));
  current = name;
  // every action started once (meshcat's play), so that scrubbing poses the robots before a first play
  viewer.animator.play();
  if (!playing) viewer.animator.pause();
  viewer.animator.seek(Math.min(t, viewer.animator.duration));
  viewer.animator.display_progress(Math.min(t, viewer.animator.duration));
  document.querySelectorAll("#variants input").forEach(function (e) {{ e.checked = e.value === name; }});
}}
var box = document.getElementById("variants");
Object.keys(PLAYBACK.animations).forEach(function (name) {{
  var l = document.createElement("label");
  var i = document.createElement("input");
  i.type = "radio"; i.name = "variant"; i.value = name;
  i.addEventListener("change", function () {{ showVariant(name); }});
  l.appendChild(i); l.appendChild(document.createTextNode(" " + PLAYBACK.titles[name] + "  "));
  box.appendChild(l);
}});
function phaseAt(list, t) {{
  for (var k = 0; k < list.length; k++) {{ if (t >= list[k][2] - 1e-9 && t <= list[k][3] + 1e-9) return list[k]; }}
  return null;
}}
function readout() {{
  var a = viewer.animator, t = a.time || 0;
  var lines = ["t = " + t.toFixed(2) + " s of " + a.duration.toFixed(2) + " s (" + PLAYBACK.titles[current] + ")"];
  var ph = PLAYBACK.phases[current] || {{}};
  Object.keys(ph).forEach(function (r) {{
    var p = phaseAt(ph[r], t);
    lines.push(r + ": " + (p ? p[0] + " " + p[1] : "standing"));
  }});
  document.getElementById("readout").textContent = lines.join("\\n");
  requestAnimationFrame(readout);
}}
showVariant(Object.keys(PLAYBACK.animations)[0]);
viewer.gui.open();
readout();
</script>
</body></html>
"""
