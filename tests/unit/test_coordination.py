"""Two robots in one cell kept apart in time (ecomotion.coordination) on tiny_cell: two IRB 6640s with two
free joints each, 3.4 m apart, whose swings to their welds cross in the middle.

The motions here are velocity-tuned straight joint-space lines (the cell has only a floor), so the test
is about the coordination alone: started together the robots meet (the certificate and a dense check
without any bound agree), the computed waits keep them d_c apart along the whole time-aligned motion
(dense sampling, every pair of bodies, no bound), each wait is needed (removing it alone makes them
meet, densely), and no shorter wait would do (the meetings are sound: every offset at which two blocks
meet densely is a forbidden one)."""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from ecomotion.coordination import certify, schedule
from ecomotion.dynamics import motion as mo
from ecomotion.export import timeline
from ecomotion.coordination.conflicts import block_meeting
from ecomotion.coordination.proximity import Placed, RobotPair
from ecomotion.dynamics.objective import Objective
from ecomotion.errors import StationError
from ecomotion.station.cell import cell_field, robot_definition
from ecomotion.station.check import load_station
from ecomotion.station.yamlfile import load_mapping
from ecomotion.timing import TimingSettings, tune_velocity

ROOT = Path(__file__).resolve().parents[2]
CELL = ROOT / "stations" / "tiny_cell" / "station.yaml"
D_C = 0.01
RES = 0.01


def _tuned(st, a, b):
    path = np.linspace(a, b, 5)
    return tune_velocity(st.robot.model, path, st.robot.qd_max, st.robot.u_max, Objective(c_e=0.0),
                         TimingSettings(N=30)).trajectory


@pytest.fixture(scope="module")
def crossing():
    """Both robots' cycles (home -> weld, 0.5 s process time, weld -> home), their bodies and the meetings."""
    cycles, placed = {}, {}
    for r in ("left", "right"):
        st = load_station(CELL, None, r)
        blocks = [timeline.block(r, 0, "seg00", f"home -> {st.weld_names[0]}", _tuned(st, st.home, st.welds[0]),
                               (st.weld_names[0], None, 0.5, None, st.welds[0])),
                  timeline.block(r, 1, "seg01", f"{st.weld_names[0]} -> home", _tuned(st, st.welds[0], st.home), None)]
        cycles[r] = timeline.Cycle(r, tuple(blocks), st.home)
        placed[r] = Placed(st.robot, r)
    cons = schedule.meetings(cycles, placed, D_C, RES)
    return cycles, placed, cons, schedule.solve(cycles, cons, 30.0)


def _dense(cycles, placed, starts, cycle_ticks, step=1e-3):
    tl = {r: certify.timeline(c, starts[r], cycle_ticks) for r, c in cycles.items()}
    return certify.dense_pair(RobotPair(placed["left"], placed["right"]), tl["left"], tl["right"], step)


def test_motion_matches_its_trajectory_and_bounds_its_speed():
    st = load_station(CELL, None, "left")
    tr = _tuned(st, st.home, st.welds[0])
    m = mo.of_trajectory(tr)
    times = np.linspace(0, tr.duration, 97)
    q, qd, _ = tr.sample(times)
    mq, mqd = m.sample(times)
    assert np.allclose(q, mq, atol=1e-12) and np.allclose(qd, mqd, atol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(50):
        t0, t1 = np.sort(rng.uniform(0, tr.duration, 2))
        fine = np.linspace(t0, t1, 200)
        _, v = m.sample(fine)
        assert (np.abs(v).max(axis=0) <= m.speed(t0, t1) + 1e-12).all()
        mid, V = m.travel(t0, t1)
        qs, _ = m.sample(fine)
        assert (np.abs(qs - mid).max(axis=0) <= V + 1e-12).all()


def test_started_together_the_robots_meet(crossing):
    cycles, placed, _, sc = crossing
    starts = {r: (0, math.ceil(c.blocks[0].duration / schedule.TICK_S)) for r, c in cycles.items()}
    end = max(s[-1] + sc.durations[r][-1] for r, s in starts.items())
    tl = {r: certify.timeline(c, starts[r], end) for r, c in cycles.items()}
    pair = RobotPair(placed["left"], placed["right"])
    assert not certify.certify_pair(pair, tl["left"], tl["right"], D_C).ok
    d, _ = _dense(cycles, placed, starts, end)
    assert d < 0  # they pass through each other, densely and without any bound


def test_the_waits_keep_clearance_densely_and_each_is_needed(crossing):
    cycles, placed, cons, sc = crossing
    assert sc.status == "optimal"
    waits = [(r, k, w) for r in cycles for k, w in enumerate(sc.waits_s(r)) if w > 0]
    assert waits, "crossing motions need a wait"
    tl = certify.schedule_timelines(cycles, sc)
    cert = certify.certify_pair(RobotPair(placed["left"], placed["right"]), tl["left"], tl["right"], D_C)
    assert cert.ok and cert.min_clearance_m >= D_C
    d, _ = _dense(cycles, placed, sc.starts, sc.cycle_ticks)
    assert d >= D_C
    for r, k, w in waits:
        starts = schedule.without_wait(sc, r, k)
        end = max(starts[x][-1] + sc.durations[x][-1] for x in starts)
        d, t = _dense(cycles, placed, starts, max(end, sc.cycle_ticks))
        assert d < D_C, f"without {r}'s wait of {w:.3f} s before block {k} they stay {d * 1000:.1f} mm apart"
    assert all(w["meetings"] for w in schedule.why_waits(sc))


def test_no_shorter_wait_keeps_them_apart(crossing):
    """The schedule is the smallest: every robot's waits cut by a few resolutions make them meet densely."""
    cycles, placed, _, sc = crossing
    for r in cycles:
        for k, w in enumerate(sc.waits_s(r)):
            if w <= 0:
                continue
            cut = int(round(3 * RES / schedule.TICK_S))
            starts = {x: list(v) for x, v in sc.starts.items()}
            starts[r] = [s - cut if n >= k else s for n, s in enumerate(starts[r])]
            d, _ = _dense(cycles, placed, starts, sc.cycle_ticks)
            assert d < D_C, f"{r}'s wait before block {k} could be {3 * RES:.2f} s shorter"


def test_every_offset_at_which_blocks_meet_is_forbidden(crossing):
    """Soundness of the meetings: sampled densely, two blocks started at an offset outside the forbidden
    intervals never come closer than d_c."""
    cycles, placed, _, _ = crossing
    pair = RobotPair(placed["left"], placed["right"])
    for i, j in itertools.product(range(2), range(2)):
        ma, mb = cycles["left"].blocks[i].motion, cycles["right"].blocks[j].motion
        m = block_meeting(pair, ma, mb, D_C, RES)
        for off in np.linspace(-mb.duration, ma.duration, 41):
            if any(lo <= off <= hi for lo, hi in m.intervals):
                continue
            t = np.arange(max(0.0, off), min(ma.duration, off + mb.duration), 2e-3)
            qa, _ = ma.sample(t)
            qb, _ = mb.sample(t - off)
            assert min((pair.dense(x, y) for x, y in zip(qa, qb)), default=np.inf) >= D_C, (i, j, off)


def test_cell_files_name_the_robot_s_field(tmp_path):
    raw = load_mapping(CELL, "station")
    assert cell_field(CELL, raw, "right", "welds[0].joints_deg") == "robots[1].welds[0].joints_deg"
    assert cell_field(CELL, raw, "left", "parked_robots[0].joints_deg[1]") == "robots[1].home.joints_deg[1]"
    text = CELL.read_text().replace("      - {name: spot_r, joints_deg: [25, 35]}",
                                    "      - {name: spot_r, joints_deg: [25, 35, 3]}")
    f = tmp_path / "station.yaml"
    f.write_text(text)
    with pytest.raises(StationError, match=r"robots\[1\]\.welds\[0\]\.joints_deg: has 3 values"):
        load_station(f, None, "right")
    for old, new, field in (("avoid: coordinated\n    robot:\n      model: irb6640\n      base",
                             "avoid: sometimes\n    robot:\n      model: irb6640\n      base", r"robots\[1\]\.avoid"),
                            ("  - name: right", "  - name: left", r"robots\[1\]\.name: duplicate"),
                            ("  - name: right", "  - name: right.arm", r"robots\[1\]\.name: 'right.arm'")):
        f.write_text(CELL.read_text().replace(old, new, 1))
        with pytest.raises(StationError, match=field):
            load_station(f, None, "left")
    with pytest.raises(StationError, match="lists several robots"):
        load_station(CELL)


def test_avoid_static_parks_the_other_robot_at_home(tmp_path):
    raw = load_mapping(CELL, "station")
    one = robot_definition(CELL, raw, "left")
    assert "parked_robots" not in one and one["name"] == "tiny_cell.left"
    f = tmp_path / "station.yaml"
    f.write_text(CELL.read_text().replace("avoid: coordinated", "avoid: static"))
    st = load_station(f, None, "left")
    parked = [b.name for b in st.environment if b.name.startswith("right/")]
    assert "right/tool/gun_body" in parked and len(parked) > 5
    # the parked robot is where the right robot stands at home: the left's distance to it is the robots' distance
    right = load_station(CELL, None, "right")
    cm = st.collision_model()
    pair = RobotPair(Placed(st.robot, "left"), Placed(right.robot, "right"))
    for q in (st.home, st.welds[0]):
        c = cm.clearance(q)
        d, _ = pair.distance(q, right.home)
        assert c.phi_env == pytest.approx(min(d, cm.clearance(q).phi_env), abs=1e-9)
        assert min(d, 10.0) == pytest.approx(min(c.phi_env if c.pair_env[1].startswith("env/right/") else 10.0, d),
                                             abs=1e-6)


def test_robots_whose_homes_meet_are_refused(tmp_path):
    """Both robots start and end at home: homes within d_c of each other are refused before any job."""
    f = tmp_path / "station.yaml"
    f.write_text(CELL.read_text().replace("home: {joints_deg: [-60, -10]}", "home: {joints_deg: [0, 40]}"))
    with pytest.raises(StationError, match=r"robots\[1\]\.home\.joints_deg: at home, in collision: .* env/left/"):
        load_station(f, None, "right")
    fig4 = ROOT / "stations" / "fig4_cell" / "station.yaml"
    with pytest.raises(StationError, match=r"settings\.sequence\.order: a station with several robots"):
        load_station(fig4, {"sequence": {"order": "optimise"}}, "left")


def test_a_static_robot_s_jobs_build_the_parked_robot_from_the_cell_record(tmp_path):
    """avoid: static changes the robot's geometry digest (its segment jobs rerun) and its cell record, from
    which the jobs build the cell, holds the parked robot."""
    from ecomotion.station.build import load_cell
    from ecomotion.station.prepared import prepare, store

    f = tmp_path / "station.yaml"
    f.write_text(CELL.read_text().replace("avoid: coordinated", "avoid: static", 1))
    static, free = prepare(f, None, "left"), prepare(CELL, None, "left")
    assert static.robot == free.robot == "left"
    assert static.geometry_digest != free.geometry_digest and static.digests["robot"] == free.digests["robot"]
    store(static, tmp_path / "cache")
    cell = load_cell(static.geometry_digest, D_C, tmp_path / "cache")
    names = [b.name for b in cell.environment]
    assert "floor" in names and "right/tool/gun_body" in names
    cm = cell.collision_model()
    assert cm.phi(np.array(static.home)) >= D_C
