"""Output files, written atomically: a crash leaves either the complete file or none."""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path


def temporary_beside(path: Path, suffix: str = ".tmp") -> Path:
    """A new empty file in the target's folder (same file system, so the final rename is atomic)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    return Path(tmp)


def publish(tmp: Path, path: Path) -> Path:
    """Give ``tmp`` the usual permissions (mkstemp makes it 0600) and rename it onto ``path``."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)
    return path


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    path = Path(path)
    tmp = temporary_beside(path)
    try:
        tmp.write_bytes(data)
        return publish(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_bytes(path, text.encode())


def write_json(path, data) -> Path:
    return atomic_write_text(path, json.dumps(data, indent=2) + "\n")


def write_csv(path, header: list[str], rows) -> Path:
    """Atomic CSV file; ``rows`` is any iterable of rows, written as it is read (a long run's table is
    never held as text)."""
    path = Path(path)
    tmp = temporary_beside(path)
    try:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(header)
            w.writerows(rows)
        return publish(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


ROWS_PER_GROUP = 32768  # rows per Parquet row group: what a table writer holds in memory at once


def write_table(path, times, names, values) -> Path:
    """Atomic Parquet file: a ``time_s`` column and one column per name (``values`` is (n, len(names)), e.g. a
    memory-mapped array), written ``ROWS_PER_GROUP`` rows at a time, so memory does not grow with n."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    times = np.ascontiguousarray(times, float)
    schema = pa.schema([("time_s", pa.float64())] + [(n, pa.float64()) for n in names])
    tmp = temporary_beside(path)
    try:
        # no dictionary encoding: a float channel's values are nearly all distinct, and trying a dictionary per column
        # was two thirds of the writing (150001 x 589 samples: 11.1 CPU-s and 874 MB against 3.3 CPU-s and 708 MB).
        # The columns are handed to Arrow as the buffers they are (``_columns``, ``_float_array``): pa.array of a
        # numpy array imports pandas on its first call (0.39 CPU-s a process) and copied the rows' strided columns
        buf = np.empty((len(names), min(max(len(times), 1), ROWS_PER_GROUP)))
        with pq.ParquetWriter(tmp, schema, use_dictionary=False) as writer:
            for a in range(0, max(len(times), 1), ROWS_PER_GROUP):
                block = np.asarray(values[a:a + ROWS_PER_GROUP], float).reshape(-1, len(names))
                cols = [times[a:a + ROWS_PER_GROUP]] + list(_columns(block, buf))
                writer.write_table(pa.Table.from_arrays([_float_array(c) for c in cols], schema=schema))
        return publish(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _columns(block, buf, rows: int = 256):
    """The columns of ``block`` (m, k) as the first m entries of ``buf``'s k rows (k, >= m; reused from one row group to
    the next: the writer has encoded a group when ``write_table`` returns), transposed ``rows`` rows at a time."""
    m = len(block)
    for a in range(0, m, rows):
        part = block[a:a + rows]
        buf[:, a:a + len(part)] = part.T
    return buf[:, :m]


def _float_array(c):
    """A float64 Arrow array over the contiguous float64 vector ``c`` (its buffer, not a copy; no pandas import)."""
    import pyarrow as pa

    return pa.Array.from_buffers(pa.float64(), len(c), [None, pa.py_buffer(c)])


# ---- folders the tool owns, and Ctrl-C while files are written ------------------------------------
REPORT_MARKER = ".mjdrive-report"


class FolderError(ValueError):
    """An output folder the tool must not write into or replace (names the folder and why)."""


def check_report_target(path: Path, option: str = "--out") -> None:
    """A report folder may be new, empty, or a previous report of ours (it holds ``REPORT_MARKER``);
    anything else is the user's and is refused, never deleted."""
    path = Path(path)
    if path.resolve() == Path.cwd().resolve() or path.resolve() in Path.cwd().resolve().parents:
        raise FolderError(f"{option}: '{path}' is the working directory or holds it; give a new folder for the report")
    if path.exists() and not path.is_dir():
        raise FolderError(f"{option}: '{path}' is a file, not a folder")
    if path.is_dir() and any(path.iterdir()) and not (path / REPORT_MARKER).is_file():
        raise FolderError(f"{option}: '{path}' is not empty and is not an mjdrive report (no {REPORT_MARKER} "
                          "in it); nothing was changed: give a new or empty folder")


def new_folder_beside(path: Path) -> Path:
    """An empty temporary folder beside ``path`` (same file system, so the final swap is a rename)."""
    path = Path(path)
    parent = path.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(dir=parent, prefix=f".{path.absolute().name}.", suffix=".tmp"))


def publish_report(tmp: Path, path: Path) -> Path:
    """Mark ``tmp`` as our report and put it at ``path``: a new name is one rename; a previous report of
    ours is renamed aside, the new one renamed in, then the old one removed (only a marked folder is
    ever removed; a crash between the renames leaves both, never neither)."""
    import shutil

    tmp, path = Path(tmp), Path(path)
    (tmp / REPORT_MARKER).write_text("written by mjdrive study; this folder is replaced by the next study run\n")
    with deferred_sigint():
        check_report_target(path)
        if path.is_dir() and not any(path.iterdir()):
            path.rmdir()
        old = None
        if path.exists():
            old = Path(tempfile.mkdtemp(dir=path.absolute().parent, prefix=f".{path.absolute().name}.", suffix=".old"))
            os.replace(path, old / "report")
        os.replace(tmp, path)
        os.chmod(path, 0o777 & ~_umask())
        if old is not None and (old / "report" / REPORT_MARKER).is_file():
            shutil.rmtree(old)
    return path


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


class deferred_sigint:
    """``with deferred_sigint():`` a Ctrl-C (SIGINT) inside the block waits until the block is done, then
    is delivered (KeyboardInterrupt); ``.received`` tells whether one came. Outside the main thread, or
    nested, it does nothing of its own."""

    def __init__(self):
        self.received = False
        self._old = None

    def _handler(self, signum, frame):
        self.received = True

    def __enter__(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            current = signal.getsignal(signal.SIGINT)
            if not isinstance(getattr(current, "__self__", None), deferred_sigint):
                self._old = current
                signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        import signal

        if self._old is None:
            return False
        signal.signal(signal.SIGINT, self._old)
        if self.received and exc[0] is None:
            if callable(self._old):
                self._old(signal.SIGINT, None)
            elif self._old == signal.SIG_DFL:
                raise KeyboardInterrupt
        return False
