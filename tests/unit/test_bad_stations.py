"""Mistaken station files of every kind are refused with one line naming the file, the field and the
reason, and nothing else is printed (no C++ context, no solver output).

One test per kind, parametrised over its instances: encoding, size, duplicate keys, YAML structure,
units and scale, physics, NaN and inf, URDF joints and trees, meshes.
"""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

import robots
from ecomotion.errors import StationError
from ecomotion.station.check import load_station

TINY_FILE = Path(__file__).resolve().parents[2] / "stations" / "tiny" / "station.yaml"
TINY = yaml.safe_load(TINY_FILE.read_text())


def refused(tmp_path, capfd, content, field, *words, files=None) -> StationError:
    """Write the station (a dict, text or bytes) and its extra files, load it: one StationError for
    ``field`` whose one-line message names the file and holds ``words``; nothing on stdout/stderr."""
    for name, data in (files or {}).items():
        (tmp_path / name).write_bytes(data) if isinstance(data, bytes) else (tmp_path / name).write_text(data)
    p = tmp_path / "station.yaml"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content if isinstance(content, str) else yaml.safe_dump(content))
    capfd.readouterr()
    with pytest.raises(StationError) as e:
        load_station(p)
    out, err = capfd.readouterr()
    msg = str(e.value)
    assert e.value.field == field, msg
    assert msg.startswith(f"{p}: {field}: "), msg
    assert "\n" not in msg and "Traceback" not in msg, msg
    for w in words:
        assert w in msg, msg
    assert out == "" and err == "", (out, err)
    return e.value


def edit(fn) -> dict:
    d = copy.deepcopy(TINY)
    fn(d)
    return d


def with_urdf(text: str, joints: int = 2) -> tuple[dict, dict]:
    """A station on a small URDF robot (no tool bodies, an empty cell), and its files."""
    d = copy.deepcopy(TINY)
    d["robot"] = {"urdf": "robot.urdf"}
    d["tool"] = {"mass_kg": 1.0, "tcp": {"xyz": [0, 0, 0.05]}, "tcp_outside_geometry": True}
    d["environment"] = []
    d["home"] = {"joints_deg": [0] * joints}
    d["welds"] = [{"name": "w", "joints_deg": [10] * joints}]
    d["settings"] = {**d["settings"], "approach_mm": 0, "allow_zero_approach": True}  # two joints: no tool-axis line
    return d, {"robot.urdf": robots.two_links() if text is None else text}


# -- encoding ---------------------------------------------------------------------------------
@pytest.mark.parametrize("data,field,words", [
    ("name: München\n".encode("latin-1") + TINY_FILE.read_bytes().split(b"\n", 2)[2], "line 1, column 8",
     ["not UTF-8", "0xFC", "Latin-1"]),
    ("name: tiny\n".encode("utf-16"), "line 1, column 1", ["not UTF-8", "UTF-16"]),
    (TINY_FILE.read_bytes().replace(b"name: tiny", b"name: ti\x07ny"), "line 2, column 9", ["U+0007"]),
])
def test_encoding(tmp_path, capfd, data, field, words):
    refused(tmp_path, capfd, data, field, *words)


def test_utf8_with_a_byte_order_mark_is_read(tmp_path):
    p = tmp_path / "station.yaml"
    p.write_bytes(b"\xef\xbb\xbf" + TINY_FILE.read_bytes().replace(b"name: tiny", "name: München".encode()))
    assert load_station(p).name == "München"


# -- size -------------------------------------------------------------------------------------
def box(i):
    return {"type": "box", "size": [0.05, 0.05, 0.05], "xyz": [5.0, 0.0, 0.1 * i]}


@pytest.mark.parametrize("make,field,words", [
    (lambda: yaml.safe_dump(TINY) + "#" * 1_100_000 + "\n", "(file)", ["MB, more than the 1024 kB"]),
    (lambda: edit(lambda d: d["environment"].extend(box(i) for i in range(510))), "environment",
     ["512 entries, more than the 500"]),
    (lambda: edit(lambda d: d["welds"].extend({"name": f"w{i}", "joints_deg": [0, 0, 0, 0, 30, 0]}
                                              for i in range(199))), "welds", ["201 entries, more than the 200"]),
    (lambda: edit(lambda d: d["tool"]["collision"].extend({"type": "sphere", "radius": 0.01} for _ in range(8))),
     "tool.collision", ["11 entries, more than the 10"]),
    (lambda: edit(lambda d: d["settings"].update(energy_weights=[i * 1e-9 for i in range(60)])),
     "settings.energy_weights", ["60 weights, more than the 50"]),
])
def test_size(tmp_path, capfd, make, field, words):
    refused(tmp_path, capfd, make(), field, *words)


def test_mesh_triangle_budget(tmp_path, capfd):
    import trimesh

    trimesh.creation.icosphere(subdivisions=5, radius=0.2).export(tmp_path / "ball.stl")  # 20,480 triangles
    d = edit(lambda d: d["environment"].append({"name": "ball", "type": "mesh", "file": "ball.stl",
                                                "xyz": [-1.5, 0, 0.3]}))
    refused(tmp_path, capfd, d, "environment[2].file", "20,480 triangles, more than the 20,000")
    trimesh.creation.icosphere(subdivisions=4, radius=0.2).export(tmp_path / "small.stl")  # 5,120 triangles
    d = edit(lambda d: d["environment"].extend({"name": f"s{k}", "type": "mesh", "file": f"s{k}.stl",
                                                "xyz": [-1.5, k - 2.0, 0.3]} for k in range(4)))
    files = {f"s{k}.stl": (tmp_path / "small.stl").read_bytes() for k in range(4)}
    refused(tmp_path, capfd, d, "environment[5].file", "brings the station's meshes to 20,480 triangles",
            files=files)


def test_one_mesh_placed_many_times_counts_once(tmp_path):
    import trimesh

    trimesh.creation.icosphere(subdivisions=4, radius=0.1).export(tmp_path / "small.stl")
    d = edit(lambda d: d["environment"].extend({"name": f"s{k}", "type": "mesh", "file": "small.stl",
                                                "xyz": [-1.5, 0.3 * k - 1.5, 0.3]} for k in range(10)))
    (tmp_path / "station.yaml").write_text(yaml.safe_dump(d))
    st = load_station(tmp_path / "station.yaml")
    assert len({id(b.geometry) for b in st.environment[2:]}) == 1


# -- duplicate keys and YAML structure -------------------------------------------------------
@pytest.mark.parametrize("text,field,words", [
    (TINY_FILE.read_text() + "welds:\n  - {name: other, joints_deg: [0, 0, 0, 0, 30, 0]}\n", "welds",
     ["duplicate key 'welds' at line 29, column 1 (first at line 21)"]),
    (TINY_FILE.read_text().replace("planner: {time_limit_s: 10.0}", "planner: {seed: 1, time_limit_s: 10.0, seed: 2}"),
     "settings.planner.seed", ["duplicate key 'seed'", "at line 28, column 42 (first at line 28, column 13)"]),
    (TINY_FILE.read_text().replace("  N: 10\n", "  N: 10\n  1: 2\n"), "line 26, column 3", ["'1' is read as a number"]),
    (TINY_FILE.read_text() + "---\nname: second\n", "line 29, column 1", ["expected a single document"]),
    ("a: " + "[" * 40 + "]" * 40 + "\n", "line 1, column 36", ["nested more than 32 levels"]),
    ("a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{c}: &{c} [{', '.join([f'*{p}'] * 10)}]\n" for p, c in zip("abcdef", "bcdefg")), "(file)",
     ["more than 1,000,000 values through YAML aliases"]),
    ("robot: !!python/object:os.system 1\n", "line 1, column 8", ["could not determine a constructor"]),
])
def test_yaml_structure(tmp_path, capfd, text, field, words):
    refused(tmp_path, capfd, text, field, *words)


def test_yaml_merge_keys_may_override(tmp_path):
    text = TINY_FILE.read_text().replace("  planner: {time_limit_s: 10.0}",
                                         "  planner: {<<: {seed: 3, time_limit_s: 5.0}, time_limit_s: 10.0}")
    (tmp_path / "station.yaml").write_text(text)
    assert load_station(tmp_path / "station.yaml").settings.planner["seed"] == 3


# -- NaN and inf ------------------------------------------------------------------------------
NAN_FIELDS = [
    (("welds", 0, "tcp", "xyz", 1), "welds[0].tcp.xyz[1]"),
    (("welds", 0, "tcp", "normal", 2), "welds[0].tcp.normal[2]"),
    (("robot", "base"), "robot.base.rpy_deg[0]"),
    (("home", "joints_deg", 1), "home.joints_deg[1]"),
    (("environment", 0, "size", 0), "environment[0].size[0]"),
    (("tool", "com", 2), "tool.com[2]"),
    (("tool", "mass_kg"), "tool.mass_kg"),
    (("settings", "clearance_m"), "settings.clearance_m"),
    (("robot", "limits"), "robot.limits.joint_2.torque_nm"),
]


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
@pytest.mark.parametrize("path,field", NAN_FIELDS, ids=[f for _, f in NAN_FIELDS])
def test_nan_and_inf(tmp_path, capfd, path, field, value):
    d = copy.deepcopy(TINY)
    if path == ("robot", "base"):
        d["robot"]["base"] = {"rpy_deg": [value, 0, 0]}
    elif path == ("robot", "limits"):
        d["robot"]["limits"] = {"joint_2": {"torque_nm": value}}
    else:
        node = d
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = value
    refused(tmp_path, capfd, d, field, "not a finite number")


# -- units and scale --------------------------------------------------------------------------
def cell_mesh(tmp_path, extents, centre, name="cell.stl"):
    import trimesh

    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    m.export(tmp_path / name)


@pytest.mark.parametrize("kind", ["mm_cell_mesh", "mm_box", "mm_position", "closed_cell", "mm_tool", "mm_tcp",
                                  "mm_com", "mm_weld"])
def test_units_and_scale(tmp_path, capfd, kind):
    if kind == "mm_cell_mesh":  # an 8 x 6 x 4 m cell written in millimetres
        cell_mesh(tmp_path, [8000, 6000, 4000], [0, 0, 2000])
        d = edit(lambda d: d["environment"].append({"name": "cell", "type": "mesh", "file": "cell.stl"}))
        e = refused(tmp_path, capfd, d, "environment[2]", "'cell' is 1.077e+04 m across", "millimetres")
        assert e.hint == "set scale: 0.001 on this mesh"
    elif kind == "mm_box":
        d = edit(lambda d: d["environment"][0].update(size=[800, 1400, 600], xyz=[1700, 0, 300]))
        refused(tmp_path, capfd, d, "environment[0]", "'table' is 1720 m across", "millimetres")
    elif kind == "mm_position":
        d = edit(lambda d: d["environment"].append({"name": "post", "type": "sphere", "radius": 0.1,
                                                    "xyz": [1500, 0, 300]}))
        refused(tmp_path, capfd, d, "environment[2].xyz", "'post' is 1530 m from the robot base", "millimetres")
    elif kind == "closed_cell":  # the right size, but closed around the robot: every collision hidden
        cell_mesh(tmp_path, [8, 6, 4], [0, 0, 2])
        d = edit(lambda d: d["environment"].append({"name": "cell", "type": "mesh", "file": "cell.stl"}))
        refused(tmp_path, capfd, d, "environment[2]", "the closed mesh 'cell' encloses the robot")
    elif kind == "mm_tool":
        d = edit(lambda d: d["tool"]["collision"][0].update(radius=70, length=200, xyz=[0, 0, 170]))
        refused(tmp_path, capfd, d, "tool.collision[0]", "more than the arm's own reach", "millimetres")
    elif kind == "mm_tcp":
        d = edit(lambda d: d["tool"]["tcp"].update(xyz=[0, 0, 450]))
        refused(tmp_path, capfd, d, "tool.tcp.xyz", "reaches 450 m from the flange", "millimetres")
    elif kind == "mm_com":
        d = edit(lambda d: d["tool"].update(com=[0, 30, 160]))
        refused(tmp_path, capfd, d, "tool.com", "reaches 163 m from the flange", "millimetres")
    else:
        d = edit(lambda d: d["welds"][0]["tcp"].update(xyz=[1600, -300, 600]))
        e = refused(tmp_path, capfd, d, "welds[0].tcp", "inverse kinematics failed")
        assert "beyond its reach" in e.hint and "millimetres" in e.hint


def test_an_open_cell_mesh_around_the_robot_is_accepted(tmp_path):
    """Walls and floor without a roof: not closed, so not refused (the robot sees its walls)."""
    import trimesh

    m = trimesh.creation.box(extents=[8, 6, 4])
    m.apply_translation([0, 0, 2])
    m.update_faces(m.face_normals[:, 2] < 0.5)  # drop the roof's two triangles
    m.export(tmp_path / "walls.stl")
    d = edit(lambda d: d["environment"].append({"name": "walls", "type": "mesh", "file": "walls.stl"}))
    (tmp_path / "station.yaml").write_text(yaml.safe_dump(d))
    load_station(tmp_path / "station.yaml")


# -- physics ----------------------------------------------------------------------------------
def test_physics(tmp_path, capfd):
    d, files = with_urdf(robots.two_links(mass2=None))
    refused(tmp_path, capfd, d, "robot.urdf", "link 'b' (moved by j2) has no mass", files=files)
    d, files = with_urdf(robots.two_links(mass2=-3))
    refused(tmp_path, capfd, d, "robot.urdf", "link 'b' (moved by j2) has mass -3 kg", files=files)
    thin = robots.two_links().replace('ixx="0.05" iyy="0.05" izz="0.05"', 'ixx="0.01" iyy="0.01" izz="0.5"')
    d, files = with_urdf(thin)
    refused(tmp_path, capfd, d, "robot.urdf", "inertia that is not physical", files=files)
    refused(tmp_path, capfd, edit(lambda d: d["tool"].update(mass_kg=-1)), "tool.mass_kg", "zero or positive")
    refused(tmp_path, capfd, edit(lambda d: d["tool"].update(inertia_kgm2=[0.1, 0.1, 0.5, 0, 0, 0])),
            "tool.inertia_kgm2", "not a physical inertia")
    refused(tmp_path, capfd, edit(lambda d: d["robot"].update(limits={"joint_3": {"velocity_deg_s": 0}})),
            "robot.limits.joint_3.velocity_deg_s", "must be positive")


def test_massless_urdf_arm_from_ros_industrial_style_file(tmp_path, capfd):
    """The built-in URDF with its inertias removed (as public descriptions of the IRB 6640 come)."""
    import re

    text = re.sub(r"<inertial>.*?</inertial>", "", robots.IRB6640.read_text(), flags=re.S)
    d = edit(lambda d: d.update(robot={"urdf": "robot.urdf"}))
    refused(tmp_path, capfd, d, "robot.urdf", "link 'link_1' (moved by joint_1) has no mass",
            files={"robot.urdf": text})


# -- URDF joints and trees ---------------------------------------------------------------------
@pytest.mark.parametrize("text,words", [
    (robots.two_links("continuous"), ["joint 'j2' is continuous", 'type="revolute"']),
    (robots.two_links("floating"), ["joint 'j2' is floating"]),
    (robots.two_links("planar"), ["joint 'j2' is planar"]),
    (robots.two_links(extra='<mimic joint="j1"/>'), ["joint 'j2' mimics joint 'j1'"]),
    (robots.branched(), ["branches at link 'a' into joints 'j2' and 'j3'", "serial chain"]),
    (robots.two_links().replace('<limit lower="-2.0" upper="2.0" effort="500" velocity="2"/>', "", 1),
     ["does not parse: Joint [j1] is of type REVOLUTE but it does not specify limits"]),
    (robots.two_links().replace('effort="500"', 'effort="inf"', 1), ["does not parse", "effort value (inf)"]),
    ("<robot name='x'><link name='a'></robot>", ["does not parse"]),
    (robots.urdf(robots.link("base"), robots.link("a"), robots.joint("j1", "fixed", "base", "a")),
     ["has no movable joints"]),
    (robots.two_links().replace('<link name="tool0"/>', "").replace(
        robots.joint("flange", "fixed", "b", "tool0", xyz="0 0 0.1"), ""), ["no flange frame 'tool0'"]),
])
def test_urdf_joints_and_trees(tmp_path, capfd, text, words):
    d, files = with_urdf(text)
    e = refused(tmp_path, capfd, d, "robot.urdf", *words, files=files)
    assert "/project/" not in str(e)  # no C++ source locations


def test_a_locked_branch_leaves_a_serial_chain(tmp_path):
    d, files = with_urdf(robots.branched())
    d["robot"]["locked_joints_deg"] = {"j3": 0}
    (tmp_path / "robot.urdf").write_text(files["robot.urdf"])
    (tmp_path / "station.yaml").write_text(yaml.safe_dump(d))
    assert load_station(tmp_path / "station.yaml").robot.joint_names == ("j1", "j2")


# -- meshes -----------------------------------------------------------------------------------
DEGENERATE = "solid x\n" + "".join(f"facet normal 0 0 1\nouter loop\nvertex {i} 0 0\nvertex {i + 1} 0 0\n"
                                   f"vertex {i + 2} 0 0\nendloop\nendfacet\n" for i in range(4)) + "endsolid x\n"
NAN_VERTEX = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\n" \
             "endfacet\nendsolid x\n"


@pytest.mark.parametrize("content,words", [
    ("", ["has no triangles"]),
    ("solid x\nendsolid x\n", ["has no triangles"]),
    (b"\x00\x01garbage" * 10, ["has no triangles"]),
    (DEGENERATE, ["all 4 triangles are degenerate"]),
    (NAN_VERTEX, ["vertex 1 is not finite"]),
])
def test_meshes(tmp_path, capfd, content, words):
    d = edit(lambda d: d["environment"].append({"name": "part", "type": "mesh", "file": "part.stl"}))
    refused(tmp_path, capfd, d, "environment[2].file", *words, files={"part.stl": content})


# -- settings that could not finish -----------------------------------------------------------
@pytest.mark.parametrize("key,value,field", [("time_limit_s", 1e9, "settings.planner.time_limit_s"),
                                             ("seed", -1, "settings.planner.seed"),
                                             ("seed", 2**40, "settings.planner.seed"),
                                             ("range_rad", -0.1, "settings.planner.range_rad")])
def test_planner_settings(tmp_path, capfd, key, value, field):
    refused(tmp_path, capfd, edit(lambda d: d["settings"]["planner"].update({key: value})), field)


def test_gravity_message_names_joint_and_units(tmp_path, capfd):
    e = refused(tmp_path, capfd, edit(lambda d: d["robot"].update(limits={"joint_2": {"torque_nm": 100}})),
                "home.joints_deg", "Nm on joint_2, above its limit of 100 Nm")
    assert np.isfinite(float(str(e).split("needs ")[1].split(" ")[0]))


# -- process and takt times -------------------------------------------------------------------
@pytest.mark.parametrize("fn,field,words", [
    (lambda d: d["settings"].update(process={"weld_time_s": -0.5}), "settings.process.weld_time_s", ["zero or positive"]),
    (lambda d: d["settings"].update(process={"fixed_time_s": -1}), "settings.process.fixed_time_s", ["zero or positive"]),
    (lambda d: d["settings"].update(process={"takt_s": 0}), "settings.process.takt_s", ["must be positive"]),
    (lambda d: d["welds"][1].update(process_time_s=-0.1), "welds[1].process_time_s", ["zero or positive"]),
    (lambda d: d["settings"].update(process={"takt_s": "60 s"}), "settings.process.takt_s", []),
    (lambda d: d["settings"].update(process={"weld_time": 1}), "settings.process.weld_time", ["did you mean 'weld_time_s'"]),
], ids=["weld_time", "fixed_time", "takt_zero", "weld_override", "takt_text", "unknown_key"])
def test_process_and_takt_times(tmp_path, capfd, fn, field, words):
    refused(tmp_path, capfd, edit(fn), field, *words)


def test_process_times_per_weld(tmp_path):
    """The station's weld time for every weld, a weld's own process_time_s where it has one; no takt by default."""
    d = edit(lambda d: d["settings"].update(process={"weld_time_s": 0.7, "fixed_time_s": 4.0, "takt_s": 30}))
    d["welds"][0]["process_time_s"] = 1.2
    (tmp_path / "station.yaml").write_text(yaml.safe_dump(d))
    pr = load_station(tmp_path / "station.yaml").settings.process
    assert pr == {"weld_times_s": [1.2] + [0.7] * (len(d["welds"]) - 1), "fixed_time_s": 4.0, "takt_s": 30.0}
    (tmp_path / "station.yaml").write_text(yaml.safe_dump(TINY))
    pr = load_station(tmp_path / "station.yaml").settings.process
    assert pr == {"weld_times_s": [0.0] * len(TINY["welds"]), "fixed_time_s": 0.0, "takt_s": None}


# -- first contact (issue 26): unit slips, a normal into the part, what a capsule's length is -----------
@pytest.mark.parametrize("change, field, words", [
    (lambda d: d["settings"].__setitem__("process", {"weld_time_s": 800}), "settings.process.weld_time_s",
     ("is 800 s, more than 60 s", "seconds: 0.8 for 800 ms?")),
    (lambda d: d["welds"][0].__setitem__("process_time_s", 1500), "welds[0].process_time_s",
     ("is 1500 s", "1.5 for 1500 ms?")),
    (lambda d: d["settings"].__setitem__("process", {"fixed_time_s": 12000}), "settings.process.fixed_time_s",
     ("is 12000 s, more than 1800 s",)),
    (lambda d: d["settings"].__setitem__("process", {"takt_s": 45000}), "settings.process.takt_s",
     ("is 45000 s", "45 for 45000 ms?")),
    (lambda d: d["tool"].__setitem__("mass_kg", 28000), "tool.mass_kg",
     ("is 28000 kg", "the mass is in kg: 28 for 28000 g?")),
])
def test_unit_slips_are_refused_with_the_unit(tmp_path, capfd, change, field, words):
    refused(tmp_path, capfd, edit(change), field, *words)


def test_a_weld_normal_into_the_part_is_named_as_such(tmp_path, capfd):
    """A normal that points into the table (the tool would come from inside the part) is named as that, with
    the flipped normal, not as a tip that penetrates the part."""
    def flip(d):
        d["welds"][0]["tcp"]["normal"] = [0, 0, -1]
    e = refused(tmp_path, capfd, edit(flip), "welds[0].tcp.normal", "points into table", "flip it to [0, 0, 1]")
    assert "penetrates" not in str(e)


def test_a_capsules_length_is_its_cylindrical_part():
    """The schema says what a capsule's length is, and the body built from it spans length + 2 radius."""
    from ecomotion.robot.bodies import make_body
    from ecomotion.station.schema import station_schema

    text = station_schema()["$defs"]["shape"]["properties"]["length"]["description"]
    assert "cylindrical part only" in text and "length + 2 radius" in text
    b = make_body({"name": "c", "type": "capsule", "radius": 0.008, "length": 0.024, "xyz": [0, 0, 0.43],
                   "rpy_deg": [0, 0, 0]}, 0,
                  "f", "tool.collision[0]", {})
    b.geometry.computeLocalAABB()
    lo, hi = np.asarray(b.geometry.aabb_local.min_), np.asarray(b.geometry.aabb_local.max_)
    assert hi[2] - lo[2] == pytest.approx(0.024 + 2 * 0.008)
    assert b.placement.act(hi)[2] == pytest.approx(0.45) and b.placement.act(lo)[2] == pytest.approx(0.41)


def test_the_schema_and_the_docs_name_the_same_robot():
    from ecomotion.station.schema import station_schema

    root = Path(__file__).resolve().parents[2]
    model = station_schema()["properties"]["robot"]["properties"]["model"]["description"]
    assert "IRB 6640-185/2.80" in model
    assert "IRB 6640-185/2.80" in (root / "README.md").read_text()  # the quick start's station
    assert "IRB 6640-185/2.80" in (root / "docs" / "workflow.md").read_text()  # the layout table
    for page in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        assert "180/2.55" not in page.read_text(), page.name
    assert "180/2.55" not in (root / "workflow" / "ecomotion" / "robot" / "robots" / "irb6640" / "README.md").read_text()
