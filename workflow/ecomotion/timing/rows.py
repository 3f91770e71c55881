"""The rows of a cone program in Clarabel's form, A x + s = b, assembled block by block from COO triplets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CscMatrix:
    """A sparse matrix in compressed-column form, as Clarabel's Python interface reads one: it takes
    ``data``, ``indices`` (the rows), ``indptr``, ``shape`` and ``has_canonical_format`` (rows sorted in
    every column, no duplicates; else it canonicalises) of a scipy.sparse.csc_matrix, and nothing else
    (clarabel's src/python/cscmatrix_py.rs). Built without scipy, whose import was 0.17 s of every
    tuning job's CPU; tests/unit/test_timing_socp.py solves the same programs with scipy's matrices."""

    data: np.ndarray
    indices: np.ndarray
    indptr: np.ndarray
    shape: tuple[int, int]
    has_canonical_format: bool

    @classmethod
    def zeros(cls, m: int, n: int) -> CscMatrix:
        return cls(np.zeros(0), np.zeros(0, np.int64), np.zeros(n + 1, np.int64), (m, n), True)

    @classmethod
    def of_dense(cls, M: np.ndarray) -> CscMatrix:
        """The nonzeros of a dense matrix (m, n), column by column."""
        M = np.asarray(M, float)
        cols, rows = np.nonzero(M.T)  # column-major order: by column, then row
        indptr = np.zeros(M.shape[1] + 1, np.int64)
        np.cumsum(np.bincount(cols, minlength=M.shape[1]), out=indptr[1:])
        return cls(M.T[cols, rows].copy(), rows.astype(np.int64), indptr, M.shape, True)


class Rows:
    """COO triplets and right-hand sides of A x + s = b, appended block by block."""

    def __init__(self):
        self.r, self.c, self.v, self.rhs, self.m = [], [], [], [], 0

    def entries(self, rows, cols, vals, mask=None):
        if mask is not None:
            rows, cols, vals = rows[mask], cols[mask], vals[mask]
        self.r.append(rows.ravel())
        self.c.append(cols.ravel())
        self.v.append(vals.ravel())

    def block(self, rhs) -> int:
        """Reserve len(rhs) rows; returns the index of the first."""
        first = self.m
        self.rhs.append(np.asarray(rhs, float).ravel())
        self.m += self.rhs[-1].size
        return first

    def matrix(self, nx: int) -> tuple[CscMatrix, np.ndarray]:
        """(A in CSC, b); built by hand: scipy's checked COO -> CSC costs more than the assembly."""
        r, c, v = np.concatenate(self.r), np.concatenate(self.c), np.concatenate(self.v)
        order = np.lexsort((r, c))  # by column, then row
        r, c = r[order].astype(np.int64), c[order]
        indptr = np.zeros(nx + 1, np.int64)
        np.cumsum(np.bincount(c, minlength=nx), out=indptr[1:])
        canonical = not np.any((r[1:] == r[:-1]) & (c[1:] == c[:-1]))  # (row, column) pairs are unique
        A = CscMatrix(np.asarray(v[order], float), r, indptr, (self.m, nx), bool(canonical))
        return A, np.concatenate(self.rhs)
