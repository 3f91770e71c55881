"""The robot drawn from its URDF visuals: as pinocchio places them, in their materials' colours, meshes embedded.

The reference is pinocchio's own visual GeometryModel (``buildGeomFromUrdf(model, urdf, VISUAL)`` on the
robot's model): every visual of the IRB 6640 (boxes and cylinders, materials abb_orange and abb_grey) and of
the UR10 of example-robot-data (Collada meshes, package:// URIs) is on the page and in the MCAP, and its pose
there at a configuration (a joint's keyframe times the body's placement; a link's /tf chain times the
primitive's pose) is pinocchio's ``updateGeometryPlacements`` to 1e-9. A URDF without visuals, or one whose
visual mesh is missing, is drawn from its collision bodies.
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

from conftest import PAPER, STATIONS
from playback_scenes import (decode_page, placed, pose_matrix, read_mcap, rest_to_rest, station_pose,
                             station_scene)
from ecomotion.export.playback import TOOL_COLOR, Variant, joint_path, keyframe_times, playback_page
from ecomotion.export.scene import TOOL_RGBA, write_scene_mcap
from ecomotion.export.shapes import cell_shapes, drawn_bodies
from ecomotion.robot.builtin_robots import example_robot_data

ORANGE, GREY = (0.96, 0.47, 0.0, 1.0), (0.35, 0.35, 0.35, 1.0)  # abb_orange, abb_grey of irb6640.urdf


def pinocchio_visuals(robot):
    """pinocchio's visual GeometryModel of the robot's URDF on the robot's model (vendor packages found in
    example-robot-data's share folder)."""
    return pin.buildGeomFromUrdf(robot.model, robot.urdf, pin.GeometryType.VISUAL,
                                 package_dirs=[str(example_robot_data().parents[1])])


def placements(robot, vis, q) -> dict[str, np.ndarray]:
    data, gdata = robot.model.createData(), pin.GeometryData(vis)
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, vis, gdata)
    return {g.name: np.asarray(gdata.oMg[i].homogeneous) for i, g in enumerate(vis.geometryObjects)}


def _hex(rgba) -> int:
    return (round(rgba[0] * 255) << 16) | (round(rgba[1] * 255) << 8) | round(rgba[2] * 255)


@pytest.fixture(scope="module")
def cell_robot():
    """The right robot of tiny_cell: an IRB 6640 on a turned base with four joints locked (a reduced model)."""
    return station_scene(STATIONS / "tiny_cell", "right")


@pytest.fixture(scope="module")
def ur10():
    return station_scene(STATIONS / "ur10_tiny")


def _motion(robot, home):
    q1 = np.clip(home + 0.4, robot.q_lower, robot.q_upper)
    return rest_to_rest(home, q1, 1.0)


def _page_poses(data, pr, name: str, k: int) -> np.ndarray:
    """The pose in the station frame at keyframe k of the page's body ``name`` of robot ``pr``."""
    j = next(j for j, s in pr.shapes if s.name == name)
    path = (joint_path(pr, j) if j else f"/robots/{pr.name}/base") + "/" + name.replace("/", "_")
    placement = next(np.array(c["matrix"]).reshape(4, 4).T for c in data["scene"]
                     if c["type"] == "set_transform" and c["path"] == path)
    if j == 0:
        return placement
    clip = next(a["clip"] for a in data["animations"]["optimized"]["animations"] if a["path"] == joint_path(pr, j))
    tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
    T = np.eye(4)
    T[:3, 3] = tracks[".position"][k]["value"]
    x, y, z, w = tracks[".quaternion"][k]["value"]
    T[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix()
    return T @ placement


def _mcap_end(path, pr, env, motion, times) -> tuple[dict, list, np.ndarray]:
    """The MCAP of one robot's motion written and read back: its /robot_bodies message, its /tf transforms at
    the last sample and q there."""
    q, qd = motion.sample(times)
    write_scene_mcap(path, [{"name": pr.name, "prefix": "", "robot": pr.robot, "shapes": pr.shapes,
                             "tools": pr.tool_names, "q": q, "qd": qd}], cell_shapes(env), times)
    got = read_mcap(path)
    (_, bodies), = got["topics"]["/robot_bodies"]
    return bodies, got["topics"]["/tf"][-1][1]["transforms"], q[-1]


def _material(data, path: str) -> dict:
    obj = next(c["object"] for c in data["scene"] if c["type"] == "set_object" and c["path"] == path + "/0")
    return obj["materials"][0], obj["geometries"][0]


def test_the_irb6640_is_drawn_from_its_visuals_where_pinocchio_places_them(cell_robot, tmp_path):
    robot, env, home = cell_robot
    vis = pinocchio_visuals(robot)
    bodies = drawn_bodies(robot)
    assert bodies.collision_links == () and bodies.notes == ()
    assert set(bodies.visual_links) == {f"link_{k}" for k in range(1, 7)} | {"base_link"}
    ours = {s.name: (j, s) for j, s in bodies.shapes if s.name not in bodies.tools}
    assert set(ours) == {g.name for g in vis.geometryObjects}  # every visual, no collision body of a link
    assert bodies.tools == {g.name for g in robot.geometry.geometryObjects if g.name.startswith("tool/")}
    for g in vis.geometryObjects:  # the URDF's kinds, sizes and colours, as pinocchio reads them
        j, s = ours[g.name]
        assert j == g.parentJoint and np.allclose(s.placement, g.placement.homogeneous, atol=1e-12)
        assert np.allclose(s.rgba, g.meshColor, atol=1e-6) and g.overrideMaterial
        if s.kind == "box":
            assert np.allclose(s.dims, 2 * g.geometry.halfSide)
        else:
            assert s.kind == "cylinder" and np.allclose(s.dims, (g.geometry.radius, 2 * g.geometry.halfLength))
    assert ours["base_link_0"][1].rgba == GREY and ours["link_1_0"][1].rgba == ORANGE
    # the page: every visual in its colour, the tool in the tool's, posed as pinocchio poses them
    pr = placed("robot", robot)
    m = _motion(robot, home)
    page, facts = playback_page("tiny_cell.right", [pr], cell_shapes(env),
                                {"optimized": Variant({"robot": m}, {})}, fps=25.0)
    data = decode_page(page)
    times = keyframe_times(m.duration, 25.0)
    for k in (0, len(times) // 2, len(times) - 1):
        want = placements(robot, vis, m.at(times[k]))
        for name, T in want.items():
            assert np.allclose(_page_poses(data, pr, name, k), T, atol=1e-9), (name, k)
    for name, (j, s) in ours.items():
        path = (joint_path(pr, j) if j else "/robots/robot/base") + "/" + name
        mat, _ = _material(data, path)
        assert mat["color"] == _hex(s.rgba) and mat["opacity"] == 1.0, name
    for name in bodies.tools:
        j = next(j for j, s in pr.shapes if s.name == name)
        assert _material(data, joint_path(pr, j) + "/" + name.replace("/", "_"))[0]["color"] == TOOL_COLOR
    # the MCAP: the same bodies in their colours on the link frames, where pinocchio places them
    bodies_msg, tf, q_end = _mcap_end(tmp_path / "s.mcap", pr, env, m, times)
    drawn = []  # (pose in the station frame, rgba) of every cube and cylinder
    for e in bodies_msg["entities"]:
        F = station_pose(tf, e["frame_id"])
        for c in e["cubes"] + e["cylinders"]:
            drawn.append((F @ pose_matrix(c["pose"]), tuple(c["color"][x] for x in "rgba")))
    for name, T in placements(robot, vis, q_end).items():
        rgba = ours[name][1].rgba
        assert sum(np.allclose(P, T, atol=1e-9) and np.allclose(c, rgba) for P, c in drawn) >= 1, name
    assert sum(np.allclose(c, TOOL_RGBA) for _, c in drawn) >= 1  # the tool's feeder box


def test_the_ur10_is_drawn_from_its_collada_meshes(ur10, tmp_path):
    robot, env, home = ur10
    vis = pinocchio_visuals(robot)  # the UR10's .dae files through pinocchio's own loader
    bodies = drawn_bodies(robot)
    assert bodies.notes == ()
    ours = {s.name: (j, s) for j, s in bodies.shapes if s.name not in bodies.tools}
    meshes = {n: s for n, (_, s) in ours.items() if s.kind == "mesh"}
    assert set(meshes) == {g.name for g in vis.geometryObjects} and len(meshes) == 7
    assert bodies.collision_links == ("ee_link",)  # its only link without a visual: a 1 cm collision box
    for g in vis.geometryObjects:
        s = meshes[g.name]
        assert g.meshPath.endswith(".dae") and s.rgba is None  # no URDF material: the robot's colour
        assert np.allclose(s.placement, g.placement.homogeneous, atol=1e-12)
        v, f = s.mesh
        assert np.array_equal(v, np.asarray(g.geometry.vertices())) and len(f) == g.geometry.num_tris > 1000
    # the page embeds every mesh (float32 vertices, the triangles' indices), poses as pinocchio's
    pr = placed("robot", robot)
    m = _motion(robot, home)
    page, _ = playback_page("ur10_tiny", [pr], cell_shapes(env), {"optimized": Variant({"robot": m}, {})})
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?|file):", page)
    data = decode_page(page)
    times = keyframe_times(m.duration, 25.0)
    want = placements(robot, vis, m.at(times[-1]))
    for name, s in meshes.items():
        assert np.allclose(_page_poses(data, pr, name, len(times) - 1), want[name], atol=1e-9), name
        j = next(j for j, x in pr.shapes if x.name == name)
        mat, geom = _material(data, (joint_path(pr, j) if j else "/robots/robot/base") + "/" + name)
        pos = np.frombuffer(geom["data"]["attributes"]["position"]["array"].data, np.float32).reshape(-1, 3)
        index = np.frombuffer(geom["data"]["index"]["array"].data, np.uint32).reshape(-1, 3)
        assert np.allclose(pos, s.mesh[0], atol=1e-6) and np.array_equal(index, s.mesh[1])
    n_tris = sum(len(s.mesh[1]) for s in meshes.values())
    assert len(page) < 1.0e6 + 40 * n_tris, "about 24 bytes per triangle, base64 encoded"
    # the MCAP: every mesh a triangle list on its link's frame, where pinocchio places it
    msg, tf, _ = _mcap_end(tmp_path / "ur10.mcap", pr, env, m, times)
    lists = [(station_pose(tf, e["frame_id"]) @ pose_matrix(t["pose"]), t) for e in msg["entities"]
             for t in e["triangles"]]
    for name, s in meshes.items():
        (T, tri), = [(T, t) for T, t in lists if len(t["points"]) == len(s.mesh[0]) and np.allclose(T, want[name],
                                                                                                    atol=1e-9)]
        assert tri["indices"] == s.mesh[1].ravel().tolist()
        pts = np.array([[p[c] for c in "xyz"] for p in tri["points"]])
        assert np.allclose(pts, s.mesh[0], atol=1e-6)


def test_a_urdf_without_visuals_is_drawn_from_its_collision_bodies(tmp_path):
    """The IRB 6640's URDF with its visuals taken out, but link_2's, whose mesh does not exist: every link
    is drawn from its collision bodies, and the missing mesh is named."""
    from ecomotion.robot.builtin_robots import BUILTIN_ROBOTS

    text = BUILTIN_ROBOTS["irb6640"]["urdf"].read_text()
    text = re.sub(r"<visual name=\"link_2_v0\">.*?</visual>",
                  '<visual><geometry><mesh filename="no_such_mesh.stl"/></geometry></visual>', text, flags=re.S)
    text = re.sub(r"<visual name=\"[^\"]*\">.*?</visual>", "", text, flags=re.S)
    assert text.count("<visual") == 1
    (tmp_path / "arm.urdf").write_text(text)
    station = (STATIONS / "tiny" / "station.yaml").read_text().replace("model: irb6640", "urdf: arm.urdf")
    (tmp_path / "station.yaml").write_text(station)
    robot, env, home = station_scene(tmp_path)
    bodies = drawn_bodies(robot)
    assert bodies.visual_links == ()
    assert set(bodies.collision_links) == {"base_link"} | {f"link_{k}" for k in range(1, 7)}
    assert [(j, s.name) for j, s in bodies.shapes] == [(int(g.parentJoint), g.name)
                                                       for g in robot.geometry.geometryObjects]
    assert all(s.rgba is None for _, s in bodies.shapes)
    (note,) = bodies.notes
    assert note.startswith("link_2 drawn from its collision bodies") and "no_such_mesh.stl" in note
    # the page draws them in the robot's colour (collision bodies carry none of their own), the tool in its own
    pr = placed("robot", robot)
    page, _ = playback_page("no visuals", [pr], cell_shapes(env),
                            {"optimized": Variant({"robot": rest_to_rest(home, home, 1.0)}, {})})
    data = decode_page(page)
    colors = {c["path"]: c["object"]["materials"][0]["color"] for c in data["scene"] if c["type"] == "set_object"
              and c["path"].startswith("/robots/")}
    assert {v for p, v in colors.items() if "/tool_" not in p} == {0xE8A33D}
    assert {v for p, v in colors.items() if "/tool_" in p} == {TOOL_COLOR}


def test_the_playback_params_track_the_visual_meshes():
    """A playback job's params name every visual mesh by URI and content: a changed mesh reruns it."""
    from ecomotion.jobs.params import visual_meshes
    from ecomotion.station.schema import read_station_file

    prepared = type("Prepared", (), {"definition": read_station_file(STATIONS / "ur10_tiny")})()
    files = visual_meshes(prepared)
    assert [u.rsplit("/", 1)[-1] for u, _ in files] == ["base.dae", "shoulder.dae", "upperarm.dae", "forearm.dae",
                                                         "wrist1.dae", "wrist2.dae", "wrist3.dae"]
    assert all(u.startswith("package://example-robot-data/") and re.fullmatch(r"[0-9a-f]{64}", d) for u, d in files)
    assert visual_meshes(type("Prepared", (), {"definition": read_station_file(STATIONS / "tiny")})()) == []
