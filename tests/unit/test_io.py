"""Result files: tables written without pandas read back exactly, rows follow their schema, writes are atomic."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.results import columns
from ecomotion.results.io import (atomic_output, concat_tables, path_columns, read_columns, read_meta, read_path,
                                  read_table, read_trajectory, write_columns, write_rows, write_trajectory)


def trajectory(P=2, N=3, n=4, seed=0) -> MidpointTrajectory:
    rng = np.random.default_rng(seed)
    m = P * N
    return MidpointTrajectory(rng.uniform(0.01, 0.1, P), N, rng.normal(size=(m + 1, n)), rng.normal(size=(m + 1, n)),
                              rng.normal(size=(m, n)), rng.normal(size=(m, n)))


def test_a_trajectory_reads_back_bit_for_bit_in_the_layout_pandas_gave(tmp_path):
    tr = trajectory()
    f = tmp_path / "t.parquet"
    write_trajectory(tr, f, "ok", tr.N)
    back, meta = read_trajectory(f)
    assert meta == {"status": "ok", "N": 3}
    for name in ("h", "q", "qd", "qdd", "u"):
        assert np.array_equal(getattr(back, name), getattr(tr, name)), name
    # column-major, as DataFrame.to_numpy made them before: step (iii)'s rounding depends on it
    assert back.q.flags["F_CONTIGUOUS"] and back.u.strides == (8, 8 * len(tr.q))
    df = read_table(f)
    assert list(df.columns) == ["node", "t_s", "phase", "h_s"] + [f"{p}{j}_{u}" for p, u in
                                                                  (("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2"),
                                                                   ("u", "nm")) for j in range(1, 5)]
    assert np.isnan(df["u1_nm"].iloc[-1]) and list(df["phase"]) == [0, 0, 0, 1, 1, 1, 1]


def test_a_failed_trajectory_is_an_empty_table_with_its_status(tmp_path):
    f = tmp_path / "t.parquet"
    write_trajectory(None, f, "failed", 10)
    assert read_trajectory(f) == (None, {"status": "failed", "N": 10})
    assert read_table(f).empty


def test_a_path_reads_back_unless_planning_failed(tmp_path):
    v = np.arange(12.0).reshape(4, 3)
    f = tmp_path / "p.parquet"
    write_columns(path_columns(v, np.full(4, 0.05)), f, meta={"status": "ok"})
    assert np.array_equal(read_path(f), v) and read_path(f).flags["F_CONTIGUOUS"]
    write_columns(path_columns(np.zeros((0, 3)), np.zeros(0)), f, meta={"status": "failed"})
    assert read_path(f) is None and read_meta(f)["status"] == "failed"


def test_rows_follow_their_schema_ok_and_failed_alike(tmp_path):
    ok = columns.PLAN_STATS.row(segment=0, clearance_required_m=0.01, status="ok", reason="", vertices=5,
                                straight=False, planner="RRTConnect", min_clearance_m=0.02, length_rad=1.5,
                                checks=40, planning_time_s=0.3, simplify_time_s=0.1)
    failed = columns.PLAN_STATS.row(segment=1, clearance_required_m=0.01, status="failed", reason="no path")
    with pytest.raises(KeyError, match="no column vertexes"):
        columns.PLAN_STATS.row(vertexes=3)
    files = [tmp_path / "a.parquet", tmp_path / "b.parquet"]
    write_rows(columns.PLAN_STATS, [failed], files[0])
    write_rows(columns.PLAN_STATS, [ok], files[1])
    concat_tables(files, tmp_path / "all.parquet", order=("c_e", "segment"))
    df = read_table(tmp_path / "all.parquet")
    assert list(df.columns) == columns.PLAN_STATS.names and list(df["segment"]) == [0, 1]
    assert df["vertices"].dtype == np.int64 and df["straight"].dtype == bool  # no NaN turned the counts to floats
    assert (df.loc[1, "vertices"], df.loc[1, "checks"], df.loc[1, "planner"]) == (0, 0, "")
    assert np.isnan(df.loc[1, "min_clearance_m"]) and df.loc[0, "length_rad"] == 1.5
    written = pd.DataFrame([ok])  # the same table as pandas writes it
    pd.testing.assert_frame_equal(read_table(files[1]), written.astype({"planner": df["planner"].dtype,
                                                                        "status": df["status"].dtype,
                                                                        "reason": df["reason"].dtype}))
    assert set(read_columns(files[1])) == set(columns.PLAN_STATS.names)


def test_a_failed_write_leaves_nothing_behind(tmp_path):
    f = tmp_path / "sub" / "x.txt"
    with pytest.raises(RuntimeError):
        with atomic_output(f) as tmp:
            open(tmp, "w").write("half")
            raise RuntimeError("killed")
    assert not f.exists() and list((tmp_path / "sub").iterdir()) == []
    with atomic_output(f) as tmp:
        open(tmp, "w").write("whole")
    assert f.read_text() == "whole" and oct(f.stat().st_mode & 0o777) == "0o644"


def test_columns_read_without_pandas_equal_pyarrows_numpy(tmp_path):
    """read_columns takes numbers from the Parquet buffers: the same values and dtypes as pyarrow's
    to_numpy (which imports pandas) for numbers, numbers with nulls, sliced chunks, flags and text."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = pa.table({"f": [0.5, -1.25, 3e-9], "i": pa.array([3, -4, 5], pa.int64()), "u": pa.array([1, 2, 3], pa.uint8()),
                  "n": [1.0, None, 2.0], "k": pa.array([1, None, 7], pa.int32()), "b": [True, False, True],
                  "s": ["ok", "failed", ""]})
    f = tmp_path / "c.parquet"
    pq.write_table(pa.concat_tables([t.slice(0, 1), t.slice(1)]), f, row_group_size=1)
    got = read_columns(f)
    for name in t.column_names:
        want = t.column(name).to_numpy()
        assert got[name].dtype == want.dtype, name
        assert np.array_equal(got[name], want, equal_nan=want.dtype.kind == "f"), name



ARRAYS = [  # (values, kind): what the writers hand to arrow_array, and what pa.array must treat its own way
    (np.array([1.0, np.nan, -0.0, np.inf]), None), (np.arange(5, dtype=np.int32), None), (np.zeros((6, 3))[:, 1], None),
    (np.array([True, False, True] * 5), None), (np.array([], float), None), (np.array(["a", "bé", ""], object), None),
    (np.array([None, "a"], object), None), (np.array([1.5, None], object), None), (np.float32([1.5, 2.0]), None),
    ([1.0, float("nan")], "float"), ([1, 2, -3], "int"), ([True, False] * 9, "bool"), (["ok", "fällt", ""], "str"),
    ([], "float"), ([], "str"), ([None, 1.0], "float"), ([1, 2], "float"), ([np.int32(3)], "int"),
    ([np.bool_(True), False], "bool"), ([None, "a"], "str"), ([1.0, 2.0], None),
]


@pytest.mark.parametrize("values, kind", ARRAYS)
def test_arrays_built_from_buffers_equal_pyarrows_own(values, kind):
    """arrow_array gives what pa.array gives: type, values (NaN as NaN), nulls."""
    import pyarrow as pa

    from ecomotion.results.io import _ARROW, arrow_array

    want = pa.array(values, _ARROW[kind]) if kind else pa.array(values)
    got = arrow_array(values, kind)
    assert got.type == want.type and got.null_count == want.null_count
    assert repr(got.to_pylist()) == repr(want.to_pylist())  # NaN compares by its repr


def test_the_writers_write_the_files_pyarrow_wrote(tmp_path, monkeypatch):
    """Every writer's file is byte for byte the one that pa.table, pa.array and Table.from_pylist made."""
    import dataclasses

    import pyarrow as pa

    import ecomotion.results.io as io
    from ecomotion.ocp.trust_region import IterationLog

    def write_all(d):
        d.mkdir()
        rng = np.random.default_rng(0)
        v = rng.normal(size=(20, 6))
        io.write_columns(path_columns(v, np.abs(v[:, 0])), d / "path.parquet", meta={"params": {"a": 1}, "status": "ok"})
        io.write_rows(columns.OCP_SUMMARY, [columns.OCP_SUMMARY.row(segment=1, c_e=1e-8, status="converged"),
                                            columns.OCP_SUMMARY.row(segment=2, status="fallback", reason="é")],
                      d / "rows.parquet")
        io.write_trajectory(trajectory(), d / "trajectory.parquet", "ok", 3)
        io.write_trajectory(None, d / "failed.parquet", "failed", 3)
        io.write_records([dataclasses.asdict(IterationLog(k, k % 2 == 0, 1.0 - k / 10, np.nan, 0.1, 0.01, 0.02,
                                                          np.int64(3), 2, 0.01, np.float64(0.02), True, "Solved", 12,
                                                          0.3)) for k in range(5)], d / "records.parquet")
        io.write_records([], d / "no_records.parquet")
        io.write_records([{"a": 1, "b": None}, {"a": 2.5, "b": "x"}], d / "mixed.parquet")
        return {f.name: f.read_bytes() for f in d.iterdir()}

    new = write_all(tmp_path / "new")
    monkeypatch.setattr(io, "arrow_array", lambda v, kind=None: pa.array(v, io._ARROW[kind]) if kind else pa.array(v))
    monkeypatch.setattr(io, "write_records", lambda r, path, meta=None: io._write_arrow(pa.Table.from_pylist(r), path,
                                                                                       meta))
    assert new == write_all(tmp_path / "old")
