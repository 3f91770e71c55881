"""The result of one piece's cone program (step ii): its solution and the statuses it can end with.

``optimal`` (Clarabel "Solved") and ``acceptable`` ("AlmostSolved", or a tangent iteration that still
descended at its cap: :data:`~.socp.SCP_MAX_ITERATIONS`) are converged; anything else
raises :class:`ConvexSolveError` with the solver's status in snake case (:func:`status_name`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from .constraints import PieceGrid

STATUS = {"Solved": "optimal", "AlmostSolved": "acceptable", "PrimalInfeasible": "infeasible",
          "AlmostPrimalInfeasible": "almost_infeasible", "DualInfeasible": "unbounded"}
CONVERGED = ("optimal", "acceptable")


class ConvexSolveError(SolverError):
    """The cone program of a piece was not solved; ``status`` is the solver's (snake case)."""

    def __init__(self, status: str, message: str):
        self.status = status
        super().__init__(message)


@dataclass(frozen=True)
class PieceSolution:
    """Convex solution on one piece.

    b: (K+1,) sdot^2 at grid.s [1/s^2]; duration_s, objective (J [s]) and
    energy_nm2s (sum dt tau^T tau) of b on the grid; status (see the module
    docstring) and Clarabel's own ``solver_status``; iterations; bounds: (lo, hi),
    each (K, n), the torque bounds used as fractions of u_max; solve_time_s:
    assembly and solve [s].
    """

    grid: PieceGrid
    b: np.ndarray
    duration_s: float
    objective: float
    energy_nm2s: float
    status: str
    solver_status: str
    iterations: int
    bounds: tuple
    solve_time_s: float
    solves: int = 1  # cone programs solved (more than one: the tangent iteration of viscous friction)


def status_name(raw: str) -> str:
    """Our status for a Clarabel status ("Solved" -> "optimal", "MaxIterations" -> "max_iterations")."""
    return STATUS.get(raw, re.sub(r"(?<!^)(?=[A-Z])", "_", raw).lower())
