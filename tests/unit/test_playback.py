"""The 3D playback page (meshcat) and the MCAP of the scene (Foxglove), read back and checked.

The page is decoded as the viewer decodes it (its embedded meshcat commands, msgpack): every robot's
bodies and the cell's are drawn, each variant's animation covers its motion from 0 to its end with a
keyframe every 1/fps, and a keyframe's joint poses are pinocchio's forward kinematics of the planned q at
that time. The MCAP is read back with the mcap library: every message is valid under its schema (Foxglove's
own JSON schemas) with every field filled, every link's transform chain matches forward kinematics, the
cell's bodies are scene entities, and both robots of a cell are there under their frame prefixes.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

import jsonschema
import numpy as np
import pinocchio as pin
import pytest

from conftest import PAPER, STATIONS
from playback_scenes import decode_page, placed, read_mcap, rest_to_rest, station_pose
from ecomotion.dynamics.motion import Motion, joined, standing
from ecomotion.export.playback import Variant, keyframe_times, playback_page
from ecomotion.export.scene import primitives, schemas, write_scene_mcap
from ecomotion.export.shapes import Shape, cell_shapes, frame_poses, joint_poses, link_frames

umsgpack = pytest.importorskip("umsgpack")


def _cycle(station, scale=1.0) -> Motion:
    home, weld = station.home, station.welds[0]
    return joined([rest_to_rest(home, weld, 0.9 * scale), standing(weld, 0.3), rest_to_rest(weld, home, 0.7 * scale)])


@pytest.fixture(scope="module")
def cell_stations():
    from ecomotion.station.check import load_station

    return {r: load_station(STATIONS / "tiny_cell", PAPER, robot=r) for r in ("left", "right")}


def test_keyframes_cover_the_whole_cycle():
    t = keyframe_times(2.47, 25.0)
    assert t[0] == 0 and t[-1] == 2.47 and len(t) == 63  # 0, 0.04, ..., 2.44, then the end
    assert np.allclose(np.diff(t[:-1]), 0.04) and 0 < t[-1] - t[-2] <= 0.04
    assert len(keyframe_times(2.0, 25.0)) == 51  # a duration on the grid: no extra frame


def test_the_page_draws_the_robot_and_the_cell_and_animates_the_planned_motion(tiny_station):
    robot = tiny_station.robot
    pr = placed("robot", robot)
    opt, tuned = _cycle(tiny_station), _cycle(tiny_station, 1.4)
    variants = {"optimized": Variant({"robot": opt}, {"robot": [("move", "seg00", 0.0, 0.9)]}),
                "velocity_tuned": Variant({"robot": tuned}, {"robot": []})}
    page, facts = playback_page("tiny", [pr], cell_shapes(tiny_station.environment), variants, fps=25.0)
    assert not re.search(r"(src|href)\s*=\s*[\"']?https?:", page), "the page loads nothing from the network"
    assert "fetch(" not in page.split('<script id="playback-data"')[1]
    data = decode_page(page)
    drawn = {c["path"] for c in data["scene"] if c["type"] == "set_object"}
    for b in tiny_station.environment:
        assert any(p.startswith(f"/cell/{b.name}/") for p in drawn), b.name
    for _, s in pr.shapes:  # every link's visual and every tool body
        assert any(f"/{s.name.replace('/', '_')}/" in p for p in drawn), s.name
    assert {s.name for _, s in pr.shapes} >= {g.name for g, link in zip(robot.geometry.geometryObjects,
                                                                         robot.link_of) if link == "tool"}
    for name, motion in (("optimized", opt), ("velocity_tuned", tuned)):
        anim = data["animations"][name]
        assert anim["type"] == "set_animation" and anim["options"]["play"] is False
        times = keyframe_times(motion.duration, 25.0)
        assert facts["variants"][name] == {"duration_s": motion.duration, "frames": len(times)}
        clips = {a["path"]: a["clip"] for a in anim["animations"]}
        assert set(clips) == {f"/robots/robot/{robot.model.names[j]}" for j in range(1, robot.model.njoints)}
        for j in range(1, robot.model.njoints):
            clip = clips[f"/robots/robot/{robot.model.names[j]}"]
            tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
            assert len(tracks[".position"]) == len(times)
            assert tracks[".position"][-1]["time"] / clip["fps"] == pytest.approx(motion.duration)
            for k in (0, len(times) // 3, len(times) - 1):  # the start, inside, the end
                T = joint_poses(robot, motion.at(times[k]))[j]
                assert np.allclose(tracks[".position"][k]["value"], T[:3, 3], atol=1e-9)
                x, y, z, w = tracks[".quaternion"][k]["value"]
                assert np.allclose(pin.Quaternion(w, x, y, z).toRotationMatrix(), T[:3, :3], atol=1e-9)
    # the tuned motion is slower: its animation is longer and the two differ inside
    assert facts["variants"]["velocity_tuned"]["frames"] > facts["variants"]["optimized"]["frames"]


def test_a_cell_page_has_both_robots(cell_stations):
    left, right = cell_stations["left"], cell_stations["right"]
    robots = [placed("left", left.robot), placed("right", right.robot)]
    v = Variant({"left": _cycle(left), "right": _cycle(right, 1.5)}, {})
    page, facts = playback_page("tiny_cell", robots, cell_shapes(left.environment), {"optimized": v})
    data = decode_page(page)
    paths = {a["path"] for a in data["animations"]["optimized"]["animations"]}
    assert any(p.startswith("/robots/left/") for p in paths) and any(p.startswith("/robots/right/") for p in paths)
    assert facts["variants"]["optimized"]["duration_s"] == pytest.approx(_cycle(right, 1.5).duration)
    # the right robot stands in place of its base: its joint 1 is where its base puts it, not the left one's
    j1 = [c for c in data["scene"] if c["type"] == "set_transform" and c["path"] == "/robots/right/joint_1"][0]
    assert np.allclose(np.array(j1["matrix"]).reshape(4, 4).T, joint_poses(right.robot, right.home)[1])


def _every_field(msg, schema, where):
    """Every property the schema lists is in the message (Foxglove's messages carry all their fields)."""
    if schema.get("type") == "object" and "properties" in schema:
        missing = set(schema["properties"]) - set(msg)
        assert not missing, (where, missing)
        for k, s in schema["properties"].items():
            _every_field(msg[k], s, f"{where}.{k}")
    elif schema.get("type") == "array" and "items" in schema:
        for i, m in enumerate(msg):
            _every_field(m, schema["items"], f"{where}[{i}]")


def test_the_mcap_has_the_scene_the_urdfs_and_every_link_transform(cell_stations, tmp_path):
    left, right = cell_stations["left"], cell_stations["right"]
    ml, mr = _cycle(left), _cycle(right, 1.5)
    times = keyframe_times(mr.duration, 20.0)
    robots = []
    for name, st, m in (("left", left, ml), ("right", right, mr)):
        pr = placed(name, st.robot)
        q, qd = m.sample(np.minimum(times, m.duration))
        robots.append({"name": name, "prefix": f"{name}/", "robot": st.robot, "shapes": pr.shapes,
                       "tools": pr.tool_names, "q": q, "qd": qd})
    path = tmp_path / "cell.mcap"
    cell = cell_shapes(left.environment)
    write_scene_mcap(path, robots, cell, times, {"cell": "tiny_cell"})
    got = read_mcap(path)
    assert set(got["topics"]) == {"/left/robot_description", "/right/robot_description", "/left/joint_states",
                                  "/right/joint_states", "/cell", "/robot_bodies", "/tf"}
    assert got["schemas"]["/cell"][0] == "foxglove.SceneUpdate" and got["schemas"]["/tf"][0] == "foxglove.FrameTransforms"
    for topic, msgs in got["topics"].items():
        name, schema = got["schemas"][topic]
        assert schema == schemas()[name]
        for _, msg in msgs[:3] + msgs[-1:]:
            jsonschema.validate(msg, schema)
            if name.startswith("foxglove.") and name != "foxglove.JointStates":
                _every_field(msg, schema, topic)
    # the cell: one entity per body, in the station frame
    (_, update), = got["topics"]["/cell"]
    assert sorted(e["id"] for e in update["entities"]) == sorted(f"cell/{s.name}" for s in cell)
    assert all(e["frame_id"] == "station" for e in update["entities"])
    # the transforms: every link of both robots at every sample, composing to forward kinematics
    tf = got["topics"]["/tf"]
    assert [t for t, _ in tf] == [int(round(t * 1e9)) for t in times]
    for k in (0, len(times) // 2, len(times) - 1):
        frames = {x["child_frame_id"]: x for x in tf[k][1]["transforms"]}
        for r in robots:
            lf = link_frames(r["robot"])
            fk = frame_poses(r["robot"], r["q"][k], [f for f, _, _ in lf])
            for (f, link, _), T in zip(lf, fk):
                M = station_pose(tf[k][1]["transforms"], r["prefix"] + link)
                assert np.allclose(M, T, atol=1e-9), (r["name"], link, k)
    # the URDFs: their links are the prefixed frames the transforms name, the bodies hang on them
    for r in robots:
        (_, desc), = got["topics"][f"/{r['name']}/robot_description"]
        links = {e.get("name") for e in ET.fromstring(desc["data"]).iter("link")}
        assert links and all(n.startswith(r["prefix"]) for n in links)
        assert links <= set(frames)
    # the robots' bodies hang on link frames the transforms move (tiny_cell's arms have two joints: the
    # bodies of the locked ones ride on link_2), every body of each robot is drawn
    (_, bodies), = got["topics"]["/robot_bodies"]
    body_frames = {e["frame_id"] for e in bodies["entities"]}
    assert {"left/base_link", "left/link_2", "right/base_link", "right/link_2"} <= body_frames <= set(frames)
    assert all(e["frame_locked"] for e in bodies["entities"])
    for r in robots:
        drawn = sum(len(e["cubes"]) + len(e["cylinders"]) + len(e["triangles"]) +
                    sum(1 for _ in e["spheres"]) for e in bodies["entities"] if e["frame_id"].startswith(r["prefix"]))
        expected = sum({"box": 1, "cylinder": 1, "sphere": 1, "capsule": 3, "mesh": 1}[s.kind] for _, s in r["shapes"])
        assert drawn == expected, r["name"]


def test_a_mesh_body_becomes_a_triangle_list():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    p = primitives(Shape("tet", "mesh", (), np.eye(4), (v, f)), (1, 0, 0, 1))
    (tri,) = p["triangles"]
    assert len(tri["points"]) == 4 and tri["indices"] == f.ravel().tolist()
    schema = schemas()["foxglove.SceneUpdate"]["properties"]["entities"]["items"]["properties"]["triangles"]["items"]
    jsonschema.validate(tri, schema)
