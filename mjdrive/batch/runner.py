"""Running a batch: rows planned and reconciled with the folder's index, run on Dask, recorded one by one.

Executors (both Dask's distributed scheduler, so one code path and one environment per run):

- ``"local"`` (default): a ``LocalCluster`` on this machine, ``workers`` processes (default: all cores)
  of one thread each, on the loopback interface, without a dashboard;
- an address (``"tcp://host:8786"``): an existing Dask cluster (``dask.distributed.Client(address)``);
- a ``dask.distributed.Client``: used as it is and left open.

Determinism: a row is a pure function of (model data with its factors, case, options) -> files; it runs
alone in a single-threaded worker process with one BLAS thread (``local_cluster`` spawns its workers with
OMP_NUM_THREADS, MKL_NUM_THREADS and OPENBLAS_NUM_THREADS = 1, as Dask's nanny does by default, and
``worker.run_row`` limits BLAS to one thread with threadpoolctl when installed), so linear algebra does
not change its summation order with the thread count; the step choice is a fixed rule; nothing is random; the files are encoded by fixed
pyarrow settings; the index lists the rows in batch order whatever order they finish in. So a rerun on
the same machine and software gives bit-identical time series, states, summaries and partitions (run.json
and the index also hold wall/CPU times and timestamps, which differ). Across machines MuJoCo and
OpenBLAS may pick other instruction sets; the hash does not cover the CPU.

Resume: a row whose index record has the same ``row_sha256``, a finished status (completed or unstable)
and its files in place is skipped; every other row runs (a row that raised is retried).
"""

from __future__ import annotations

import json
import os
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pandas as pd

from .plan import PlannedRow, plan
from .spec import Batch, BatchError, expand, load_batch
from .store import (FINISHED, check_out_dir, part_path, read_index, read_index_frame, remove_partition,
                    row_files_complete, write_index, write_outcome)
from .worker import SINGLE_THREADED, RowOutcome, run_row

Progress = Callable[[int, int, "dict | None"], None]


@dataclass(frozen=True)
class BatchResult:
    """After ``run_batch``: the index (this batch's rows in order, then rows of earlier versions of the
    batch file, ``in_batch`` False), the rows run by this call, those skipped as already finished, and
    (row, message) of every row of the batch that did not complete."""

    out_dir: Path
    index: pd.DataFrame
    ran: tuple[str, ...]
    skipped: tuple[str, ...]
    failed: tuple[tuple[str, str], ...]

    @property
    def data_dir(self) -> Path:
        """The dataset: ``pandas.read_parquet(result.data_dir)``."""
        return self.out_dir / "data"


def _record(p: PlannedRow) -> dict:
    r = p.row
    return {"row": r.id, "run": r.run, "model": r.model_given, "case": r.case_given,
            "parameters": json.dumps(dict(r.factors)), "wind_speed_m_s": r.wind_speed_m_s,
            "wind_weight": r.wind_weight, "options": json.dumps(r.options, sort_keys=True), **p.hashes,
            "mjdrive_version": p.versions["mjdrive"], "mujoco_version": p.versions["mujoco"],
            "row_sha256": p.row_sha256, "status": "pending", "message": "", "time_reached_s": None,
            "cpu_s": None, "wall_s": None, "started_utc": None, "finished_utc": None, "path": None,
            "data_path": None, "in_batch": True}


def reconcile(planned: list[PlannedRow], old: list[dict], out: Path):
    """(records in index order, rows to run, ids skipped): finished rows with the same hash are kept;
    rows to run lose their old partition (a file of ours) so the dataset only holds finished rows."""
    previous = {r["row"]: r for r in old}
    records, todo, skipped = [], [], []
    for p in planned:
        prev = previous.pop(p.row.id, None)
        if (prev is not None and prev["row_sha256"] == p.row_sha256 and prev["status"] in FINISHED
                and row_files_complete(out, prev)):
            records.append({**prev, "in_batch": True})
            skipped.append(p.row.id)
            continue
        remove_partition(out, p.row.id)
        rec = _record(p)
        if p.error is not None:
            rec.update(status="error", message=p.error)
        else:
            todo.append(p)
        records.append(rec)
    records += [{**r, "in_batch": False} for r in previous.values()]
    return records, todo, skipped


# Dask's periodic work that a batch of CPU-bound rows does not use: the statistical profiler (a stack sample
# of the task thread every 10 ms, for the dashboard, which is off), the event-loop tick monitor (20 ms), the
# system monitor (500 ms) and the memory monitor (100 ms). Measured on this project's 2-core machine with a
# 6 s task on one worker: the worker's CPU outside the task 0.363 s -> 0.035 s, the client and scheduler's
# 0.467 s -> 0.063 s (benchmarks.batch prints both for a real batch).
QUIET_DASK = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
              "distributed.admin.system-monitor.interval": "2s", "distributed.worker.memory.monitor-interval": "1s"}


def local_cluster(n_workers: int):
    """A Dask ``LocalCluster`` of ``n_workers`` single-threaded processes, listening on the loopback
    interface only, without the dashboard (the scheduler's small HTTP server on a free loopback port),
    without Dask's profiler and with its monitors at 1-2 s (``QUIET_DASK``).
    The workers start with one BLAS / OpenMP thread (`worker.SINGLE_THREADED` in the environment they are
    spawned with, whatever the Dask configuration's ``distributed.nanny.pre-spawn-environ`` says; a
    Nanny's ``env`` would come too late, after NumPy has loaded its BLAS)."""
    import dask
    from distributed import LocalCluster

    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **SINGLE_THREADED}
    with dask.config.set({**QUIET_DASK, "distributed.nanny.pre-spawn-environ": environ}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})


@contextmanager
def _client(executor, workers: int | None):
    from distributed import Client

    if isinstance(executor, Client):
        if workers is not None:
            raise BatchError("workers: applies to the local executor only (the cluster has its own)")
        yield executor
        return
    if executor == "local":
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n < 1:
            raise BatchError(f"workers: {n} is not a number of worker processes (give 1 or more)")
        with local_cluster(n) as cluster, Client(cluster) as client:
            yield client
        return
    if not isinstance(executor, str):
        raise BatchError(f"executor: {executor!r} is not 'local', a Dask address or a dask.distributed.Client")
    if workers is not None:
        raise BatchError("workers: applies to the local executor only (the cluster has its own)")
    try:
        client = Client(executor, timeout="15s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"--dask: cannot connect to the Dask scheduler at '{executor}': {exc}") from None
    try:
        yield client
    finally:
        client.close()


def _failed_outcome(p: PlannedRow, exc: BaseException) -> RowOutcome:
    from datetime import datetime, timezone

    now = datetime.now(timezone.utc)
    return RowOutcome(p.row.id, "error", f"row {p.row.id}: the worker failed ({type(exc).__name__}: {exc})",
                      None, float("nan"), float("nan"), now, now, {})


def _execute(client, todo: list[PlannedRow], on_outcome) -> None:
    """Run the rows on the client, at most two per worker thread in flight (bounded memory; an
    interruption cancels the rest); ``on_outcome(planned, outcome)`` in completion order."""
    from distributed import as_completed

    window = max(2, 2 * sum(client.nthreads().values()))
    queue, in_flight, done = iter(todo), {}, as_completed()

    def submit_next() -> None:
        p = next(queue, None)
        if p is not None:
            f = client.submit(run_row, p.task(), key=f"mjdrive-row-{p.row.id}-{uuid.uuid4().hex[:8]}", pure=False)
            in_flight[f.key] = (p, f)
            done.add(f)

    for _ in range(window):
        submit_next()
    try:
        for f in done:
            p, _ = in_flight.pop(f.key)
            try:
                outcome = f.result()
            except Exception as exc:  # a worker that died or could not unpickle the task
                outcome = _failed_outcome(p, exc)
            f.release()
            on_outcome(p, outcome)
            submit_next()
    finally:
        if in_flight:  # stopped early: the rows in flight stay pending in the index
            client.cancel([f for _, f in in_flight.values()])


def run_batch(batch: Batch | str | Path, out_dir: str | Path, *, executor="local", workers: int | None = None,
              progress: Progress | None = None) -> BatchResult:
    """Run every row of a batch that is not finished yet into ``out_dir`` (layout: ``mjdrive.batch.store``).

    ``batch``: a batch file or a loaded :class:`~mjdrive.batch.spec.Batch`; ``executor``: ``"local"``, a
    Dask scheduler address or a ``dask.distributed.Client``; ``workers``: local worker processes (default:
    all cores); ``progress(done, total, record)``: called once before the first row (record None, done =
    the rows that need no run: finished before, or inputs unusable) and after every row this call runs
    (its index record). A row that fails is
    recorded (status, message) and listed in ``failed``; an exception raised by ``progress`` (or Ctrl-C)
    stops the batch, keeping every row finished so far. BatchError: the batch file or the folder.
    """
    batch = batch if isinstance(batch, Batch) else load_batch(batch)
    out = Path(out_dir)
    check_out_dir(out)
    planned = plan(expand(batch))
    records, todo, skipped = reconcile(planned, read_index(out), out)
    write_index(out, records)
    position = {r["row"]: k for k, r in enumerate(records)}
    total, count, ran = len(planned), [len(planned) - len(todo)], []
    if progress is not None:
        progress(count[0], total, None)

    def on_outcome(p: PlannedRow, o: RowOutcome) -> None:
        write_outcome(out, o)
        rec = records[position[p.row.id]]
        rec.update(status=o.status, message=o.message, time_reached_s=o.time_reached_s, cpu_s=o.cpu_s,
                   wall_s=o.wall_s, started_utc=o.started_utc, finished_utc=o.finished_utc,
                   path=f"runs/{p.row.id}" if o.files else None,
                   data_path=part_path(p.row.id) if o.status == "completed" else None)
        write_index(out, records)
        ran.append(p.row.id)
        count[0] += 1
        if progress is not None:
            progress(count[0], total, dict(rec))

    if todo:
        with _client(executor, workers) as client:
            _execute(client, todo, on_outcome)
    failed = tuple((r["row"], r["message"]) for r in records if r["in_batch"] and r["status"] != "completed")
    return BatchResult(out, read_index_frame(out), tuple(ran), tuple(skipped), failed)
