"""Tracking under model error (ecomotion.tracking): the linearisation, the nominal closed loop, LQR against PD,
the dense clearance of a tracked motion and the refusal of a motion that grazes.

The motions are built here (rest-to-rest, constant acceleration per interval: exactly a midpoint trajectory),
so no planner or solver runs; the stations carry the default dynamics (drive model: rotor inertia and friction).
(Not tests/unit/test_tracking.py: tests/workflow/test_tracking.py is another tracking, of what an edit reruns.)
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.tracking.evaluate import FLAGGED, REFUSED, VERDICT_OK, TrackingSettings, verdicts
from ecomotion.tracking.lqr import LqrWeights, PdGains, discretize, lqr_schedule, pd_schedule
from ecomotion.tracking.measure import dense_clearance, deviation, tracked_clearance
from ecomotion.tracking.perturb import NOMINAL, Perturbation, perturbations
from ecomotion.tracking.plant import Payload, nominal_plant
from ecomotion.tracking.simulate import Reference, simulate


def rest_to_rest(q0, q1, duration: float, N: int = 40) -> MidpointTrajectory:
    """Accelerate for the first half, brake for the second (constant per interval): the midpoint rule holds
    exactly, so it is a planned motion of the kind the steps write (u is not used by the tracking)."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    h = duration / N
    a = 4.0 * (q1 - q0) / duration ** 2
    qdd = np.vstack([np.tile(a, (N // 2, 1)), np.tile(-a, (N - N // 2, 1))])
    q, qd = [q0], [np.zeros_like(q0)]
    for i in range(N):
        q.append(q[-1] + h * qd[-1] + 0.5 * h * h * qdd[i])
        qd.append(qd[-1] + h * qdd[i])
    return MidpointTrajectory(np.array([h]), N, np.array(q), np.array(qd), qdd, np.zeros((N, len(q0))))


def loops(robot, traj, bandwidth_hz=10.0, pd_hz=None, hold_s=0.1):
    nom = nominal_plant(robot)
    ref = Reference(traj, nom, 1e-3, hold_s)
    q, qd, tau, _ = ref.grid()
    return ref, {"lqr": lqr_schedule(nom, q, qd, tau, 1e-3, robot.u_max, LqrWeights(bandwidth_hz)),
                 "pd": pd_schedule(nom, q, 1e-3, PdGains(bandwidth_hz if pd_hz is None else pd_hz))}


def test_the_linearisation_is_the_forward_dynamics_derivative_and_the_casadi_rnea_agrees(tiny_default):
    """Plant.linearize (computeABADerivatives with armature, plus the smooth friction's slope) against central
    differences of the forward dynamics, and against the casadi RNEA of dynamics/symbolic.py: for ID(q, qd, qdd)
    = tau, dqdd/dx = -M^-1 dID/dx and B = M^-1 with M = dID/dqdd."""
    import casadi as ca

    from ecomotion.dynamics.friction import Friction
    from ecomotion.dynamics.symbolic import inverse_dynamics

    robot = tiny_default.robot
    plant = nominal_plant(robot)
    assert np.all(plant.model.armature > 0) and np.all(plant.coulomb > 0)  # the drive model is on
    rng = np.random.default_rng(3)
    n = plant.n
    q, qd, tau = tiny_default.home + rng.uniform(-0.3, 0.3, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-500, 500, n)
    A, B = plant.linearize(q, qd, tau)
    eps = 1e-6
    cols = []
    for j in range(2 * n):
        d = np.zeros(2 * n)
        d[j] = eps
        cols.append((plant.forward(q + d[:n], qd + d[n:], tau) - plant.forward(q - d[:n], qd - d[n:], tau)) / (2 * eps))
    fd = np.column_stack(cols)
    assert np.abs(A[n:] - fd).max() <= 1e-5 * max(1.0, np.abs(fd).max())
    fdB = np.column_stack([(plant.forward(q, qd, tau + eps * 1e3 * e) - plant.forward(q, qd, tau - eps * 1e3 * e))
                           / (2e3 * eps) for e in np.eye(n)])
    assert np.abs(B[n:] - fdB).max() <= 1e-8 * max(1.0, np.abs(fdB).max())
    f_id = inverse_dynamics(plant.model, Friction(plant.viscous, plant.coulomb), plant.eps)
    qs, vs, as_ = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("a", n)
    out = f_id(qs, vs, as_)
    jac = ca.Function("j", [qs, vs, as_], [ca.jacobian(out, qs), ca.jacobian(out, vs), ca.jacobian(out, as_)])
    qdd = plant.forward(q, qd, tau)
    assert np.abs(np.asarray(f_id(q, qd, qdd)).ravel() - tau).max() < 1e-8 * np.abs(tau).max()
    dq, dv, M = (np.asarray(x) for x in jac(q, qd, qdd))
    Minv = np.linalg.inv(M)
    assert np.allclose(A[n:, :n], -Minv @ dq, rtol=1e-7, atol=1e-9)
    assert np.allclose(A[n:, n:], -Minv @ dv, rtol=1e-7, atol=1e-9)
    assert np.allclose(B[n:], Minv, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("controller", ["lqr", "pd"])
def test_nominal_arm_without_delay_tracks_the_plan_exactly(two_dof_default, controller):
    """The feedforward is the nominal inverse dynamics of the plan: on the nominal arm without delay the error
    stays zero, the feedback with it, and the tracked motion is the planned one up to the integration
    (classical Runge-Kutta, 0.5 ms steps): below 1e-9 rad and 1e-9 m, its clearance the planned one's."""
    st = two_dof_default
    traj = rest_to_rest(st.home, st.welds[0], 1.0)
    ref, sched = loops(st.robot, traj)
    tr = simulate(ref, NOMINAL.plant(st.robot, Payload.of(st.raw["tool"])), sched[controller], st.robot.u_max, 0)
    assert not tr.diverged and tr.saturated == 0
    assert tr.times[-1] >= traj.duration + 0.1 - 1e-9
    dev = deviation(st.robot, tr.times, tr.q, tr.q_ref)
    assert dev.joint_rad < 1e-9 and dev.tcp_m < 1e-9
    assert np.abs(tr.qd - tr.qd_ref).max() < 1e-8
    cm = st.collision_model()
    planned, profile = dense_clearance(cm, tr.times, tr.q_ref)
    assert tracked_clearance(cm, profile, tr.times, tr.q, tr.q_ref).min_clearance_m == pytest.approx(
        planned.min_clearance_m, abs=1e-9)


def test_a_model_error_makes_an_error_and_the_perturbed_arm_differs(two_dof_default):
    """The check above can fail: the same loop on the heavy arm (payload +20 %, centre of mass +2 cm, friction
    +30 %, rotor inertia +10 %, one period of delay) leaves the plan by a measurable amount."""
    st = two_dof_default
    traj = rest_to_rest(st.home, st.welds[0], 1.0)
    ref, sched = loops(st.robot, traj)
    heavy = [p for p in perturbations("extremes") if p.name == "heavy"][0]
    tr = simulate(ref, heavy.plant(st.robot, Payload.of(st.raw["tool"])), sched["lqr"], st.robot.u_max, heavy.delay)
    assert deviation(st.robot, tr.times, tr.q, tr.q_ref).tcp_m > 1e-5


def test_lqr_tracks_a_fast_motion_with_a_heavy_payload_error_that_a_soft_pd_does_not(two_dof_default):
    """A fast motion (1 s, joints at up to 98 % of their speed limits) on an arm whose payload is 50 % heavier
    than planned (and friction +30 %, rotor inertia +10 %, one period of delay). Bound: 2 mm of TCP deviation.
    The LQR at its default 10 Hz stays within it; a PD tuned softly (1 Hz, the gains an inertia-scaled servo
    loop would have on a compliant arm) does not (about 28 mm): without the gravity and coupling terms of the
    model its error follows the payload's unmodelled weight through the whole motion."""
    st = two_dof_default
    traj = rest_to_rest(st.home, st.welds[0], 1.0)
    assert (np.abs(traj.qd).max(axis=0) / st.robot.qd_max).max() > 0.9
    ref, sched = loops(st.robot, traj, 10.0, pd_hz=1.0)
    arm = Perturbation("heavy payload", 1.5, (0.0, 0.0, 0.0), 1.3, 1.1, 1).plant(st.robot, Payload.of(st.raw["tool"]))
    bound = 2e-3
    lqr = simulate(ref, arm, sched["lqr"], st.robot.u_max, 1)
    pd = simulate(ref, arm, sched["pd"], st.robot.u_max, 1)
    assert deviation(st.robot, lqr.times, lqr.q, lqr.q_ref).tcp_m < bound
    assert deviation(st.robot, pd.times, pd.q, pd.q_ref).tcp_m > bound


@pytest.mark.parametrize("fixture", ["two_dof_default", "two_dof_station"])
def test_at_equal_bandwidth_lqr_stabilises_a_pose_where_gravity_defeats_the_pd(fixture, request):
    """The structural difference at the same design bandwidth: the PD's gains know only the inertia, the LQR's
    the linearised gravity too. At the motion's end (the weld) gravity pulls the arm away with a stiffness of
    several 1000 Nm/rad; a 0.25 Hz PD (Kp = omega^2 M_jj, a few 1000 Nm/rad) is unstable there (a discrete
    closed-loop eigenvalue outside the unit circle), the LQR designed for the same 0.25 Hz is stable. With the
    drive model the friction (F_c / eps near rest) only slows the PD's drift; on the paper's rigid model
    (two_dof_station) its error in the 3 s end hold grows beyond 0.5 rad (diverged) while the LQR's settles
(to the static offset of the unmodelled payload weight: neither loop has an integral term)."""
    st = request.getfixturevalue(fixture)
    traj = rest_to_rest(st.home, st.welds[0], 1.5)
    ref, sched = loops(st.robot, traj, 0.25, hold_s=3.0)
    nom = nominal_plant(st.robot)
    q, qd, tau, _ = ref.grid()
    Ad, Bd = discretize(*nom.linearize(q[-1], qd[-1], tau[-1]), 1e-3)
    radius = {c: np.abs(np.linalg.eigvals(Ad - Bd @ s.gains[-1])).max() for c, s in sched.items()}
    assert radius["lqr"] < 1.0 < radius["pd"]
    if fixture == "two_dof_default":
        return
    arm = Perturbation("heavy payload", 1.2).plant(st.robot, Payload.of(st.raw["tool"]))
    lqr = simulate(ref, arm, sched["lqr"], st.robot.u_max, 0)
    pd = simulate(ref, arm, sched["pd"], st.robot.u_max, 0)
    assert pd.diverged  # a joint error beyond 0.5 rad
    assert not lqr.diverged and np.abs(lqr.q[-1] - lqr.q[-200]).max() < 1e-3  # settled in the last 0.2 s


@pytest.fixture(scope="module")
def grazing(two_dof_default):
    """A motion built to graze, tracked by the job's own step with the refusal setting: a 0.8 s move towards
    the wall (ending 2 cm from it) in a cell whose d_c is put a hair (0.03 mm) below the planned motion's dense
    clearance, and settings.tracking {min_clearance_m: d_c, on_violation: refuse}. Returns (d_c, the job's rows).
    (The clearances are distances, independent of d_c: the tests below judge the same rows at other thresholds.)"""
    from ecomotion.steps.track import track_step

    st = two_dof_default
    traj = rest_to_rest(st.home, np.radians([44.0, -24.0]), 0.8)
    ref = Reference(traj, nominal_plant(st.robot))
    q, _, _, times = ref.grid()
    d_c = dense_clearance(st.collision_model(), times, q)[0].min_clearance_m - 3e-5
    cell = SimpleNamespace(robot=st.robot, collision_model=lambda: st.collision_model(d_c))
    settings = TrackingSettings.of({"min_clearance_m": d_c, "on_violation": "refuse"})
    rows, gains = track_step(cell, Payload.of(st.raw["tool"]), [(0, traj, "converged")], 0.0, settings)
    assert len(gains) == 1 and len(gains[0]["k"]) == ref.steps + 1
    return d_c, rows


def test_a_grazing_motion_is_refused_and_a_clear_one_is_not(grazing):
    """On the nominal arm the grazing motion keeps d_c; tracked on the perturbed arms (its TCP deviation is
    0.2 mm) the heavy one comes 0.1 mm closer, below d_c: the job refuses it (on_violation refuse), flags it
    with flag. The same motion against a threshold 2 cm lower is not refused, nor on the nominal arm alone."""
    d_c, rows = grazing
    nominal = [r for r in rows if r["perturbation"] == "nominal"]
    assert all(r["min_clearance_m"] >= d_c for r in nominal)
    assert all(r["max_tcp_deviation_m"] > 1e-4 for r in rows if r["perturbation"] != "nominal")
    assert min(r["min_clearance_m"] for r in rows) < d_c
    assert {r["verdict"] for r in rows} == {REFUSED}  # the setting, through the job's step
    assert all(r["min_clearance_allowed_m"] == d_c and r["clearance_required_m"] == d_c for r in rows)
    assert {r["verdict"] for r in verdicts(rows, d_c, "flag")} == {FLAGGED}
    assert {r["verdict"] for r in verdicts(nominal, d_c, "refuse")} == {VERDICT_OK}
    assert {r["verdict"] for r in verdicts(rows, d_c - 0.02, "refuse")} == {VERDICT_OK}
    with pytest.raises(ValueError, match="on_violation"):
        verdicts(rows, d_c, "ignore")


@pytest.mark.parametrize("case", ["tiny_default", "two_dof_default"])
def test_the_tracked_clearance_bound_skips_nothing_that_matters(case, request):
    """tracked_clearance (scanning only the intervals whose bound is below the best found) against the full
    dense scan of the same tracked motion (dense_clearance): equal within coal's GJK tolerance (its warm starts
    differ between the two scans). On the 6-joint arm the closest pair is a self pair at a nearly constant
    distance (nothing to skip); towards the two-joint station's wall the closest point is at the end, and the
    scan skips most of the motion."""
    st = request.getfixturevalue(case)
    if case == "tiny_default":
        traj = rest_to_rest(st.home, st.home + np.radians([25, 10, -10, 30, -20, 40]), 0.8, 20)
    else:
        traj = rest_to_rest(st.home, np.radians([44.0, -24.0]), 0.8)
    ref, sched = loops(st.robot, traj)
    heavy = [p for p in perturbations("extremes") if p.name == "heavy"][0]
    tr = simulate(ref, heavy.plant(st.robot, Payload.of(st.raw["tool"])), sched["pd"], st.robot.u_max, 1)
    assert deviation(st.robot, tr.times, tr.q, tr.q_ref).tcp_m > 1e-4
    cm = st.collision_model()
    _, profile = dense_clearance(cm, tr.times, tr.q_ref)
    full, _ = dense_clearance(cm, tr.times, tr.q)
    fast = tracked_clearance(cm, profile, tr.times, tr.q, tr.q_ref)
    assert fast.min_clearance_m == pytest.approx(full.min_clearance_m, abs=1e-6)  # coal GJK tolerance
    if case == "two_dof_default":
        assert fast.samples < full.samples / 2


def test_perturbation_sets_and_payload():
    """The sets: extremes 3 arms, corners 65, montecarlo reproducible from its seed; each starts nominal."""
    assert [p.name for p in perturbations("extremes")] == ["nominal", "heavy", "light"]
    corners = perturbations("corners")
    assert len(corners) == 65 and corners[0].is_nominal and all(p.delay == 1 for p in corners[1:])
    a, b = perturbations("montecarlo", samples=5, seed=7), perturbations("montecarlo", samples=5, seed=7)
    assert a == b and a != perturbations("montecarlo", samples=5, seed=8)
    r = {"payload_mass": 0.2, "payload_com_m": 0.02, "friction": 0.3, "rotor_inertia": 0.1}
    for p in a[1:]:
        assert abs(p.payload_mass - 1) <= r["payload_mass"] and max(map(abs, p.com_shift)) <= r["payload_com_m"]
    with pytest.raises(ValueError, match="unknown set"):
        perturbations("grid")


def test_a_perturbed_payload_changes_only_the_flange_link(two_dof_default):
    """with_payload: a mass factor 1 and no shift give the nominal model back; +20 % adds 20 % of the tool's
    mass to the flange's joint and nothing elsewhere."""
    st = two_dof_default
    payload = Payload.of(st.raw["tool"])
    nom = nominal_plant(st.robot).model
    same = NOMINAL.plant(st.robot, payload).model
    heavy = Perturbation("h", 1.2).plant(st.robot, payload).model
    masses = lambda m: np.array([m.inertias[j].mass for j in range(m.njoints)])  # noqa: E731
    assert np.allclose(masses(same), masses(nom), atol=1e-9)
    diff = masses(heavy) - masses(nom)
    assert diff[-1] == pytest.approx(0.2 * payload.mass_kg) and np.allclose(diff[:-1], 0.0)


def test_station_table_and_the_run_summary_name_a_refused_motion(grazing):
    """report.tracking.station_tracking over the job's rows (the grazing motion as two segments): the worst arm
    per segment, margins against d_c, the flagged and refused counts; a refused motion makes the station
    incomplete in the run's end summary, and the same rows judged at 0 refuse nothing."""
    import pandas as pd

    from ecomotion.jobs.outcome import StationOutcome, refused_motions, summarize
    from ecomotion.report.tracking import station_tracking, worst_per_segment
    from ecomotion.results.columns import TRACKING, TRACKING_STATION

    d_c, job = grazing
    rows = [dict(r, segment=s) for s in (0, 1) for r in job]
    planned = rows[0]["planned_clearance_m"]
    judged = pd.DataFrame(rows)
    table = station_tracking(judged)
    assert list(table.columns) == TRACKING_STATION.names and set(table["controller"]) == {"lqr", "pd"}
    lqr = table[table["controller"] == "lqr"].iloc[0]
    assert lqr["refused"] == lqr["flagged"] == 2 and lqr["worst_perturbation"] == "heavy"
    assert lqr["worst_clearance_m"] < planned and lqr["margin_m"] == pytest.approx(lqr["worst_clearance_m"] - d_c)
    assert lqr["below_dc"] == 2 and lqr["arms"] == 3
    assert len(worst_per_segment(judged)) == 4  # 2 segments x 2 controllers
    refused = refused_motions(table)
    assert len(refused) == 2 and "2 of 2 segments" in refused[0]
    out = StationOutcome("two_dof/base", 2, (), (), refused)
    assert not out.complete and summarize([out])[0].startswith("ecomotion: refused: two_dof/base")
    ok = verdicts(rows, 0.0, "refuse")
    assert refused_motions(station_tracking(pd.DataFrame([TRACKING.row(**r) for r in ok]))) == ()


def test_a_controller_period_in_milliseconds_is_refused(tmp_path, root):
    """settings.tracking.period_s is checked: 1 (a millisecond written as 1) is refused with one line naming it."""
    import shutil

    from ecomotion.errors import StationError
    from ecomotion.station.check import load_station

    d = tmp_path / "two_dof"
    shutil.copytree(root / "stations" / "two_dof", d)
    f = d / "station.yaml"
    f.write_text(f.read_text().replace("settings:\n", "settings:\n  tracking: {period_s: 1}\n", 1))
    with pytest.raises(StationError, match="settings.tracking.period_s"):
        load_station(d)
