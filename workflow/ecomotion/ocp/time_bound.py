"""A solver of step (iii) whose every solve bounds the travel time: a cached solver's view.

The travel time of a discrete motion is the last phase's end time t_f,P-1 (the first phase starts at
t_s,0 = 0 and the time rows tie every phase's ends to N h_p), a variable whose upper bound
:class:`~.solver.OcpSolver` leaves at infinity. :class:`TravelTimeBound` shares a built (or cached)
solver's nlpsol, layout and options and sets that bound to ``t_max_s`` in every solve's ``ubx``: the
same subproblems, the same trust-region iteration (:func:`~.trust_region.optimize`), with
t_f,P-1 <= t_max_s added. IPOPT keeps a bound to within its relaxation (1e-8 of the bound) and the
time rows to 1e-9, so the bound set is ``t_max_s`` less :data:`GUARD_S`: the motion's N sum h_p never
exceeds ``t_max_s``. The start of the iteration must already meet the bound (it is clipped into the
bounds, as every initial point is).
"""

from __future__ import annotations

import numpy as np

from .solver import OcpSolver

#: the bound is set this much below t_max_s [s] (far above IPOPT's relaxation, far below a microsecond)
GUARD_S = 1e-7


class TravelTimeBound(OcpSolver):
    """The solves of ``solver`` with the travel time at most ``t_max_s`` [s] (see the module doc)."""

    def __init__(self, solver: OcpSolver, t_max_s: float):  # no OcpSolver.__init__: the nlpsol is shared
        if not (np.isfinite(t_max_s) and t_max_s > GUARD_S):
            raise ValueError(f"TravelTimeBound: t_max_s must be a positive time, got {t_max_s}")
        self.__dict__.update(solver.__dict__)
        self.t_max_s = float(t_max_s)

    def bounds(self, *args, **kwargs) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`OcpSolver.bounds` with the upper bound of t_f,P-1 at ``t_max_s`` less the guard."""
        lbx, ubx = super().bounds(*args, **kwargs)
        i = self._off["tf"] + self.P - 1
        ubx[i] = min(ubx[i], self.t_max_s - GUARD_S)
        return lbx, ubx
