"""The same discrete problem in the stage layout of a structure-exploiting solver (fatrop): one stage per node.

:func:`stage_layout` and :func:`stage_nlp` write the NLP of an :class:`~.problem.OcpProblem` (the one
:mod:`.transcription` writes for IPOPT) as an optimal control problem in stages k = 0..M, stage k < M
being interval k and stage M the last node, so that fatrop's Riccati recursion applies::

    x_k = [q_k, qd_k, h_k, (s_k, hp_k)]         u_k = [qdd_k, w_k, hn_k, (e_k), (d_k)]
    x_{k+1} = [q_k + h qd_k + h^2 qdd_k / 2, qd_k + h qdd_k, hn_k, (tau_k, h_k)]     (the gap rows)

The explicit rule is the midpoint rule (q_{k+1} - q_k = h (qd_k + qd_{k+1}) / 2, qd_{k+1} - qd_k =
h qdd_k). A phase's h is a state carried through its stages (hn_k = h_k inside a phase, free at a
knot, where it becomes the next phase's h). Every row of stage k is the IPOPT row of the same
interval or node written in stage-k variables only (the midpoint state is q_k + h qd_k / 2 +
h^2 qdd_k / 4, qd_k + h qdd_k / 2, the interval's far end q_{k+1}, qd_{k+1} by the rule above), so
the rows are equal wherever the gap rows hold: the dynamics f_ID(q_mid, qd_mid, qdd) / u_max = w
(with the smooth friction), hn = h, the torques at both interval ends, the K linearised clearance
rows of node k (parameters), the electrical slacks' rows, the travel slacks' rows and the
torque-rate rows. The rate rows couple consecutive intervals, so the previous interval's
link-side torque tau_k = c tau_link / u_max [s] (c the ramp time) and h are carried as the states
s and hp: rows +/-(tau_k - s_k) - (hp_k + h_k) / 2 <= 0; at stage 0, s_0 = c g(q_0) / u_max and
hp_0 = 0 are fixed by bounds (the row against the holding torque), at stage M the rows
+/- s_M - hp_M / 2 <= +/- c g(q_M) / u_max. The objective is the IPOPT one stage by stage: h_k (the
duration) plus h_k times the running cost of interval k, plus the slacks' terms; no term couples two
stages, so the Hessian of the Lagrangian is block diagonal by stage (fatrop keeps only those blocks).

The derivatives are structured as the IPOPT transcription's: the gradient, the Jacobian of the rows
and the Hessian of the Lagrangian of one stage are derived in SX once, mapped over the stages and
placed into the global patterns by constant sparse matrices (:func:`stage_nlp`); the variables are
ordered x_0, u_0, x_1, u_1, ..., x_M and the rows gap_0, path_0, gap_1, ..., path_M, the order of
fatrop's manual structure (``N``, ``nx``, ``nu``, ``ng`` of :attr:`StageLayout.structure`).

Parameters are the IPOPT NLP's p, unchanged (:func:`~.layout.param_offsets`). The paper's 1-norm
trust region is not written here (``l1_trust_region``): that problem stays IPOPT's.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..dynamics.friction import COULOMB_SMOOTHING_RAD_S
from .layout import electrical_rows, offsets, param_offsets, row_offsets
from .problem import OcpProblem
from .transcription import _assemble


@dataclass(frozen=True, eq=False)
class StageLayout:
    """Sizes of the stages and where everything sits (see the module docstring), from the problem alone.

    ``ip_x`` and ``ip_row`` relate the vectors to the IPOPT NLP's (:mod:`.layout`): the IPOPT variable
    each stage variable copies (hn_k: the next interval's h) and the IPOPT row each stage row is
    (-1: none, e.g. s, hp, the gap and dynamics rows); ``slots`` marks the
    variables h, hn, s, hp and the rows gap, hn_row (hn = h), rate0 (stage 0's rate rows).
    """

    problem: OcpProblem
    nxs: int  # states per stage
    nus: int  # controls per stage (none at stage M)
    npath: int  # path rows per stage k < M
    nterm: int  # rows of stage M
    nw: int  # variables in all
    ng: int  # rows in all
    ip_x: np.ndarray
    ip_row: np.ndarray
    slots: dict
    structure: dict  # fatrop's manual structure: N, nx, nu, ng


def stage_layout(pb: OcpProblem) -> StageLayout:
    """The stage layout of ``pb`` (see the module docstring)."""
    if pb.l1_trust_region:
        raise ValueError("stage layout: the 1-norm trust region (trust_region 'paper') has none; use IPOPT")
    if not pb.end_torque_curvature:
        raise ValueError("stage layout: end_torque_curvature=False (a Hessian approximation) has none")
    n, M, K = pb.n, pb.M, pb.collision_slots
    rate, el, tv = pb.ramp_time is not None, pb.electrical, pb.travel_cost
    nxs = 2 * n + 1 + (n + 1 if rate else 0)
    nus = 2 * n + 1 + (n if el else 0) + (n if tv else 0)
    npath = n + 1 + (2 * n if pb.end_torques else 0) + K + (electrical_rows(pb) * n if el else 0) \
        + (2 * n if tv else 0) + (2 * n if rate else 0)
    nterm = K + (2 * n if rate else 0)
    nw = M * (nxs + nus) + nxs
    ng = M * (nxs + npath) + nterm
    ip_x, ip_row, slots = _maps(pb, nxs, nus, npath, nterm, nw, ng)
    structure = {"N": M, "nx": [nxs] * (M + 1), "nu": [nus] * M + [0], "ng": [npath] * M + [nterm]}
    return StageLayout(pb, nxs, nus, npath, nterm, nw, ng, ip_x, ip_row, slots, structure)


def link_function(pb: OcpProblem) -> ca.Function:
    """(qdd, w, qd_0, qd_1) -> c tau_link / u_max [s] of one interval (the rate rows' torque)."""
    n = pb.n
    c, arm = ca.DM(pb.ramp_time), ca.DM(pb.armature if pb.armature is not None else np.zeros(n))
    qa, wa, v0, v1 = (ca.SX.sym(s_, n) for s_ in ("qdd", "w", "qd0", "qd1"))
    tl = ca.DM(pb.u_max) * wa - arm * qa
    if pb.friction is not None:
        tl = tl - pb.friction.smooth_torque(0.5 * (v0 + v1))
    return ca.Function("link", [qa, wa, v0, v1], [c * tl / ca.DM(pb.u_max)])


def stage_functions(pb: OcpProblem, f_id: ca.Function) -> tuple[ca.Function, ca.Function]:
    """The SX functions stage (z_k = [x_k; u_k], p_global, p_k) -> (F, path, cost) and terminal (x_M, p_M) -> path."""
    lay = stage_layout(pb)
    n, K = pb.n, pb.collision_slots
    po = param_offsets(pb)
    rate, el, tv = pb.ramp_time is not None, pb.electrical, pb.travel_cost
    x, u = ca.SX.sym("x", lay.nxs), ca.SX.sym("u", lay.nus)
    pg, pk = ca.SX.sym("pg", po["A"]), ca.SX.sym("pk", K * n)
    q, qd, h = x[:n], x[n:2 * n], x[2 * n]
    a, w, hn = u[:n], u[n:2 * n], u[2 * n]
    inv_u, u_max = ca.DM(1.0 / pb.u_max), ca.DM(pb.u_max)
    fr = pb.friction
    qm, vm = q + 0.5 * h * qd + 0.25 * h ** 2 * a, qd + 0.5 * h * a  # the interval's midpoint state
    q1, qd1 = q + h * qd + 0.5 * h ** 2 * a, qd + h * a  # its far end
    tau = f_id(qm, vm, a) if fr is None else f_id(qm, vm, a) + fr.smooth_torque(vm)
    path = [tau * inv_u - w, hn - h]
    gap = [q1, qd1, hn]
    if pb.end_torques:
        def end(qe, qde, qd_far):
            t = f_id(qe, qde, a)
            if fr is not None:
                t = t + ca.DM(fr.viscous) * qde + ca.DM(fr.coulomb) * ca.tanh((0.75 * qde + 0.25 * qd_far)
                                                                           / COULOMB_SMOOTHING_RAD_S)
            return t * inv_u

        path += [end(q, qd, qd1), end(q1, qd1, qd)]

    def collision(qn, pkn):
        return ca.mtimes(ca.reshape(pkn, n, K).T, qn) if K else ca.SX(0, 1)

    path.append(collision(q, pk))
    R = ca.reshape(pg[po["R"]:po["R"] + n * n], n, n)
    uu = u_max * w
    L = ca.dot(uu, ca.mtimes(R, uu))
    if pb.state_cost:
        xm = ca.vertcat(qm, vm)
        L = L + ca.dot(xm, ca.mtimes(ca.reshape(pg[po["Q"]:po["Q"] + 4 * n * n], 2 * n, 2 * n), xm))
    if pb.acceleration_cost:
        L = L + ca.dot(pg[po["Wa"]:po["Wa"] + n], a * a)
    cost = h + h * L
    o = 2 * n + 1
    if el:
        ev = u[o:o + n]
        o += n
        p_max = ca.DM(pb.u_max * pb.qd_max)
        Pw = (uu * vm + ca.DM(pb.copper) * uu * uu) / p_max
        etas = [1.0] + ([pb.recovery] if electrical_rows(pb) == 2 else [])
        path += [ev - eta * Pw for eta in etas]
        cost = cost + pg[po["cel"]] * h * ca.dot(p_max, ev)
    if tv:
        d = u[o:o + n]
        dq = q1 - q
        path += [d - dq, d + dq]
        cost = cost + ca.dot(pg[po["Wt"]:po["Wt"] + n], d)
    term = [collision(x[:n], pk)]
    if rate:
        s, hp = x[2 * n + 1:3 * n + 1], x[3 * n + 1]
        t = link_function(pb)(a, w, qd, qd1)
        gap += [t, h]
        half = 0.5 * (hp + h)
        path += [t - s - half, s - t - half]
        term += [s - 0.5 * hp, -s - 0.5 * hp]
    z = ca.vertcat(x, u)
    stage = ca.Function("stage", [z, pg, pk], [ca.vertcat(*gap), ca.vertcat(*path), cost],
                        ["z", "pg", "pk"], ["F", "path", "cost"], {"cse": True})
    terminal = ca.Function("terminal", [x, pk], [ca.vertcat(*term)], ["x", "pk"], ["path"], {"cse": True})
    if stage.size1_out(1) != lay.npath or terminal.size1_out(0) != lay.nterm:
        raise AssertionError("stage layout: row counts disagree with the stage functions")
    return stage, terminal


@dataclass(frozen=True, eq=False)
class StageNlp:
    """The stage NLP (w, p) -> (f, g) and its derivative Functions, for nlpsol('fatrop')."""

    layout: StageLayout
    nlp: ca.Function
    grad_f: ca.Function
    jac_g: ca.Function
    hess_lag: ca.Function

    def derivatives(self) -> dict:
        """The derivatives for nlpsol's option ``cache``: fatrop's interface takes no derivative options, but
        looks for its functions (nlp_grad_f: x, p -> grad f; nlp_jac_g: -> g, jac g; nlp_hess_l: x, p,
        lam_f, lam_g -> the Lagrangian's gradient and whole symmetric Hessian) in the cache before it
        derives them itself."""
        return {"nlp_grad_f": self.grad_f, "nlp_jac_g": self.jac_g, "nlp_hess_l": self.hess_lag}


def _nz(e):
    return ca.sparsity_cast(e, ca.Sparsity.dense(e.nnz(), 1))


def stage_nlp(pb: OcpProblem, f_id: ca.Function, compile_fn=None) -> StageNlp:
    """The stage NLP of ``pb`` with structured derivatives (module docstring); compile_fn as
    :func:`~.transcription.transcribe`'s (applied to the per-stage kernels)."""
    compile_fn = compile_fn or (lambda F: F)
    lay = stage_layout(pb)
    stage, terminal = stage_functions(pb, f_id)
    M, K, n = pb.M, pb.collision_slots, pb.n
    nxs, nus, npath, nterm, nw, ng = lay.nxs, lay.nus, lay.npath, lay.nterm, lay.nw, lay.ng
    nz, nr = nxs + nus, nxs + npath
    po = param_offsets(pb)
    npar, n_obj = po["np"], po["A"]

    # per-stage kernels in SX: rows [-F; path] (the gap's x_{k+1} is added outside), cost, derivatives
    z, pg, pk = ca.SX.sym("z", nz), ca.SX.sym("pg", n_obj), ca.SX.sym("pk", K * n)
    Fk, Gk, Ck = stage(z, pg, pk)
    rows = ca.vertcat(-Fk, Gk)
    Jk = ca.jacobian(rows, z)
    lam, sigma = ca.SX.sym("lam", nr), ca.SX.sym("sigma")
    Lk = sigma * Ck + ca.dot(lam, rows)
    Hk, gLk = ca.hessian(Lk, z)
    k_g = compile_fn(ca.Function("stage_g", [z, pg, pk], [rows, Ck], {"cse": True}))
    k_j = compile_fn(ca.Function("stage_j", [z, pg, pk], [rows, _nz(Jk), Ck, ca.densify(ca.gradient(Ck, z))],
                                 {"cse": True}))
    k_h = compile_fn(ca.Function("stage_h", [z, pg, pk, sigma, lam], [ca.densify(gLk), _nz(Hk)], {"cse": True}))
    xM, lamM = ca.SX.sym("xM", nxs), ca.SX.sym("lamM", nterm)
    TM = terminal(xM, pk)
    JM = ca.jacobian(TM, xM)
    HM, gLM = ca.hessian(ca.dot(lamM, TM), xM)
    t_j = ca.Function("term_j", [xM, pk], [TM, _nz(JM)])
    t_h = ca.Function("term_h", [xM, pk, lamM], [ca.densify(gLM), _nz(HM)])

    # the MX graph over the stages
    W, Pm = ca.MX.sym("w", nw), ca.MX.sym("p", npar)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    Z = ca.reshape(W[:M * nz], nz, M)
    XM = W[M * nz:]
    Xnext = ca.horzcat(Z[:nxs, 1:], XM) if M > 1 else XM
    PG = ca.repmat(Pm[:n_obj], 1, M)
    A = ca.reshape(Pm[po["A"]:po["A"] + (M + 1) * K * n], K * n, M + 1)
    shift = ca.vertcat(Xnext, ca.MX(npath, M))  # x_{k+1} in the gap rows

    def g_of(R, TMv):
        return ca.vertcat(ca.vec(R + shift), TMv)

    R, C = k_g.map(M)(Z, PG, A[:, :M])
    f = ca.sum2(C)
    nlp = ca.Function("nlp", [W, Pm], [f, g_of(R, terminal(XM, A[:, M]))], ["x", "p"], ["f", "g"])

    R, JNZ, _, GR = k_j.map(M)(Z, PG, A[:, :M])
    TMv, JMNZ = t_j(XM, A[:, M])
    g = g_of(R, TMv)
    grad = ca.vertcat(ca.vec(GR), ca.MX.zeros(nxs))
    grad_f = ca.Function("nlp_grad_f", [W, Pm], [grad], ["x", "p"], ["grad_f_x"])

    I = np.arange(M)
    jr, jc = (np.array(v) for v in Jk.sparsity().get_triplet())
    mr, mc = (np.array(v) for v in JM.sparsity().get_triplet())
    r_all = np.concatenate([(jr[:, None] + nr * I[None, :]).ravel(order="F"), M * nr + mr])
    c_all = np.concatenate([(jc[:, None] + nz * I[None, :]).ravel(order="F"), M * nz + mc])
    eye = [(k * nr + i, (k + 1) * nz + i, 1.0) for k in range(M) for i in range(nxs)]
    src = np.arange(len(r_all))
    sp, S, c0 = _assemble((ng, nw), r_all, c_all, src, np.ones(len(r_all)), len(r_all), eye)
    jac = ca.sparsity_cast(ca.mtimes(S, ca.vertcat(ca.vec(JNZ), JMNZ)) + c0, sp)
    jac_g = ca.Function("nlp_jac_g", [W, Pm], [g, jac], ["x", "p"], ["g", "jac_g_x"])

    LAM = ca.reshape(lam_g[:M * nr], nr, M)
    GL, HNZ = k_h.map(M)(Z, PG, A[:, :M], ca.repmat(lam_f, 1, M), LAM)
    gLMv, HMNZ = t_h(XM, A[:, M], lam_g[M * nr:])
    lam_gap = ca.vertcat(LAM[:nxs, :], ca.MX(nus, M))  # d/dx_{k+1} of lam^T (x_{k+1} - F_k)
    gradL = ca.vertcat(ca.vec(GL), gLMv) + ca.vertcat(ca.MX.zeros(nz), ca.vec(lam_gap)[:(M - 1) * nz + nxs])
    hr, hc = (np.array(v) for v in Hk.sparsity().get_triplet())
    tr_, tc = (np.array(v) for v in HM.sparsity().get_triplet())
    r_all = np.concatenate([(hr[:, None] + nz * I[None, :]).ravel(order="F"), M * nz + tr_])
    c_all = np.concatenate([(hc[:, None] + nz * I[None, :]).ravel(order="F"), M * nz + tc])
    src = np.arange(len(r_all))
    sp, S, c0 = _assemble((nw, nw), r_all, c_all, src, np.ones(len(r_all)), len(r_all))
    hess = ca.sparsity_cast(ca.mtimes(S, ca.vertcat(ca.vec(HNZ), HMNZ)) + c0, sp)
    hess_lag = ca.Function("nlp_hess_l", [W, Pm, lam_f, lam_g], [gradL, hess],
                           ["x", "p", "lam_f", "lam_g"], ["grad_gamma_x", "hess_gamma_x_x"])
    return StageNlp(lay, nlp, grad_f, jac_g, hess_lag)


def _maps(pb: OcpProblem, nxs: int, nus: int, npath: int, nterm: int, nw: int, ng: int):
    """Which IPOPT variable and row each stage variable and row is (-1: none), and the special slots."""
    n, P, N, M, K = pb.n, pb.P, pb.N, pb.M, pb.collision_slots
    o, ro = offsets(pb), row_offsets(pb)
    rate = pb.ramp_time is not None
    ip_x = np.full(nw, -1, np.int64)
    mask = {k: np.zeros(nw, bool) for k in ("h", "hn", "s", "hp")}
    r = np.arange(n)
    for k in range(M + 1):
        b = k * (nxs + nus)
        ip_x[b + r] = o["q"] + n * k + r
        ip_x[b + n + r] = o["qd"] + n * k + r
        ip_x[b + 2 * n] = o["h"] + min(k // N, P - 1)
        mask["h"][b + 2 * n] = True
        if rate:
            mask["s"][b + 2 * n + 1:b + 3 * n + 1] = True
            mask["hp"][b + 3 * n + 1] = True
        if k == M:
            break
        c = b + nxs
        ip_x[c + r] = o["qdd"] + n * k + r
        ip_x[c + n + r] = o["w"] + n * k + r
        ip_x[c + 2 * n] = o["h"] + min((k + 1) // N, P - 1)  # hn_k: the h of interval k + 1
        mask["hn"][c + 2 * n] = True
        e0 = c + 2 * n + 1
        if pb.electrical:
            ip_x[e0 + r] = o["e"] + n * k + r
            e0 += n
        if pb.travel_cost:
            ip_x[e0 + r] = o["d"] + n * k + r
    ip_row = np.full(ng, -1, np.int64)
    rows = {k: np.zeros(ng, bool) for k in ("gap", "hn_row", "rate0")}
    ne = electrical_rows(pb) * n
    for k in range(M + 1):
        b = k * (nxs + npath)
        if k == M:
            ip_row[b + np.arange(K)] = ro["col"] + K * M + np.arange(K)
            if rate:
                ip_row[b + K + np.arange(2 * n)] = ro["rate"] + 2 * n * (M - 1) + 2 * n + np.arange(2 * n)
            break
        rows["gap"][b:b + nxs] = True
        c = b + nxs + n  # past the gap and the dynamics rows
        rows["hn_row"][c] = True
        c += 1
        if pb.end_torques:
            ip_row[c + np.arange(2 * n)] = ro["ends"] + 2 * n * k + np.arange(2 * n)
            c += 2 * n
        ip_row[c + np.arange(K)] = ro["col"] + K * k + np.arange(K)
        c += K
        if pb.electrical:
            ip_row[c + np.arange(ne)] = ro["el"] + ne * k + np.arange(ne)
            c += ne
        if pb.travel_cost:
            ip_row[c + np.arange(2 * n)] = ro["tv"] + 2 * n * k + np.arange(2 * n)
            c += 2 * n
        if rate:
            if k == 0:
                rows["rate0"][c:c + 2 * n] = True
            else:
                ip_row[c + np.arange(2 * n)] = ro["rate"] + 2 * n * (k - 1) + np.arange(2 * n)
            c += 2 * n
        if c != b + nxs + npath:
            raise AssertionError("stage layout: the row map disagrees with the row count")
    return ip_x, ip_row, mask | rows
