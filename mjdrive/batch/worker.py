"""One row of a batch, as it runs on a worker: ``run_case`` into a private folder, the files returned.

The worker writes nothing the client can see: it runs the row into a temporary folder of its own and
returns the files' bytes (the run files and the row's partition of the batch dataset), which the client
writes atomically into the batch folder. So workers need no write access to the batch folder (only
read access to the files the model and case name, e.g. a table signal's CSV), and the client is the one
writer of the index and the dataset.

The dataset partition is in long form, one row per (channel, sample): ``time_s`` (float64, s),
``channel`` (dictionary-encoded text, ``<family>/<name>/<quantity>_<unit>``) and ``value`` (float64, in
the channel's unit), the channels in recording order and the samples in time order. Every run has the
same three columns whatever its model, so the partitions of different models read as one table.
"""

from __future__ import annotations

import tempfile
import time
import traceback
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from threadpoolctl import threadpool_limits

from ..description.case import LoadCase
from ..description.loader import parse_model
from ..transient.run import run_case

PART_FILE = "part.parquet"
# a row is one core's work: one BLAS / OpenMP thread (a multi-threaded BLAS beside other workers
# oversubscribes the cores: on a busy 2-core machine its threads made the 39 small dense solves of a row's
# run summary take 20.8 s of wall time instead of 0.9 s with one thread), and the same summation order
# whatever the machine's core count
SINGLE_THREADED = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
RUN_FILES = ("timeseries.parquet", "states.parquet", "summary.json", "run.json", "timeseries.csv", "error.txt")


@dataclass(frozen=True)
class RowTask:
    """What a worker needs for one row: the model data with the row's factors applied (a plain dict, as
    the model file's schema), where its relative paths start, the case, its folder and the options."""

    row: str
    model_data: dict = field(repr=False)
    base_dir: str | None
    case: LoadCase
    case_dir: str
    options: dict
    sources: dict  # provenance for run.json: model, model_sha256, case, case_sha256


@dataclass(frozen=True)
class RowOutcome:
    """A finished row: ``status`` completed, unstable or interrupted (``run_case``'s) or error (an
    exception, ``message`` names the row); ``cpu_s``/``wall_s`` of the whole row on the worker
    (building, step choice, integration, summary, file encoding; the CPU time of the thread that ran it,
    so other tasks of a multi-threaded worker do not count); ``files``: path relative to the batch
    folder -> bytes."""

    row: str
    status: str
    message: str
    time_reached_s: float | None
    cpu_s: float
    wall_s: float
    started_utc: datetime
    finished_utc: datetime
    files: dict = field(repr=False)


def long_partition(timeseries: Path) -> bytes:
    """The dataset partition of a run (Parquet bytes) from its ``timeseries.parquet`` (wide: ``time_s``
    and one column per channel, n samples) -> n x n_channels rows of time_s, channel, value."""
    wide = pq.read_table(timeseries)
    names = [c for c in wide.column_names if c != "time_s"]
    t = wide.column("time_s").to_numpy()
    values = np.concatenate([wide.column(c).to_numpy() for c in names]) if names else np.zeros(0)
    codes = np.repeat(np.arange(len(names), dtype=np.int32), len(t))
    table = pa.table({"time_s": np.tile(t, len(names)),
                      "channel": pa.DictionaryArray.from_arrays(pa.array(codes), pa.array(names, pa.string())),
                      "value": values})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd")
    return sink.getvalue().to_pybytes()


def _run(task: RowTask, out: Path):
    dt = parse_model(task.model_data, source=f"row {task.row}: model", base_dir=task.base_dir)
    opts = task.options
    case = task.case if opts.get("level") is None else task.case.model_copy(update={"level": opts["level"]})
    extra = {k: opts[k] for k in ("refresh_every", "unchecked") if opts.get(k) is not None}
    return run_case(dt, case, case_dir=task.case_dir, out_dir=out, time_step=opts.get("time_step"),
                    bandwidth_hz=opts.get("bandwidth_hz"), integrator=opts.get("integrator"), sources=task.sources,
                    **extra)


def run_row(task: RowTask) -> RowOutcome:
    """Run one row; never raises for a bad row (the error is the outcome's status and message)."""
    started, cpu0, wall0 = datetime.now(timezone.utc), time.thread_time(), time.perf_counter()
    files, reached = {}, None
    try:
        # one BLAS / OpenMP thread for the row, on any worker (also one started without the nanny's environment)
        with tempfile.TemporaryDirectory(prefix="mjdrive_row_") as tmp, threadpool_limits(limits=1):
            res = _run(task, Path(tmp))
            for f in sorted(Path(tmp).iterdir()):
                files[f"runs/{task.row}/{f.name}"] = f.read_bytes()
            if res.status == "completed":
                files[f"data/row={task.row}/{PART_FILE}"] = long_partition(Path(tmp) / "timeseries.parquet")
        status, message, reached = res.status, res.message, res.time_reached
    except Exception as exc:  # a bad row is recorded, never fatal for the batch
        text = str(exc) if isinstance(exc, ValueError) else f"{type(exc).__name__}: {exc}"
        status = "error"
        message = text if text.startswith(f"row {task.row}:") else f"row {task.row}: {text}"
        files = {f"runs/{task.row}/error.txt": (message + "\n\n" + traceback.format_exc()).encode()}
    return RowOutcome(task.row, status, message, reached, time.thread_time() - cpu0, time.perf_counter() - wall0,
                      started, datetime.now(timezone.utc), files)
