"""Clearance against hand calculations; the motion bound and the certificates against an independent
dense check (tests/dense_clearance.py: samples every <= 1 mm of motion of any robot point)."""

import numpy as np
import pinocchio as pin
import pytest

from cells import FLANGE_X, GUN_MIDDLE_X, AXIS_Z, tiny_cell
from dense_clearance import dense_path_clearance, dense_trajectory_clearance
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.geometry.certificate import certify_trajectory
from ecomotion.geometry.collision import CollisionModel, _support
from ecomotion.robot.joints import placements_many
from ecomotion.robot.robot import build_robot
from ecomotion.station.environment import build_environment
from ecomotion.station.schema import read_station_file

# A ball of radius 0.1 centred 0.5 m above the gun body's middle at q = 0 (the gun body is a capsule of
# radius 0.07 on the tool axis from 0.07 to 0.27 m beyond the flange): 0.5 - 0.07 - 0.1 = 0.33 m from it.
BALL_CENTRE = np.array([GUN_MIDDLE_X, 0.0, AXIS_Z + 0.5])
NOZZLE_X = (FLANGE_X + 0.295, FLANGE_X + 0.395)  # the nozzle's axis segment at q = 0 (capsule radius 0.025)
WRIST = np.array([FLANGE_X - 0.2, 0.0, AXIS_Z])  # joint 5's axis (along y) crosses the tool axis here


@pytest.fixture(scope="module")
def ball_cell(tmp_path_factory):
    return tiny_cell(tmp_path_factory.mktemp("ball"), [{"name": "ball", "type": "sphere", "radius": 0.1,
                                                         "xyz": BALL_CENTRE}])


def test_distance_matches_hand_calculation(ball_cell):
    c = ball_cell.clearance(np.zeros(6))
    assert c.phi_env == pytest.approx(0.33, abs=1e-6)
    assert c.pair_env == ("tool/gun_body", "env/ball")


def _segment_distance(p, a, b):
    d = b - a
    t = np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0)
    return float(np.linalg.norm(p - a - t * d))


def test_signed_distance_decreases_into_penetration(ball_cell):
    """Joint 5 turns the tool up towards the ball until the tool axis points at its centre: the clearance
    falls strictly at every step, follows the sphere-capsule signed distance computed by hand (gun body,
    nozzle and stud tip segments turning about the wrist), and ends in a penetration of 10.8 cm, reported
    negative."""
    rel = BALL_CENTRE - WRIST
    top = np.arctan2(rel[2], rel[0])  # the tool axis through the ball's centre
    angles = np.linspace(0.0, top, 13)
    phis = np.array([ball_cell.clearance(np.array([0, 0, 0, 0, -a, 0])).phi_env for a in angles])
    hand = []
    for a in angles:
        u = np.array([np.cos(a), 0.0, np.sin(a)])
        gun = _segment_distance(BALL_CENTRE, WRIST + 0.27 * u, WRIST + 0.47 * u) - 0.07 - 0.1
        nozzle = _segment_distance(BALL_CENTRE, WRIST + 0.495 * u, WRIST + 0.595 * u) - 0.025 - 0.1
        tip = _segment_distance(BALL_CENTRE, WRIST + 0.618 * u, WRIST + 0.642 * u) - 0.008 - 0.1
        hand.append(min(gun, nozzle, tip))
    assert np.allclose(phis, hand, atol=1e-6)
    assert np.all(np.diff(phis) < 0)
    assert np.linalg.norm(rel) < 0.642  # the tip's segment passes through the ball's centre
    assert phis[-1] == pytest.approx(-0.008 - 0.1, abs=1e-6)


def test_weights_bound_point_velocities(ball_cell):
    """w_j(q) >= |dp/dq_j| for every support point (finite differences)."""
    cm = ball_cell
    rng = np.random.default_rng(0)
    r = cm.robot
    model, data = r.model, r.model.createData()
    for _ in range(10):
        q = rng.uniform(r.q_lower, r.q_upper)
        w = cm.weights(q)
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = 1e-6
            for g in cm.robot_objs:
                p, rad = _support(g.geometry)
                def world(qq):
                    pin.forwardKinematics(model, data, qq)
                    M = data.oMi[g.parentJoint] * g.placement
                    return p @ M.rotation.T + M.translation
                v = np.linalg.norm(world(q + dq) - world(q), axis=1) / 1e-6
                assert np.all(v + rad <= w[j] + 1e-4)


def test_motion_bound_holds_for_finite_motions(ball_cell):
    cm = ball_cell
    rng = np.random.default_rng(1)
    r = cm.robot
    model, data = r.model, r.model.createData()
    pts = [(g, _support(g.geometry)[0]) for g in cm.robot_objs]
    for _ in range(20):
        q = rng.uniform(r.q_lower, r.q_upper) * 0.8
        dq = rng.uniform(-0.5, 0.5, 6)
        bound = cm.motion_bound(cm.weights(q), dq)
        moved = 0.0
        for g, p in pts:
            pin.forwardKinematics(model, data, q)
            A = data.oMi[g.parentJoint] * g.placement
            pin.forwardKinematics(model, data, q + dq)
            B = data.oMi[g.parentJoint] * g.placement
            moved = max(moved, np.max(np.linalg.norm((p @ B.rotation.T + B.translation) - (p @ A.rotation.T + A.translation), axis=1)))
        assert moved <= bound + 1e-9



def test_the_batched_placements_are_pinocchios(ball_cell):
    """placements_many (every row's joint placements at once along the chain) equals pinocchio's oMi row by row,
    and so does its fallback (pinocchio's forward kinematics per row, for joints the chain does not cover)."""
    cm = ball_cell
    assert cm._chain is not None  # the IRB 6640's revolute joints: the batched chain
    rng = np.random.default_rng(5)
    Q = rng.uniform(cm.robot.q_lower, cm.robot.q_upper, (200, cm.model.nq))
    R, T = placements_many(cm.model, cm.data, cm._chain, Q)
    R0, T0 = placements_many(cm.model, cm.data, None, Q)
    for i in range(0, len(Q), 17):
        pin.forwardKinematics(cm.model, cm.data, Q[i])
        for j in range(cm.model.njoints):
            np.testing.assert_allclose(R[i, j], cm.data.oMi[j].rotation, rtol=0, atol=1e-14)
            np.testing.assert_allclose(T[i, j], cm.data.oMi[j].translation, rtol=0, atol=1e-14)
    np.testing.assert_allclose(R0, R, rtol=0, atol=1e-14)
    np.testing.assert_allclose(T0, T, rtol=0, atol=1e-14)


def test_step_bounds_of_a_path_are_each_steps_motion_bound(ball_cell):
    """The replay's batched bounds (weights_many, step_bounds) are those of weights, grown_weights and
    motion_bound step by step, in paths longer than one batch, and bound how far a point moves in a step."""
    cm = ball_cell
    r = cm.robot
    rng = np.random.default_rng(2)
    Q = np.clip(np.cumsum(rng.normal(0.0, 0.05, (1500, 6)), axis=0) + 0.5 * (r.q_lower + r.q_upper),
                r.q_lower, r.q_upper)
    W = cm.weights_many(Q)
    np.testing.assert_allclose(W, np.array([cm.weights(q) for q in Q]), rtol=1e-12, atol=1e-14)
    b = cm.step_bounds(Q)
    steps = np.array([cm.motion_bound(cm.grown_weights(cm.weights(Q[i]), Q[i + 1] - Q[i]), Q[i + 1] - Q[i])
                      for i in range(len(Q) - 1)])
    np.testing.assert_allclose(b, steps, rtol=1e-12, atol=1e-15)
    assert cm.step_bounds(Q[:1]).shape == (0,)
    V = np.diff(Q, axis=0)  # the bounds of many rows at once are each row's, to the last bit
    grown = cm.grown_weights(W[:-1], V)
    np.testing.assert_array_equal(grown, [cm.grown_weights(W[i], V[i]) for i in range(len(V))])
    np.testing.assert_array_equal(cm.motion_bounds(grown, V), [cm.motion_bound(grown[i], V[i]) for i in range(len(V))])
    model, data = r.model, r.model.createData()
    pts = [(g, _support(g.geometry)[0]) for g in cm.robot_objs]
    for i in rng.choice(len(Q) - 1, 30, replace=False):  # along the straight step, not only at its end
        moved = 0.0
        for s in np.linspace(0.0, 1.0, 11)[1:]:
            for g, p in pts:
                pin.forwardKinematics(model, data, Q[i])
                A = data.oMi[g.parentJoint] * g.placement
                pin.forwardKinematics(model, data, Q[i] + s * (Q[i + 1] - Q[i]))
                B = data.oMi[g.parentJoint] * g.placement
                moved = max(moved, np.max(np.linalg.norm((p @ B.rotation.T + B.translation)
                                                         - (p @ A.rotation.T + A.translation), axis=1)))
        assert moved <= b[i] + 1e-12

# -- certificates against the independent dense check ---------------------------------------------------
# A J1 sweep carries the nozzle (the robot's farthest point from joint 1 at q = 0) along a circle of
# radius NOZZLE_R; small obstacles on or near that circle. Without self-collision pairs the certificate's
# steps are as long as its bound allows, so a bound that is too generous shows. (With the IRB 6640's
# list, link_2_2 and link_4_0 are 11.6 cm apart in every configuration sampled, which caps every step
# at (11.6 - 1) / 2 = 5.3 cm of motion and hides a bound twice too generous.)
NOZZLE_R = NOZZLE_X[1] - 0.017  # over the nozzle's axis segment, beyond the gun body's reach
OPEN = {"self_collision_pairs": []}


def _polar(r, theta, z):
    return [r * np.cos(theta), r * np.sin(theta), z]


def _pin_ball(theta, gap):
    """A 5 mm ball above the nozzle's circle at angle theta, ``gap`` [m] from the nozzle at the pass."""
    return {"name": "pin", "type": "sphere", "radius": 0.005, "xyz": _polar(NOZZLE_R, theta, AXIS_Z + 0.025 + 0.005 + gap)}


def _plate(theta):
    """A 2 x 20 x 20 mm plate across the nozzle's circle at angle theta, its thin side along the motion."""
    return {"name": "plate", "type": "box", "size": [0.02, 0.002, 0.02], "xyz": _polar(NOZZLE_R, theta, AXIS_Z),
            "rpy_deg": [0, 0, float(np.degrees(theta))]}


def _j1(theta):
    q = np.zeros(6)
    q[0] = theta
    return q


def _j1_trajectory(theta0, theta1, N, T, profile="rest to rest"):
    """Joint 1 from theta0 to theta1 in T [s] on N intervals, exact midpoint rule. Profiles: "rest to rest"
    (accelerating for the first half, then braking), "from rest" (constant acceleration), "cruise"
    (constant velocity)."""
    h = T / N
    a = {"rest to rest": 4 * (theta1 - theta0) / T**2 * np.where(np.arange(N) < N / 2, 1.0, -1.0),
         "from rest": np.full(N, 2 * (theta1 - theta0) / T**2), "cruise": np.zeros(N)}[profile]
    q, qd = [theta0], [(theta1 - theta0) / T if profile == "cruise" else 0.0]
    for k in range(N):
        q.append(q[-1] + h * qd[-1] + 0.5 * h * h * a[k])
        qd.append(qd[-1] + h * a[k])
    Q, QD, A = np.zeros((N + 1, 6)), np.zeros((N + 1, 6)), np.zeros((N, 6))
    Q[:, 0], QD[:, 0], A[:, 0] = q, qd, a
    return MidpointTrajectory(np.array([h]), N, Q, QD, A, np.zeros((N, 6)))


GAPS = [-0.002, -0.0005, 0.0005, 0.002, 0.005]  # the true smallest clearance is d_c + gap


@pytest.mark.parametrize("pairs", ["robot's list", "none"])
def test_certified_edges_keep_clearance_at_every_dense_sample(tmp_path, pairs):
    """Edges that pass a small ball within d_c - 2 mm ... d_c + 5 mm: every certified one keeps clearance
    >= d_c at every dense sample, the ones that dip below d_c are refused, and the certificate is tight
    enough to pass one 0.5 mm above d_c."""
    certified = []
    for gap in GAPS:
        cm = tiny_cell(tmp_path, [_pin_ball(0.3, 0.01 + gap)], **({} if pairs == "robot's list" else OPEN))
        ok, _, _ = cm.certify_segment(_j1(0.1), _j1(0.5))
        dense = dense_path_clearance(cm, np.vstack([_j1(0.1), _j1(0.5)]))
        assert dense.min_clearance_m == pytest.approx(cm.d_c + gap, abs=1e-6)  # the cell is what it claims
        if ok:
            certified.append(gap)
            assert dense.min_clearance_m >= cm.d_c
        else:
            assert gap < 0.002  # refused only where the margin is really thin
    assert 0.0005 in certified and -0.0005 not in certified


def test_certified_random_edges_in_the_tiny_station(tiny_station):
    """The claim of docs/steps.md (step (i): edges are certified) on a real cell (table, wall, the robot's
    self-collision list)."""
    cm = tiny_station.collision_model()
    rng = np.random.default_rng(2)
    certified = 0
    for _ in range(4):
        a = tiny_station.home
        b = a + rng.uniform(-0.6, 0.6, 6)
        ok, _, _ = cm.certify_segment(a, b)
        if ok:
            certified += 1
            assert dense_path_clearance(cm, np.vstack([a, b])).min_clearance_m >= cm.d_c
    assert certified >= 2


@pytest.mark.parametrize("theta", [0.2, 0.25, 0.3, 0.35, 0.38, 0.4])
def test_edge_through_a_thin_plate_is_refused(tmp_path, theta):
    cm = tiny_cell(tmp_path, [_plate(theta)], **OPEN)
    ok, _, _ = cm.certify_segment(_j1(0.0), _j1(0.6))
    assert not ok
    dense = dense_path_clearance(cm, np.vstack([_j1(0.0), _j1(0.6)]))
    assert dense.min_clearance_m < 0 and dense.pair == ("tool/nozzle", "env/plate")  # it really hits the plate


@pytest.mark.parametrize("pairs", ["robot's list", "none"])
def test_certified_trajectories_keep_clearance_at_every_dense_sample(tmp_path, pairs):
    """Rest-to-rest joint 1 motions past the small ball (q quadratic in time between nodes)."""
    certified = []
    for gap in GAPS:
        cm = tiny_cell(tmp_path, [_pin_ball(0.3, 0.01 + gap)], **({} if pairs == "robot's list" else OPEN))
        traj = _j1_trajectory(0.1, 0.5, N=5, T=0.6)
        cert = certify_trajectory(cm, traj)
        dense = dense_trajectory_clearance(cm, traj)
        assert dense.min_clearance_m == pytest.approx(cm.d_c + gap, abs=1e-6)
        if cert.ok:
            certified.append(gap)
            assert dense.min_clearance_m >= cm.d_c
        else:
            assert gap < 0.002
            assert dense.index in cert.failed_intervals  # it names the interval where clearance runs out
    assert 0.0005 in certified and -0.0005 not in certified


@pytest.mark.parametrize("N,profile", [(1, "from rest"), (4, "rest to rest"), (3, "cruise")])
@pytest.mark.parametrize("theta", [0.25, 0.35, 0.38])
def test_trajectory_through_a_thin_plate_is_refused(tmp_path, theta, N, profile):
    """From rest, the velocity at an interval's start says nothing about how far the interval goes."""
    cm = tiny_cell(tmp_path, [_plate(theta)], **OPEN)
    traj = _j1_trajectory(0.0, 0.6, N=N, T=0.8, profile=profile)
    cert = certify_trajectory(cm, traj)
    dense = dense_trajectory_clearance(cm, traj)
    assert dense.min_clearance_m < 0 and dense.pair == ("tool/nozzle", "env/plate")
    assert not cert.ok and dense.index in cert.failed_intervals


@pytest.mark.parametrize("ext", ["stl", "obj"])
def test_mesh_body_matches_its_primitive(tmp_path, ext):
    import trimesh
    import yaml
    from pathlib import Path

    trimesh.creation.box(extents=[0.4, 0.3, 0.2]).export(tmp_path / f"block.{ext}")
    d = yaml.safe_load((Path(__file__).resolve().parents[2] / "stations/tiny/station.yaml").read_text())
    pose = {"xyz": [1.2, 0.6, 1.5], "rpy_deg": [10, 0, 30]}
    out = []
    for body in ({"name": "b", "type": "box", "size": [0.4, 0.3, 0.2], **pose},
                 {"name": "b", "type": "mesh", "file": f"block.{ext}", **pose}):
        d["environment"] = [body]
        p = tmp_path / "station.yaml"
        p.write_text(yaml.safe_dump(d))
        raw = read_station_file(p)
        cm = CollisionModel(build_robot(raw), build_environment(raw), 0.01)
        out.append([cm.clearance(np.radians(q)).phi_env for q in ([0, 0, 0, 0, 30, 0], [20, 10, -10, 40, 60, 0])])
    assert np.allclose(out[0], out[1], atol=1e-6)


def test_a_mesh_file_is_read_by_trimesh_once_then_from_the_store(tmp_path, monkeypatch):
    """The arrays kept in the store are trimesh's reading of the file; a file whose bytes changed is read again."""
    import sys

    import trimesh

    from ecomotion.robot.bodies import _read_mesh

    monkeypatch.setenv("ECOMOTION_CACHE_DIR", str(tmp_path / "cache"))
    f = tmp_path / "block.stl"
    trimesh.creation.box(extents=[0.4, 0.3, 0.2]).export(f)
    v, t = _read_mesh("station.yaml", "environment[0].file", f)
    assert len(list((tmp_path / "cache" / "collision_meshes").glob("*.npz"))) == 1
    monkeypatch.setitem(sys.modules, "trimesh", None)  # importing it now raises
    v2, t2 = _read_mesh("station.yaml", "environment[0].file", f)
    assert np.array_equal(v, v2) and np.array_equal(t, t2) and t.shape == (12, 3)
    f.write_bytes(f.read_bytes()[:-50] + bytes(50))  # another file under the same name: not in the store
    with pytest.raises(ImportError):
        _read_mesh("station.yaml", "environment[0].file", f)
