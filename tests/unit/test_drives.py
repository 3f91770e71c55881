"""The drive model (issue 12): rotor inertia and friction in the dynamics, the electrical objective.

* the casadi RNEA with armature and friction equals pinocchio's RNEA plus the friction model (1e-9);
* the station's drive settings put k_g^2 J_m into pinocchio's armature and the friction into one model,
  and refuse what they cannot use with one line;
* step (ii) with the drive model and the electrical objective is the global optimum of its discretised
  problem (a dense brute-force search on a one-piece path), its torques are the inverse dynamics;
* the time-scaling formulas hold with friction (viscous ~ 1 / lambda, Coulomb constant);
* step (iii)'s electrical block: at a solution the slacks are max(P, eta P) and the NLP's objective is
  T + c_el E_el of :func:`ecomotion.dynamics.energy.electrical_energy`.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
import yaml

from ecomotion.acceptance.measure import dense_limit_ratios
from ecomotion.acceptance.retime import limit_scale, stretch_to_limits, time_scale
from ecomotion.dynamics.energy import Motors, electrical_energy
from ecomotion.dynamics.friction import (COULOMB_SMOOTHING_RAD_S, Friction, exact_torques, inside_velocity, rnea,
                                         rnea_rows)
from ecomotion.dynamics.objective import Objective, evaluate
from ecomotion.dynamics.symbolic import inverse_dynamics
from ecomotion.dynamics.torque_rate import gravity_rows
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.errors import StationError
from ecomotion.ocp import OcpProblem, OcpSolver
from ecomotion.station.check import load_station
from ecomotion.timing import TimingSettings, tune_velocity
from ecomotion.timing.constraints import piece_grid
from ecomotion.timing.socp import solve_piece
from test_dynamics import random_chain, states

TOL = 1e-9
DRIVES = {"drives": {"rotor_inertia": True, "friction": True}}


def drive_friction(n: int, seed: int = 0) -> Friction:
    rng = np.random.default_rng(seed)
    return Friction(rng.uniform(0.5, 50.0, n), rng.uniform(1.0, 80.0, n))


def irb6640_with_drives(root):
    st = load_station(root / "stations" / "tiny", DRIVES)
    return st.robot.model, st.robot.friction


@pytest.fixture(params=["random_chain", "irb6640"])
def model_friction(request, root):
    if request.param == "random_chain":
        m = random_chain()  # armature random already
        return m, drive_friction(m.nv)
    return irb6640_with_drives(root)


def assert_close(actual, expected, tol=TOL):
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape
    err = np.max(np.abs(actual - expected))
    assert err <= tol * max(1.0, np.max(np.abs(expected))), err


# -- the same dynamics everywhere ---------------------------------------------------------------
def test_casadi_rnea_with_armature_and_friction_equals_pinocchio_plus_the_friction_model(model_friction):
    model, fr = model_friction
    assert np.any(model.armature > 0)
    f, data = inverse_dynamics(model, fr), model.createData()
    for q, v, a in states(model, 50, seed=4):
        want = pin.rnea(model, data, q, v, a) + fr.viscous * v + fr.coulomb * np.tanh(v / COULOMB_SMOOTHING_RAD_S)
        assert_close(np.array(f(q, v, a)).ravel(), want)
        # and the exact model away from zero velocity (|v| >> eps): within 1e-4 F_c of the sign
        if np.all(np.abs(v) > 5 * COULOMB_SMOOTHING_RAD_S):
            assert np.max(np.abs(np.array(f(q, v, a)).ravel() - rnea(model, data, q, v, a, fr)) / fr.coulomb) < 1e-4


def test_casadi_friction_derivatives_equal_pinocchio_plus_the_model(model_friction):
    model, fr = model_friction
    f, data = inverse_dynamics(model, fr), model.createData()
    q, qd, qdd = (ca.SX.sym(s, model.nv) for s in ("q", "qd", "qdd"))
    tau = f(q, qd, qdd)
    jac = ca.Function("d", [q, qd, qdd], [ca.jacobian(tau, qd), ca.jacobian(tau, qdd)])
    for x in states(model, 20, seed=5):
        dv, dM = (np.array(J) for J in jac(*x))
        pin.computeRNEADerivatives(model, data, *x)
        th = np.tanh(x[1] / COULOMB_SMOOTHING_RAD_S)
        fric = np.diag(fr.viscous + fr.coulomb / COULOMB_SMOOTHING_RAD_S * (1.0 - th**2))
        assert_close(dv, data.dtau_dv + fric)
        assert_close(dM, np.triu(data.M) + np.triu(data.M, 1).T)  # the armature is on the diagonal of M


def test_numpy_inverse_dynamics_adds_the_friction_in_one_place(model_friction):
    model, fr = model_friction
    data = model.createData()
    X = list(states(model, 10, seed=6))
    q, v, a = (np.array(c) for c in zip(*X))
    v[0, 0] = 0.0  # at rest: no Coulomb term unless a direction is given
    rows = rnea_rows(model, data, q, v, a, fr)
    for i in range(len(q)):
        want = pin.rnea(model, data, q[i], v[i], a[i]) + fr.viscous * v[i] + fr.coulomb * np.sign(v[i])
        assert_close(rows[i], want)
        assert_close(rnea(model, data, q[i], v[i], a[i], fr), want)
    d = np.ones_like(v)
    with_dir = rnea_rows(model, data, q, v, a, fr, d)
    assert with_dir[0, 0] - rows[0, 0] == pytest.approx(fr.coulomb[0])


def test_at_rest_the_coulomb_term_acts_as_in_the_motion_next_to_it():
    """Starting from rest the joint pays the breakaway torque; coming to rest it is helped by friction."""
    qd = np.array([[0.0, 0.0], [0.0, 0.0], [0.3, -0.2]])
    a = np.array([[2.0, -1.0], [-2.0, 1.0], [1.0, 1.0]])
    tau = np.array([0.0, 0.5, 0.25])  # start of an interval, end of one, inside one
    h = np.array([0.5, 0.5, 0.5])
    np.testing.assert_array_equal(np.sign(inside_velocity(qd, a, tau, h)), [[1, -1], [1, -1], [1, -1]])


# -- station settings ---------------------------------------------------------------------------
def test_drive_settings_set_armature_and_friction(root):
    defaults = yaml.safe_load((root / "workflow/ecomotion/robot/robots/irb6640/motors.yaml").read_text())
    off = load_station(root / "stations" / "tiny", {"drives": {"rotor_inertia": False, "friction": False}})
    assert off.robot.friction is None and not np.any(off.robot.model.armature)
    assert off.settings.drives == {"rotor_inertia": False, "friction": False}
    st = load_station(root / "stations" / "tiny", DRIVES)
    # the default (auto) is the drive model for a robot with motor data, as settings.drives true
    default = load_station(root / "stations" / "tiny")
    assert default.settings.drives == {"rotor_inertia": True, "friction": True}
    np.testing.assert_array_equal(default.robot.model.armature, st.robot.model.armature)
    assert default.robot.dynamics.startswith("drive model (rotor inertia, friction)")
    kg = np.array(defaults["gear_ratio"], float)
    np.testing.assert_allclose(st.robot.model.armature, kg**2 * np.array(defaults["rotor_inertia_kgm2"]))
    np.testing.assert_array_equal(st.robot.friction.viscous, defaults["viscous_friction_nms_rad"])
    np.testing.assert_array_equal(st.robot.friction.coulomb, defaults["coulomb_friction_nm"])
    # the mass matrix of pinocchio grows by exactly the reflected rotor inertia
    q = st.home
    M_on = pin.crba(st.robot.model, st.robot.model.createData(), q)
    M_off = pin.crba(off.robot.model, off.robot.model.createData(), q)
    np.testing.assert_allclose(np.diag(M_on) - np.diag(M_off), kg**2 * np.array(defaults["rotor_inertia_kgm2"]),
                               rtol=1e-12)
    only_inertia = load_station(root / "stations" / "tiny", {"drives": {"rotor_inertia": True, "friction": False}})
    assert only_inertia.robot.friction is None and np.any(only_inertia.robot.model.armature)
    # a reduced model keeps the drives of its moving joints
    two = load_station(root / "stations" / "two_dof", DRIVES)
    np.testing.assert_allclose(two.robot.model.armature, (kg**2 * np.array(defaults["rotor_inertia_kgm2"]))[1:3])
    np.testing.assert_array_equal(two.robot.friction.coulomb, defaults["coulomb_friction_nm"][1:3])
    # a scenario can switch the braking recovery of the robot's drives
    rec = load_station(root / "stations" / "tiny", {"drives": {"braking_recovery": True}})
    assert rec.robot.motors.braking_recovery and not off.robot.motors.braking_recovery


def _station_with(tmp_path, root, motors=None, settings=None, robot=None):
    raw = yaml.safe_load((root / "stations/tiny/station.yaml").read_text())
    if motors is not None:
        raw["robot"]["motors"] = motors
    if robot is not None:
        raw["robot"] = robot
    raw.setdefault("settings", {}).update(settings or {})
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(raw))
    return f


def test_drive_settings_refuse_what_they_cannot_use(tmp_path, root):
    urdf = root / "workflow/ecomotion/robot/robots/irb6640/irb6640.urdf"
    f = _station_with(tmp_path, root, robot={"urdf": str(urdf)}, settings=DRIVES)
    with pytest.raises(StationError, match=r"settings\.drives\.rotor_inertia: is on, but the robot has no motor data"):
        load_station(f)
    f = _station_with(tmp_path, root, robot={"urdf": str(urdf)}, settings={"objective": "electrical"})
    with pytest.raises(StationError, match=r"settings\.objective: electrical needs the robot's motor data"):
        load_station(f)
    f = _station_with(tmp_path, root, robot={"urdf": str(urdf), "motors": {
        "gear_ratio": [100] * 6, "torque_constant_nm_a": [1] * 6, "resistance_ohm": [1] * 6,
        "viscous_friction_nms_rad": [1] * 6}}, settings={"drives": {"friction": True}})
    with pytest.raises(StationError, match=r"settings\.drives\.friction: is on, but robot\.motors gives no coulomb_friction_nm"):
        load_station(f)
    f = _station_with(tmp_path, root, motors={"rotor_inertia_kgm2": [1e-3] * 5})
    with pytest.raises(StationError, match=r"robot\.motors\.rotor_inertia_kgm2: has 5 values, the robot has 6"):
        load_station(f)
    f = _station_with(tmp_path, root, motors={"coulomb_friction_nm": [10, 10, 10, 10, 10, -1]})
    with pytest.raises(StationError, match=r"coulomb_friction_nm"):
        load_station(f)


def test_zero_drive_parameters_change_nothing(tmp_path, root):
    """Switched on with zero rotor inertia and zero friction, the drive model gives today's motion exactly."""
    f = _station_with(tmp_path, root, motors={"rotor_inertia_kgm2": [0] * 6, "viscous_friction_nms_rad": [0] * 6,
                                              "coulomb_friction_nm": [0] * 6})
    base = load_station(f)
    zero = load_station(f, DRIVES)
    assert not np.any(zero.robot.model.armature)
    path = np.array([base.home, base.welds[0]])
    for c_e in (0.0, 1e-8):
        a = tune_velocity(base.robot.model, path, base.robot.qd_max, base.robot.u_max, base.objective(c_e),
                          TimingSettings(N=20), friction=base.robot.friction).trajectory
        b = tune_velocity(zero.robot.model, path, zero.robot.qd_max, zero.robot.u_max, zero.objective(c_e),
                          TimingSettings(N=20), friction=zero.robot.friction).trajectory
        for k in ("h", "q", "qd", "qdd", "u"):
            np.testing.assert_array_equal(getattr(a, k), getattr(b, k))


# -- step (ii): the global optimum by brute force -----------------------------------------------
K_BF = 3  # a one-piece path on 3 s-intervals: 2 free values b_1, b_2, searched densely
U_FRACTION = 0.4  # torque bounds at 40 % of the limits, so that they bind


@pytest.fixture(scope="module")
def two_joint_drives(two_dof_station):
    st = load_station(two_dof_station.file, DRIVES | {"objective": "electrical"})
    qa = np.array([-0.3, 0.2])
    return st, qa, qa + np.array([0.25, -0.3])


def brute_force(grid, model, fr, motors, u_max, objective, n=401, depth=6):
    """min over (b_1, b_2) of J, feasible with the exact torques (pinocchio RNEA at every evaluation point plus
    F_v d sqrt(b) + F_c sign(d)), searched on an n x n grid, then on finer grids around the best point."""
    data = model.createData()
    d, ds, K = grid.d, grid.ds, grid.K
    s = grid.s
    pts = np.stack([0.5 * (s[:-1] + s[1:]), s[:-1], s[1:]])
    z = np.zeros_like(d)
    co = {k: np.zeros((3, K, d.size)) for k in "gmc"}
    for f in range(3):
        for k in range(K):
            q = grid.q_a + pts[f, k] * d
            g = pin.rnea(model, data, q, z, z)
            co["g"][f, k], co["m"][f, k], co["c"][f, k] = g, pin.rnea(model, data, q, z, d) - g, \
                pin.rnea(model, data, q, d, z) - g

    def J(B):
        a = (B[:, 1:] - B[:, :-1]) / (2 * ds)
        bp = np.stack([0.5 * (B[:, :-1] + B[:, 1:]), B[:, :-1], B[:, 1:]], axis=1)
        tau = (co["m"][None] * a[:, None, :, None] + co["c"][None] * bp[..., None] + co["g"][None]
               + fr.viscous * d * np.sqrt(bp)[..., None] + fr.coulomb * np.sign(d))
        feas = np.all(np.abs(tau) <= U_FRACTION * u_max * (1 + 1e-9), axis=(1, 2, 3))
        with np.errstate(divide="ignore", invalid="ignore"):
            dt = 2 * ds / (np.sqrt(B[:, :-1]) + np.sqrt(B[:, 1:]))
            u = tau[:, 0]
            out = dt.sum(axis=1) + objective.c_e * np.sum(dt * np.sum(u * u, axis=2), axis=1)
            if objective.electrical:
                e = u * d * ds[None, :, None] + motors.copper_coefficient() * u**2 * dt[..., None]
                out = out + objective.c_el * np.sum(np.maximum(e, motors.recovered_fraction() * e), axis=(1, 2))
        return np.where(feas & np.isfinite(out), out, np.inf)

    lo, hi = np.zeros(2), np.full(2, grid.b_max)
    for _ in range(depth):
        B1, B2 = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n), indexing="ij")
        B = np.stack([np.zeros(B1.size), B1.ravel(), B2.ravel(), np.zeros(B1.size)], axis=1)
        Jb = J(B)
        i = int(np.argmin(Jb))
        w = 3 * (hi - lo) / (n - 1)
        lo, hi = np.maximum(B[i, 1:3] - w, 0.0), np.minimum(B[i, 1:3] + w, grid.b_max)
    return float(Jb[i]), B[i], J


@pytest.mark.parametrize("objective_kw", [
    dict(c_e=1e-8),  # the paper's objective with the drive model
    dict(c_el=1e-4), dict(c_el=1e-3), dict(c_el=1e-2, interior=True),  # braking power lost
    dict(c_el=1e-3, recovery=0.5), dict(c_el=1e-3, recovery=1.0),
])
def test_velocity_tuning_with_the_drive_model_is_the_global_optimum(two_joint_drives, objective_kw):
    st, qa, qb = two_joint_drives
    r = st.robot
    kw = dict(objective_kw)
    recovery = kw.pop("recovery", None)
    interior = kw.pop("interior", False)  # energy dominates: no torque bound binds
    motors = r.motors if recovery is None else dataclasses.replace(r.motors, braking_recovery=True,
                                                                   recovery_efficiency=recovery)
    objective = Objective(c_e=kw.get("c_e", 0.0), c_el=kw.get("c_el", 0.0), motors=motors)
    grid = piece_grid(r.model, qa, qb, K_BF, r.qd_max, friction=r.friction)
    assert grid.rows.speed is not None and np.any(r.model.armature)
    bound = np.full((K_BF, 2), U_FRACTION)
    sol = solve_piece(grid, r.u_max, objective, bounds=(-bound, bound))
    J_bf, b_bf, J = brute_force(grid, r.model, r.friction, motors, r.u_max, objective)
    J_socp = float(J(sol.b[None])[0])  # the brute force's own evaluation of the cone program's profile
    assert np.isfinite(J_socp), "the cone program's profile violates the exact torque limits"
    assert J_socp == pytest.approx(sol.objective, rel=1e-12)  # the same J as the solver reports
    assert J_socp <= J_bf * (1 + 1e-7), (J_socp, J_bf, sol.b, b_bf)  # nothing on the dense grid is better
    assert J_bf <= J_socp * (1 + 1e-6), (J_socp, J_bf, sol.b, b_bf)  # and the search finds it
    np.testing.assert_allclose(sol.b[1:3], b_bf[1:3], rtol=2e-3)
    ratio = np.max(np.abs(grid.rows.torques(sol.b)) / (U_FRACTION * r.u_max))
    assert ratio < 0.9 if interior else ratio > 0.8  # the torque bounds shape the optimum (or do not)


@pytest.mark.parametrize("b0_scale", [0.05, 0.5, 4.0])
def test_every_tangent_solve_meets_the_exact_torque_limits(two_joint_drives, monkeypatch, b0_scale):
    """The viscous rows are conservative at any tangent point, not only at the converged one: a single solve
    from a poor tangent point already keeps the exact torques (sqrt(b) viscous term) within their bounds."""
    import ecomotion.timing.socp as socp
    from ecomotion.timing.constraints import grid_feasible

    st, qa, qb = two_joint_drives
    r = st.robot
    grid = piece_grid(r.model, qa, qb, 20, r.qd_max, friction=r.friction)
    bound = np.full((20, 2), U_FRACTION)
    converged = solve_piece(grid, r.u_max, Objective(c_el=1e-4, motors=r.motors), bounds=(-bound, bound))
    assert converged.solves > 1
    monkeypatch.setattr(socp, "SCP_MAX_ITERATIONS", 1)
    b0 = np.full(21, b0_scale * converged.b.max())
    once = solve_piece(grid, r.u_max, Objective(c_el=1e-4, motors=r.motors), bounds=(-bound, bound), b0=b0)
    assert once.solves == 1
    assert grid_feasible(grid, once.b, U_FRACTION * r.u_max, tol=1e-7)
    assert once.objective >= converged.objective * (1 - 1e-7)  # conservative: never better than the optimum
    assert converged.status == "optimal" and once.status == "acceptable"  # the cap is not called the optimum


def test_the_tangent_iteration_keeps_its_best_profile_and_stops_when_it_no_longer_descends(two_dof_default,
                                                                                          monkeypatch):
    """The rate rows' tangent iteration on a time-optimal piece: the profile returned is the best of all solves
    (the objective of the exact torques), the iteration ends at the first solve that does not lower it by more
    than SCP_TOL, and every solve's profile meets the exact torque limits."""
    import ecomotion.timing.socp as socp
    from ecomotion.timing.constraints import grid_cost, grid_feasible

    st = two_dof_default
    r = st.robot
    qa, qb = st.home, st.welds[0]
    grid = piece_grid(r.model, qa, qb, 40, r.qd_max, friction=r.friction)
    holds = gravity_rows(r.model, np.vstack([qa, qb]))
    term = socp.RateTerm(r.torque_rate.limits, holds[0], holds[1], np.asarray(r.model.armature, float).copy())
    seen = []

    def recorded(g, b, objective):
        out = grid_cost(g, b, objective)
        seen.append((out[1], b.copy()))
        return out

    monkeypatch.setattr(socp, "grid_cost", recorded)
    sol = socp.solve_piece(grid, r.u_max, Objective(c_e=0.0), rate=term)
    Js = np.array([J for J, _ in seen])
    assert len(seen) == sol.solves - 1 >= 2  # the first solve is without the rate rows (the first tangents)
    assert sol.objective == Js.min()
    np.testing.assert_array_equal(sol.b, seen[int(np.argmin(Js))][1])
    assert np.all(Js[1:-1] < np.minimum.accumulate(Js)[:-2] * (1 - socp.SCP_TOL))  # every solve but the last descends
    assert sol.solves < socp.SCP_MAX_ITERATIONS and sol.status == "optimal"
    assert all(grid_feasible(grid, b, r.u_max, tol=1e-7) for _, b in seen)


def test_braking_clip_is_active_in_the_brute_force_case(two_joint_drives):
    """The electrical cases above brake: some joint's energy on some interval is negative, so the clip matters."""
    st, qa, qb = two_joint_drives
    r = st.robot
    grid = piece_grid(r.model, qa, qb, K_BF, r.qd_max, friction=r.friction)
    bound = np.full((K_BF, 2), U_FRACTION)
    lost = solve_piece(grid, r.u_max, Objective(c_el=1e-3, motors=r.motors), bounds=(-bound, bound))
    full = dataclasses.replace(r.motors, braking_recovery=True, recovery_efficiency=1.0)
    back = solve_piece(grid, r.u_max, Objective(c_el=1e-3, motors=full), bounds=(-bound, bound))
    from ecomotion.timing.constraints import grid_electrical_energy

    assert np.min(grid_electrical_energy(grid, back.b, full)) < 0
    assert back.objective < lost.objective


def test_velocity_tuned_torques_are_the_inverse_dynamics_with_the_drives(root):
    """The tuned motion's u is RNEA (armature) + friction at the midpoints; dense limits hold with the same model."""
    st = load_station(root / "stations" / "tiny", DRIVES | {"objective": "electrical"})
    r = st.robot
    path = np.array([st.home, st.welds[0], st.welds[1]])
    for w in (0.0, 1e-3):
        res = tune_velocity(r.model, path, r.qd_max, r.u_max, st.objective(w), TimingSettings(N=20),
                            friction=r.friction)
        tr = res.trajectory
        d = dense_limit_ratios(r.model, tr, r.qd_max, r.u_max, friction=r.friction)
        assert d["u_rnea_rel"] < 1e-9 and d["torque_ratio"] <= 1.0 + 1e-6 and d["velocity_ratio"] <= 1.0 + 1e-6
        assert res.evaluation.objective == pytest.approx(res.convex_objective, rel=2e-3)
        # without the friction model the same motion's torques differ by the friction
        bare = dense_limit_ratios(r.model, tr, r.qd_max, r.u_max)
        assert bare["u_rnea_abs"] > 0.5 * r.friction.coulomb.min()


def test_a_larger_electrical_weight_is_slower_and_spends_less(root):
    st = load_station(root / "stations" / "tiny", DRIVES | {"objective": "electrical"})
    r = st.robot
    path = np.array([st.home, st.welds[0]])
    out = []
    for w in (0.0, 1e-4, 1e-3):
        tr = tune_velocity(r.model, path, r.qd_max, r.u_max, st.objective(w), TimingSettings(N=20),
                           friction=r.friction).trajectory
        out.append((tr.duration, electrical_energy(r.motors, tr).electrical_energy_j))
    T, E = np.array(out).T
    assert np.all(np.diff(T) > 0) and np.all(np.diff(E) < 0), out


# -- retiming with friction ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def tuned_with_drives(root):
    st = load_station(root / "stations" / "tiny", DRIVES)
    r = st.robot
    tr = tune_velocity(r.model, np.array([st.home, st.welds[0]]), r.qd_max, r.u_max, Objective(),
                       TimingSettings(N=20), friction=r.friction).trajectory
    return r, tr


def test_time_scale_is_exact_with_friction(tuned_with_drives):
    """u(lambda) = G + V / lambda + E / lambda^2 equals the inverse dynamics of the slowed motion."""
    r, tr = tuned_with_drives
    for lam in (0.8, 1.3, 2.0):
        s = time_scale(r.model, tr, lam, r.friction)
        qm, vm = s.midpoint_state()
        np.testing.assert_allclose(s.u, rnea_rows(r.model, r.model.createData(), qm, vm, s.qdd, r.friction),
                                   rtol=1e-10, atol=1e-9 * r.u_max.max())


def test_stretch_to_limits_is_tight_with_friction(tuned_with_drives):
    r, tr = tuned_with_drives
    fast = time_scale(r.model, tr, 0.9, r.friction)  # 10 % too fast: beyond the limits
    assert dense_limit_ratios(r.model, fast, r.qd_max, r.u_max, friction=r.friction)["torque_ratio"] > 1.01
    out, lam = stretch_to_limits(r.model, fast, r.qd_max, r.u_max, friction=r.friction)
    d = dense_limit_ratios(r.model, out, r.qd_max, r.u_max, friction=r.friction)
    assert 1.0 < lam < 1.2
    assert 0.999 < max(d["torque_ratio"], d["velocity_ratio"]) <= 1.0 + 1e-6
    assert limit_scale(r.model, out, r.qd_max, r.u_max, friction=r.friction) == pytest.approx(1.0, abs=1e-6)


# -- step (iii): the electrical block -----------------------------------------------------------
def test_ocp_electrical_objective_is_T_plus_c_el_E(two_joint_drives):
    st, qa, qb = two_joint_drives
    r = st.robot
    N = 12
    for motors in (r.motors, dataclasses.replace(r.motors, braking_recovery=True, recovery_efficiency=0.5)):
        obj = Objective(c_el=1e-3, motors=motors)
        init = tune_velocity(r.model, np.array([qa, qb]), r.qd_max, r.u_max, obj, TimingSettings(N=N),
                             friction=r.friction).trajectory
        pb = OcpProblem(2, 1, N, r.q_lower, r.q_upper, r.qd_max, r.u_max, end_torques=True, friction=r.friction,
                        electrical=True, copper=motors.copper_coefficient(), recovery=motors.recovered_fraction())
        solver = OcpSolver(pb, inverse_dynamics(r.model))
        m = len(init.q)
        lb, ub = np.tile(r.q_lower, (m, 1)), np.tile(r.q_upper, (m, 1))
        lb[0] = ub[0] = init.q[0]
        lb[-1] = ub[-1] = init.q[-1]
        assert solver.evaluate_constraints(solver.initial_point(init), solver.parameters(obj))[0] == pytest.approx(
            evaluate(init, obj).objective, rel=1e-12)  # the slacks start at max(P, eta P)
        sol = solver.solve(init, lb, ub, obj)
        assert sol.converged, sol.status
        tr = sol.trajectory
        assert sol.objective == pytest.approx(evaluate(tr, obj).objective, rel=1e-7)
        assert sol.objective == pytest.approx(tr.duration + obj.c_el * electrical_energy(motors, tr).electrical_energy_j,
                                              rel=1e-7)
        assert sol.objective < evaluate(init, obj).objective  # better than the velocity-tuned start
        # the NLP's torques are f_ID (rotor inertia as armature) plus the smooth friction at the midpoints
        qm, vm = tr.midpoint_state()
        nlp_model = rnea_rows(r.model, r.model.createData(), qm, vm, tr.qdd) + r.friction.smooth_torque(vm)
        np.testing.assert_allclose(tr.u, nlp_model, rtol=0, atol=1e-6 * r.u_max.max())
        exact = exact_torques(r.model, tr, r.friction)
        d = dense_limit_ratios(r.model, exact, r.qd_max, r.u_max, friction=r.friction)
        assert d["u_rnea_rel"] < 1e-12 and d["torque_ratio"] < 1.01


def test_ocp_rows_are_the_inverse_dynamics_with_friction(two_joint_drives):
    """The NLP's dynamics and end-torque rows at a random point, against pinocchio plus the friction model
    (smooth: at the midpoint velocity; at the interval ends a quarter interval inside)."""
    from ecomotion.ocp.transcription import offsets, row_offsets

    st, _, _ = two_joint_drives
    r, fr, n, M = st.robot, st.robot.friction, 2, 4
    pb = OcpProblem(n, 1, M, r.q_lower, r.q_upper, r.qd_max, r.u_max, end_torques=True, friction=fr,
                    electrical=True, copper=r.motors.copper_coefficient())
    solver = OcpSolver(pb, inverse_dynamics(r.model))
    rng = np.random.default_rng(3)
    x = rng.normal(size=solver.nx) * 0.5
    x[offsets(pb)["qd"]:offsets(pb)["qdd"]] *= 0.05  # velocities near zero too, where tanh is not the sign
    _, g = solver.evaluate_constraints(x, solver.parameters(Objective(c_el=1e-3, motors=r.motors)))
    o, ro = offsets(pb), row_offsets(pb)
    q = x[o["q"]:o["qd"]].reshape(M + 1, n)
    qd = x[o["qd"]:o["qdd"]].reshape(M + 1, n)
    a = x[o["qdd"]:o["w"]].reshape(M, n)
    w = x[o["w"]:o["ts"]].reshape(M, n)
    data = r.model.createData()
    for i in range(M):
        qm, vm = 0.5 * (q[i] + q[i + 1]), 0.5 * (qd[i] + qd[i + 1])
        want = (pin.rnea(r.model, data, qm, vm, a[i]) + fr.smooth_torque(vm)) / r.u_max - w[i]
        np.testing.assert_allclose(g[3 * n * i + 2 * n:3 * n * (i + 1)], want, atol=1e-12)
        for e, (node, far) in enumerate(((i, i + 1), (i + 1, i))):
            v_dir = 0.75 * qd[node] + 0.25 * qd[far]
            tau = pin.rnea(r.model, data, q[node], qd[node], a[i]) + fr.viscous * qd[node] \
                + fr.coulomb * np.tanh(v_dir / COULOMB_SMOOTHING_RAD_S)
            row = ro["ends"] + n * (2 * i + e)
            np.testing.assert_allclose(g[row:row + n], tau / r.u_max, atol=1e-12)


def test_electrical_objective_needs_its_problem(two_joint_drives):
    st, qa, qb = two_joint_drives
    r = st.robot
    pb = OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max)
    with pytest.raises(ValueError, match="electrical=False"):
        OcpSolver(pb, inverse_dynamics(r.model)).parameters(Objective(c_el=1e-3, motors=r.motors))
    with pytest.raises(ValueError, match="copper"):
        OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max, electrical=True)
    with pytest.raises(ValueError, match="motor model"):
        Objective(c_el=1e-3)


def test_problem_key_sees_the_drive_model(two_joint_drives):
    st, _, _ = two_joint_drives
    r = st.robot
    base = OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max)
    zero = OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max, friction=Friction([0, 0], [0, 0]))
    fric = OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max, friction=r.friction)
    assert base.key() == zero.key() and base.key() != fric.key()
    el = OcpProblem(2, 1, 5, r.q_lower, r.q_upper, r.qd_max, r.u_max, electrical=True,
                    copper=r.motors.copper_coefficient())
    assert el.key() != base.key()


def test_motors_keep_the_drive_parameters(root):
    m = Motors([10, 20], [1, 2], [0.1, 0.2], rotor_inertia_kgm2=[1e-3, 2e-3], viscous_friction_nms_rad=[1, 2],
               coulomb_friction_nm=[3, 4])
    np.testing.assert_allclose(m.armature(), [0.1, 0.8])
    assert Motors(**m.as_dict()).as_dict() == m.as_dict()
    assert list(m.select([1]).coulomb_friction_nm) == [4.0]
    np.testing.assert_allclose(m.copper_coefficient(), [3 * 0.1 / 100, 3 * 0.2 / 1600])
    assert m.recovered_fraction() == 0.0
    assert dataclasses.replace(m, braking_recovery=True, recovery_efficiency=0.7).recovered_fraction() == 0.7
    with pytest.raises(ValueError):
        Motors([10], [1], [0.1], coulomb_friction_nm=[-1])


def test_exact_torques_replace_only_with_friction(tuned_with_drives):
    r, tr = tuned_with_drives
    assert exact_torques(r.model, tr, None) is tr
    bumped = MidpointTrajectory(tr.h, tr.N, tr.q, tr.qd, tr.qdd, tr.u + 1.0)
    np.testing.assert_allclose(exact_torques(r.model, bumped, r.friction).u, tr.u, atol=1e-9 * r.u_max.max())


def test_a_built_in_robots_motor_data_comes_from_the_store_as_yaml_reads_it(tmp_path):
    """The IRB 6640's motor data file is read by PyYAML once and kept in the store (robot/drives.py): a second
    process gets the same values without loading yaml, and a changed file is read again."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    import ecomotion.robot as robot_pkg

    src = Path(robot_pkg.__file__).parent / "robots" / "irb6640" / "motors.yaml"
    f = tmp_path / "motors.yaml"
    f.write_text(src.read_text())
    probe = ("import json, sys\nfrom ecomotion.robot.drives import _motor_file\n"
             f"spec = _motor_file({str(f)!r})\nprint(json.dumps([spec, 'yaml' in sys.modules]))")

    def read():
        r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           env={**os.environ, "ECOMOTION_CACHE_DIR": str(tmp_path / "store")})
        assert r.returncode == 0, r.stderr[-2000:]
        return json.loads(r.stdout.splitlines()[-1])

    first, second = read(), read()
    assert first == [yaml.safe_load(src.read_text()), True] and second == [first[0], False]
    f.write_text(src.read_text().replace("gear_ratio:", "gear_ratio: [1, 2, 3, 4, 5, 6]\nold_gear_ratio:", 1))
    third = read()
    assert third[1] and third[0]["gear_ratio"] == [1, 2, 3, 4, 5, 6]
