"""The NLP of a transcription as one plain SX graph: the reference for casadi's own derivatives (tests, checks).

:func:`transcribe_sx` builds the same (x, p) -> (f, g) as :func:`ecomotion.ocp.transcription.transcribe`
instance by instance from the same blocks, without the structured derivatives, so that casadi's
automatic differentiation of it checks the hand-assembled gradient, Jacobian and Hessian.
"""

from __future__ import annotations

import casadi as ca

from .layout import offsets, param_offsets, row_offsets
from .problem import OcpProblem
from .transcription import _blocks


def transcribe_sx(pb: OcpProblem, f_id: ca.Function) -> ca.Function:
    """The same NLP (x, p) -> (f, g) as one SX graph, for casadi's own derivatives (tests and checks)."""
    o, po, ro = offsets(pb), param_offsets(pb), row_offsets(pb)
    X = ca.SX.sym("x", o["nx"])
    Pm = ca.SX.sym("p", po["np"])
    P, N = pb.P, pb.N
    ts, tf, hv = X[o["ts"]:o["ts"] + P], X[o["tf"]:o["tf"] + P], X[o["h"]:o["h"] + P]
    g_time = ca.vertcat(tf - ts - N * hv, ts[1:] - tf[:-1]) if P > 1 else tf - ts - N * hv
    f = tf[P - 1] - ts[0]
    parts = {}
    blocks = _blocks(pb, f_id)
    for b in blocks:
        m_z, cnt = b.gidx.shape
        T = ca.DM.triplet(b.zy.tolist(), list(range(m_z)), b.zw.tolist(), b.m_y, m_z)
        Glin = ca.DM.triplet([r for r, _, _ in b.glin], [c for _, c, _ in b.glin], [v for _, _, v in b.glin],
                             b.rows, m_z) if b.glin else ca.DM(b.rows, m_z)
        cols = []
        for c in range(cnt):
            z = X[b.gidx[:, c].tolist()]
            pi = Pm[b.pidx[:, c].tolist()] if b.pidx is not None else ca.SX(0, 1)
            y = ca.mtimes(T, z)
            gnl = b.gnl(y, pi, Pm) if b.gnl is not None else 0
            cols.append(ca.mtimes(Glin, z) + gnl)
            if b.ell is not None:
                f = f + b.ell(y, Pm)
        parts[b.name] = ca.vertcat(*cols)
    g = ca.vertcat(parts["dyn"], g_time, *[parts[b.name] for b in blocks if b.name != "dyn"])
    return ca.Function("nlp_sx", [X, Pm], [f, g], ["x", "p"], ["f", "g"])
