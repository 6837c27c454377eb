"""A long run's memory does not grow with its duration: the samples go to a memory-mapped temporary file
above a size, the tables are written and summarised a block of rows at a time, and the results are the
same as in memory."""

from __future__ import annotations

import importlib

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import MODELS, model_path

import mjdrive.io.files as io_files
import mjdrive.transient.loop as loop_mod
from mjdrive.transient import run

run_mod = importlib.import_module("mjdrive.transient.run")


def _equal_numpy(st, Y, columns) -> None:
    for i in columns:
        y = Y[:, i]
        assert st["min"][i] == np.nanmin(y) and st["max"][i] == np.nanmax(y)
        assert st["mean"][i] == pytest.approx(np.nanmean(y), rel=1e-12)
        assert st["rms"][i] == pytest.approx(np.sqrt(np.nanmean(y * y)), rel=1e-12)
        assert st["argmax_abs"][i] == np.nanargmax(np.abs(y))


def test_channel_statistics_in_blocks_equal_numpy():
    rng = np.random.default_rng(0)
    Y = rng.normal(size=(10_003, 5))
    Y[5:9, 1] = np.nan
    Y[:, 4] = np.nan
    Y[7777, 2] = -50.0
    st = run_mod._channel_statistics(Y, rows=1000)
    _equal_numpy(st, Y, range(4))
    assert st["argmax_abs"][2] == 7777
    assert np.isnan(st["min"][4]) and np.isnan(st["mean"][4]) and st["argmax_abs"][4] == 0
    # blocks without a non-finite value take the unmasked sums: the same numbers, to the bit, as the masked path's
    F = rng.normal(size=(10_003, 5))
    F[7777, 2] = -50.0
    F[9, 0] = np.nan  # the first block masked, the rest not
    st = run_mod._channel_statistics(F, rows=1000)
    _equal_numpy(st, F, range(5))
    masked = run_mod._channel_statistics(np.column_stack([F, np.full(len(F), np.nan)]), rows=1000)  # all masked
    for k in st:
        assert np.array_equal(st[k], masked[k][:5]), k


def test_a_table_written_in_row_groups_reads_back(tmp_path, monkeypatch):
    monkeypatch.setattr(io_files, "ROWS_PER_GROUP", 7)
    t = np.arange(50) * 0.1
    v = np.random.default_rng(1).normal(size=(50, 3))
    p = io_files.write_table(tmp_path / "t.parquet", t, ["a", "b", "c"], v)
    table = pq.read_table(p)
    assert pq.ParquetFile(p).metadata.num_row_groups == 8
    assert np.array_equal(table.column("time_s").to_numpy(), t)
    assert np.array_equal(np.column_stack([table.column(n).to_numpy() for n in "abc"]), v)


def test_a_table_is_written_from_its_buffers_without_pandas(tmp_path):
    """The columns go to Arrow as their buffers (``io.files._float_array``): pa.array of a numpy array imported pandas
    on its first call (0.39 CPU-s of every run's files). A fresh process writes a table, strided and non-finite values
    among its columns, and has not imported pandas; the file reads back the same."""
    import subprocess
    import sys

    pytest.importorskip("pandas")  # installed (weio's): what the check is about
    code = ("import sys, numpy as np; from mjdrive.io.files import write_table\n"
            "v = np.arange(60.0).reshape(20, 3) ** 1.5; v[4, 1] = np.nan; v[7, 2] = -np.inf\n"
            f"write_table({str(tmp_path / 't.parquet')!r}, np.arange(20) * 0.5, ['a', 'b', 'c'], v[:, ::-1])\n"
            "print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False"]
    table = pq.read_table(tmp_path / "t.parquet")
    v = np.arange(60.0).reshape(20, 3) ** 1.5
    v[4, 1], v[7, 2] = np.nan, -np.inf
    got = np.column_stack([table.column(n).to_numpy() for n in "abc"])
    assert np.array_equal(got, v[:, ::-1], equal_nan=True)
    assert np.array_equal(table.column("time_s").to_numpy(), np.arange(20) * 0.5)


def test_a_run_on_memory_mapped_buffers_writes_the_same_files(tmp_path, monkeypatch):
    case = MODELS / "cases" / "seed_grid_fault.yaml"
    model = model_path("seed_appendix_a_two_mass")
    run(model, case, tmp_path / "mem", time_step=1e-4, unchecked=True)
    made = []
    buffer = loop_mod.sample_buffer

    def mapped(shape):
        a = buffer(shape)
        made.append(type(a))
        return a

    monkeypatch.setattr(loop_mod, "IN_MEMORY_BYTES", 0)
    monkeypatch.setattr(loop_mod, "sample_buffer", mapped)
    monkeypatch.setattr(io_files, "ROWS_PER_GROUP", 333)
    run(model, case, tmp_path / "map", time_step=1e-4, unchecked=True)
    assert made and all(issubclass(t, np.memmap) for t in made)
    for name in ("timeseries.parquet", "states.parquet"):
        a, b = pq.read_table(tmp_path / "mem" / name), pq.read_table(tmp_path / "map" / name)
        assert a.column_names == b.column_names
        assert all(np.array_equal(a.column(c).to_numpy(), b.column(c).to_numpy()) for c in a.column_names)
    assert (tmp_path / "mem" / "summary.json").read_text() == (tmp_path / "map" / "summary.json").read_text()
