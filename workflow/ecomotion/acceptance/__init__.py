"""Acceptance: whether a motion may be written as valid, and the time stretch that makes it so.

Every trajectory passes here before a job writes it with a valid status:

* :mod:`.measure` re-evaluates it independently (dense samples every 1 ms, pinocchio's RNEA;
  the midpoint equations and u against the inverse dynamics);
* :mod:`.verdict` judges it (:func:`judge`: limits to a tolerance, positions along the
  continuous motion, the continuous clearance certificate) into a :class:`Verdict`;
* :mod:`.retime` scales it uniformly in time, the project's one time-stretch formula:
  :func:`stretch_to_limits` slows a motion down until the limits hold densely (step iii),
  and step (ii) takes its best time scale per phase from the same formula.
"""

from .measure import dense_limit_ratios
from .retime import required_stretch, stretch_to_limits, time_scale
from .verdict import LIMIT_TOL, OPTIMIZED_LIMIT_TOL, Verdict, judge, position_excess

__all__ = ["judge", "Verdict", "LIMIT_TOL", "OPTIMIZED_LIMIT_TOL", "position_excess", "dense_limit_ratios",
           "stretch_to_limits", "required_stretch", "time_scale"]
