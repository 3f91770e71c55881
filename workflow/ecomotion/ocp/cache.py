"""Solvers of step (iii) on disk: one file per robot dynamics, problem and method, keyed by content.

:func:`cached_solver` returns the :class:`OcpSolver` of a pinocchio model and an
:class:`OcpProblem` from ``cache_dir`` or builds it and saves it there. The key hashes everything that
shapes the solver: the model's dynamics digest, the problem, the method and its
options, casadi's version and the source of every module that builds it, so a
code change never loads a stale solver. The compiled kernels go to the machine's
kernel folder (:func:`.kernels.kernel_folder`), shared by all projects.
"""

from __future__ import annotations

import hashlib
import json
import pathlib

import casadi as ca

from .kernels import kernel_folder
from .problem import OcpProblem
from .solver import OcpSolver

#: the modules whose source shapes a solver
_SOURCES = ("problem.py", "layout.py", "transcription.py", "solver.py", "kernels.py", "cache.py")
#: and those that shape a fatrop solver besides
_FATROP_SOURCES = ("stages.py", "fatrop.py")


def source_digest(method: str = "ipopt") -> str:
    """sha256 of the source of every module that shapes a solver of ``method`` (and of the dynamics)."""
    here = pathlib.Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in _SOURCES + (_FATROP_SOURCES if method == "fatrop" else ()):
        h.update((here / name).read_bytes())
    h.update((here.parent / "dynamics" / "symbolic.py").read_bytes())
    h.update((here.parent / "dynamics" / "friction.py").read_bytes())
    return h.hexdigest()


def solver_key(model_digest: str, problem: OcpProblem, method: str, options: dict | None) -> str:
    blob = {"source": source_digest(method), "casadi": ca.__version__, "model": model_digest,
            "problem": problem.key(), "method": method, "options": options or {}}
    return hashlib.sha256(json.dumps(blob, sort_keys=True, default=str).encode()).hexdigest()


def cached_solver(model, problem: OcpProblem, *, cache_dir: str | pathlib.Path, method: str = "ipopt",
                  options: dict | None = None) -> OcpSolver:
    """The solver of ``problem`` for the dynamics of the pinocchio ``model`` (see the module doc).

    method "fatrop": a :class:`~.fatrop.FatropSolver`, ``options`` its keyword arguments
    (``options``: fatrop's, ``warm_options``, ``ipopt_options``: its fallback's, ``fallback``).
    """
    from ..dynamics.symbolic import cached_inverse_dynamics, model_digest

    cache_dir = pathlib.Path(cache_dir)
    key = solver_key(model_digest(model), problem, method, options)
    path = cache_dir / f"ocp_{key[:32]}.casadi"
    if method == "fatrop":  # imported here: a job on IPOPT (the default) does not build fatrop's stage layout
        from .fatrop import FatropSolver

        cls = FatropSolver
    else:
        cls = OcpSolver
    if path.exists():
        try:
            return cls.load(path, problem)
        except Exception:  # corrupt, truncated or foreign: rebuild below
            pass
    f_id = cached_inverse_dynamics(model, cache_dir)
    kernels = kernel_folder(cache_dir)
    if method == "fatrop":
        opts = dict(options or {})
        unknown = set(opts) - {"options", "warm_options", "ipopt_options", "fallback"}
        if unknown:
            raise ValueError(f"cached_solver: fatrop's options are options, warm_options, ipopt_options and "
                             f"fallback, got {sorted(unknown)}")
        s = FatropSolver(problem, f_id, kernel_cache=kernels, **opts)
    else:
        s = OcpSolver(problem, f_id, method, options, kernel_cache=kernels)
    s.save(path)
    return s
