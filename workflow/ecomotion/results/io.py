"""Result files: Parquet tables and text, and the one atomic writer that every result file goes through.

:func:`atomic_output` yields a temporary name in the target folder and renames it into place
when the write succeeded, so a killed job never leaves a half-written file that looks done; the
tables and texts here, the figures (:mod:`ecomotion.report.figures`), the MCAP export
(:mod:`ecomotion.export.cycle`) and the prepared stations (:mod:`ecomotion.station.prepared`) all use it.
(The casadi solver caches of :mod:`ecomotion.ocp` and :mod:`ecomotion.dynamics.symbolic` keep their own.)

The segment jobs read and write with pyarrow alone (no pandas: it would double their start-up), and
build their columns from numpy buffers (:func:`arrow_array`): ``pa.array`` imports pandas to ask whether
its argument is a pandas object. :func:`read_table` and :func:`write_table` give and take pandas
DataFrames for the report jobs.
Column names are snake_case with units (:mod:`ecomotion.results.columns`): ``q1_rad``, ``qd1_rad_s``,
``qdd1_rad_s2``, ``u1_nm``, ``t_s``, ``h_s``, ``clearance_m``.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..dynamics.trajectory import MidpointTrajectory
from .table import Table


@contextmanager
def atomic_output(path: str | Path):
    """Yield a temporary name next to ``path``; on success it is renamed to ``path`` (mode 0644),
    on failure removed, so a killed or failed job never leaves a file that looks done."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp creates 0600
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _write_arrow(table: pa.Table, path: str | Path, meta: dict | None) -> None:
    if meta:
        md = dict(table.schema.metadata or {})
        md[b"ecomotion"] = json.dumps(meta, default=str).encode()
        table = table.replace_schema_metadata(md)
    with atomic_output(path) as tmp:
        pq.write_table(table, tmp)


def write_table(df, path: str | Path, meta: dict | None = None) -> None:
    """A pandas DataFrame as Parquet (its index left out), with ``meta`` as JSON metadata."""
    _write_arrow(pa.Table.from_pandas(df, preserve_index=False), path, meta)


def write_columns(columns: dict, path: str | Path, meta: dict | None = None) -> None:
    """Named columns (arrays or lists of equal length) as Parquet, without pandas."""
    _write_arrow(pa.table({name: arrow_array(v) for name, v in columns.items()}), path, meta)


_ARROW = {"int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(), "str": pa.string()}
_NUMPY = {"int": np.int64, "float": np.float64, "bool": np.bool_}
_DTYPE_KINDS = {"int": "i", "float": "f", "bool": "b"}  # the numpy dtype kinds taken as a column of each kind


def arrow_array(values, kind: str | None = None) -> pa.Array:
    """``values`` as the pyarrow array ``pa.array(values, type)`` makes (``type`` of the column ``kind``:
    int, float, bool, str; None: a numpy array's own), built from numpy buffers without pandas, which
    ``pa.array`` imports (0.3 s of a segment job's CPU) to ask whether ``values`` are pandas objects.
    Numbers and flags without gaps and text are built so (NaN stays NaN, as in ``pa.array``); anything
    else (None among the values, values of another kind, a list without a kind) goes through ``pa.array``."""
    if kind == "str" or (kind is None and len(values) and all(isinstance(v, str) for v in values)):
        if not all(isinstance(v, str) for v in values):
            return pa.array(values, _ARROW.get(kind))
        data = [v.encode() for v in values]
        offsets = np.zeros(len(data) + 1, np.int32)
        np.cumsum([len(b) for b in data], out=offsets[1:])
        return pa.Array.from_buffers(pa.string(), len(data), [None, pa.py_buffer(offsets),
                                                              pa.py_buffer(b"".join(data))])
    if kind is None and not isinstance(values, np.ndarray):
        return pa.array(values)
    a = values if isinstance(values, np.ndarray) else np.asarray(values)
    if a.ndim != 1 or not a.dtype.isnative or a.dtype.kind not in _DTYPE_KINDS.get(kind, "iufb"):
        return pa.array(values, _ARROW.get(kind))
    a = np.ascontiguousarray(a if kind is None else a.astype(_NUMPY[kind], copy=False))
    if a.dtype.kind == "b":
        return pa.Array.from_buffers(pa.bool_(), len(a), [None, pa.py_buffer(np.packbits(a, bitorder="little"))])
    return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a), [None, pa.py_buffer(a)])


def write_rows(table: Table, rows: list[dict], path: str | Path, meta: dict | None = None) -> None:
    """Rows of one of the :mod:`ecomotion.results.columns` tables (each from :meth:`Table.row`) as Parquet."""
    rows = [table.row(**r) for r in rows]
    _write_arrow(pa.table({c.name: arrow_array([r[c.name] for r in rows], c.kind) for c in table.columns}),
                 path, meta)


def _record_kind(v) -> str | None:
    """The column kind that ``pa.array`` infers for one Python value (None: another or none)."""
    t = type(v)
    return "bool" if t in (bool, np.bool_) else "int" if t in (int, np.int64) else \
        "float" if t in (float, np.float64) else "str" if t is str else None


def write_records(records: list[dict], path: str | Path, meta: dict | None = None) -> None:
    """A list of flat dicts (one per row, e.g. dataclasses.asdict of log entries) as Parquet: the table
    ``pa.Table.from_pylist`` makes (the first record's keys; each column's type inferred from its values)."""
    names = list(records[0]) if records else []
    columns = {}
    for name in names:
        values = [r.get(name) for r in records]
        kinds = {_record_kind(v) for v in values}
        kind = kinds.pop() if len(kinds) == 1 else None
        columns[name] = arrow_array(values, kind) if kind is not None else pa.array(values)
    _write_arrow(pa.table(columns), path, meta)


def concat_tables(paths: list[str | Path], path: str | Path, order: tuple[str, ...] = ()) -> None:
    """The rows of several tables of one schema, one after the other, stably sorted by the ``order``
    columns they have, as one table."""
    t = pa.concat_tables([pq.ParquetFile(f).read().replace_schema_metadata(None) for f in paths])
    keys = [(k, "ascending") for k in order if k in t.column_names]
    _write_arrow(t.sort_by(keys) if keys else t, path, None)


def read_table(path: str | Path):
    """A Parquet table as a pandas DataFrame."""
    import pandas as pd

    return pd.read_parquet(path)


def read_columns(path: str | Path) -> dict[str, np.ndarray]:
    """A Parquet table as numpy columns, without pandas: ``pq.read_table`` imports pyarrow.dataset and
    pyarrow's ``to_numpy`` pandas (0.3 s of a segment job), so the numbers are taken from their buffers."""
    t = pq.ParquetFile(path).read()
    return {name: _numpy(t.column(name)) for name in t.column_names}


def _numpy(column: pa.ChunkedArray) -> np.ndarray:
    """One column as numpy, as ``to_numpy`` gives it (nulls of numbers as nan; text as objects)."""
    a = column.combine_chunks()
    kind = "f" if pa.types.is_floating(a.type) else "i" if pa.types.is_signed_integer(a.type) else \
        "u" if pa.types.is_unsigned_integer(a.type) else None
    if kind is not None and a.null_count == 0:
        dtype = np.dtype(f"{kind}{a.type.bit_width // 8}")
        return np.frombuffer(a.buffers()[1], dtype=dtype, count=len(a), offset=a.offset * dtype.itemsize).copy()
    values = a.to_pylist()
    if kind is not None:
        return np.array([np.nan if v is None else v for v in values], float)
    if pa.types.is_boolean(a.type) and a.null_count == 0:
        return np.array(values, bool)
    return np.array(values, dtype=object)


def read_meta(path: str | Path) -> dict:
    md = pq.read_schema(path).metadata or {}
    return json.loads(md.get(b"ecomotion", b"{}"))


def joint_cols(prefix: str, unit: str, n: int) -> list[str]:
    return [f"{prefix}{j + 1}_{unit}" for j in range(n)]


def _joint_count(columns) -> int:
    return sum(1 for c in columns if c.startswith("q") and c.endswith("_rad") and not c.startswith("qd"))


# -- paths ---------------------------------------------------------------------------------
def path_columns(vertices: np.ndarray, clearance: np.ndarray) -> dict[str, np.ndarray]:
    """A planned path (rows: vertices [rad]) with the clearance at each vertex (:data:`columns.PATH`)."""
    n = vertices.shape[1] if len(vertices) else 6
    v = np.asarray(vertices, float).reshape(-1, n)
    cols = {"vertex": np.arange(len(v), dtype=np.int64)}
    cols |= {c: v[:, j] for j, c in enumerate(joint_cols("q", "rad", n))}
    cols["clearance_m"] = np.asarray(clearance, float)
    return cols


def _stack(columns, names: list[str]) -> np.ndarray:
    """Columns side by side as one (rows, len(names)) array in column-major order, the layout pandas'
    ``DataFrame.to_numpy`` gives: the solvers' reductions round by memory order, and results must not
    depend on which reader made the arrays."""
    return np.array([np.asarray(columns[c], float) for c in names]).T


def path_vertices(columns) -> np.ndarray:
    """The vertices of a path table (columns or a DataFrame)."""
    names = [c for c in columns if c.startswith("q") and c.endswith("_rad")]
    return _stack(columns, names) if names else np.zeros((0, 0))


def read_path(path: str | Path) -> np.ndarray | None:
    """The vertices of a plan_path output; None if the planning failed (status not ok)."""
    return path_vertices(read_columns(path)) if read_meta(path).get("status") == "ok" else None


# -- trajectories --------------------------------------------------------------------------
def trajectory_columns(traj: MidpointTrajectory | None) -> dict[str, np.ndarray]:
    """One row per node (:data:`columns.TRAJECTORY`); midpoint columns (qdd, u) belong to the interval
    that starts at the node and are empty on the last row. No columns for a failed one (None)."""
    if traj is None:
        return {}
    n = traj.n_joints
    phase = np.append(traj.phase_of_interval, traj.n_phases - 1 if traj.n_phases else 0).astype(np.int64)
    cols = {"node": np.arange(len(traj.q), dtype=np.int64), "t_s": np.asarray(traj.t, float), "phase": phase,
            "h_s": np.asarray(traj.h[phase], float)}
    pad = np.full((1, n), np.nan)
    for name, unit, arr in (("q", "rad", traj.q), ("qd", "rad_s", traj.qd),
                            ("qdd", "rad_s2", np.vstack([traj.qdd, pad])), ("u", "nm", np.vstack([traj.u, pad]))):
        cols |= {c: np.asarray(arr[:, j], float) for j, c in enumerate(joint_cols(name, unit, n))}
    return cols


def trajectory_from_columns(columns, N: int) -> MidpointTrajectory:
    """The trajectory of a table from :func:`trajectory_columns` (columns or a DataFrame)."""
    n = _joint_count(columns)
    P = (len(columns["t_s"]) - 1) // N
    h_s = np.asarray(columns["h_s"], float)
    h = np.array([h_s[p * N] for p in range(P)])
    get = lambda name, unit: _stack(columns, joint_cols(name, unit, n))  # noqa: E731
    return MidpointTrajectory(h, N, get("q", "rad"), get("qd", "rad_s"), get("qdd", "rad_s2")[:-1],
                              get("u", "nm")[:-1])


def write_trajectory(traj: MidpointTrajectory | None, path: str | Path, status: str, N: int) -> None:
    """A trajectory file: its nodes, with its status and N as metadata (empty for a failed one)."""
    write_columns(trajectory_columns(traj), path, meta={"status": status, "N": N})


def read_trajectory(path: str | Path) -> tuple[MidpointTrajectory | None, dict]:
    """A trajectory file and its metadata; None for a failed one (an empty table, status not ok)."""
    meta = read_meta(path)
    cols = read_columns(path)
    if not cols or "N" not in meta or len(cols.get("t_s", ())) == 0:
        return None, meta
    return trajectory_from_columns(cols, int(meta["N"])), meta


def write_text(text: str, path: str | Path) -> None:
    """Write a text file (HTML, plain text, JSON) atomically, like the tables."""
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def read_weld_moves(path: str | Path) -> dict:
    """(weld, "approach" | "depart") -> trajectory of a station's approach and depart moves (the trajectories
    table of ``approach_moves``; empty for a station without them)."""
    df = read_table(path)
    if not len(df):
        return {}
    N = int(read_meta(path)["N"])
    return {(w, m): trajectory_from_columns(g.reset_index(drop=True), N) for (w, m), g in df.groupby(["weld", "move"])}
