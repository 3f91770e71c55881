"""Result types of one solve of the discrete optimal control problem, and the solver statuses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.trajectory import MidpointTrajectory

#: the only solver statuses that mean "converged to tolerance" (IPOPT's and sqpmethod's);
#: IPOPT's "Solved_To_Acceptable_Level" (constraints only to 1e-6) is not among them.
CONVERGED_STATUSES = ("Solve_Succeeded",)

#: status of a solve that was not attempted because some node's lower position
#: bound (caller's bound intersected with the joint limits) exceeds its upper one.
INCONSISTENT_BOUNDS = "Inconsistent_Bounds"


@dataclass(frozen=True)
class WarmStart:
    """Primal point x and multipliers lam_x (bounds), lam_g (constraints) of one solve."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray

    def __post_init__(self):
        for name in ("x", "lam_x", "lam_g"):
            arr = np.array(getattr(self, name), float).ravel()
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


@dataclass(frozen=True)
class OcpSolution:
    """One solve of :class:`~ecomotion.ocp.solver.OcpSolver`.

    trajectory: the solution as a midpoint trajectory (u being the NLP's torque
        variables), projected onto the variable bounds (IPOPT may exceed them by
        ~1e-8); the initial trajectory when the solve was not attempted.
    objective: the NLP objective at that point (nan when not attempted).
    converged: the solver reported convergence to its tolerances
        (:data:`CONVERGED_STATUSES`).
    status: the solver's return status as it said it (or :data:`INCONSISTENT_BOUNDS`,
        or "Exception: <message>" when casadi raised during the solve).
    iterations: solver iterations.
    solve_time_s: wall time of the solver call [s].
    warm: the primal-dual point (unprojected), to warm-start the next solve.
    max_violation: largest |residual| of the equality constraints and largest
        violation of the inequality rows at the returned point (NLP units).
    multipliers: lam_g of the solve (None when not attempted).
    ipopt_fallback: fatrop did not succeed and IPOPT solved the subproblem
        (:class:`~ecomotion.ocp.fatrop.FatropSolver`).
    """

    trajectory: MidpointTrajectory
    objective: float
    converged: bool
    status: str
    iterations: int
    solve_time_s: float
    warm: WarmStart | None
    max_violation: float
    multipliers: np.ndarray | None = None
    ipopt_fallback: bool = False
