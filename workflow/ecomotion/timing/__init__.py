"""Step (ii): convex velocity tuning along a piecewise-linear path, split as toppra is.

:mod:`.constraints` (path -> grid arrays, evaluators on a grid), :mod:`.socp`
(the convex solve of one piece, Clarabel), :mod:`.parametrize` (resampling onto
the optimisation grid, the time scale) and :mod:`.tune` (the whole path).
"""

from .socp import ConvexSolveError, PieceSolution
from .tune import TimingResult, TimingSettings, tune_velocity

__all__ = ["tune_velocity", "TimingResult", "TimingSettings", "PieceSolution", "ConvexSolveError"]
