"""Step (iii): the discrete optimal control problem (paper II-E) kept collision free by trust regions (II-F).

Definition (:mod:`.problem`), transcription into a casadi NLP with structured
derivatives (:mod:`.transcription`) whose kernels are compiled once
(:mod:`.kernels`), the solver object (:mod:`.solver`) and its results
(:mod:`.solution`), solvers on disk (:mod:`.cache`), and the trust-region
iteration (:mod:`.trust_region`); the same problem stage by stage (:mod:`.stages`) for fatrop
(:mod:`.fatrop`).
"""

from .cache import cached_solver
from .problem import OcpProblem
from .solution import CONVERGED_STATUSES, INCONSISTENT_BOUNDS, OcpSolution, WarmStart
from .solver import OcpSolver
from .trust_region import OcpSettings, OptimizationResult, optimize

__all__ = ["OcpProblem", "OcpSolver", "OcpSolution", "WarmStart", "cached_solver", "OcpSettings",
           "OptimizationResult", "optimize", "CONVERGED_STATUSES", "INCONSISTENT_BOUNDS"]
