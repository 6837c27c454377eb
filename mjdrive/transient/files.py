"""The files of a run: what ``run`` writes and what playback and post-processing read back.

A run folder holds ``timeseries.parquet`` (``time_s`` and one column per channel
``<kind>/<element>/<quantity>_<unit>``), ``states.parquet`` (every DOF, for ``mjdrive view --run``),
``summary.json``, ``run.json`` (status, provenance, step choice, cost) and, on request,
``timeseries.csv``. Every file is written atomically.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import tempfile
from importlib.metadata import version as package_version
from pathlib import Path

import mujoco
import numpy as np

from ..io.files import deferred_sigint, write_csv, write_json, write_table
from ..mjcf.builder import CompiledDriveTrain

STATES_FILE = "states.parquet"


class RunFilesError(OSError):
    """The run folder could not be written; the message says why and where the files were kept instead."""


def check_run_folder(out_dir: str | os.PathLike, option: str = "--out") -> None:
    """Before a run: ``out_dir`` is a folder (or can be made) that takes a new file; ValueError naming
    ``option`` and the cause otherwise (a file in the way, a read-only folder or file system)."""
    path = Path(out_dir)
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ValueError(f"{option}: '{probe}' is a file, not a folder" + ("" if probe == path else f" (in the way of '{path}')"))
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=".mjdrive-write-check.")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise ValueError(f"{option}: cannot write in '{probe}': {exc.strerror or exc}") from None


def write_run_files(out_dir: Path, *, times: np.ndarray, channels: list[str], values: np.ndarray, qpos: np.ndarray,
                    dof_labels, summary: dict, record: dict, csv: bool = False) -> None:
    """Write a finished or partial run: the channel table (and its CSV), the states, summary.json, run.json.
    A Ctrl-C while they are written waits until they are. When ``out_dir`` cannot be written (disk full,
    read-only, a file in the way) the files go to a new temporary folder and ``RunFilesError`` says where."""
    files = dict(times=times, channels=channels, values=values, qpos=qpos, dof_labels=dof_labels, summary=summary,
                 record=record, csv=csv)
    with deferred_sigint():
        try:
            _write_run_files(Path(out_dir), **files)
        except OSError as exc:
            cause = f"cannot write the run files in '{out_dir}': {exc.strerror or exc}"
            try:
                kept = Path(tempfile.mkdtemp(prefix="mjdrive-run-"))
                _write_run_files(kept, **files)
            except OSError as exc2:
                raise RunFilesError(f"{cause}; keeping them in a temporary folder failed too: {exc2}") from exc
            raise RunFilesError(f"{cause}; the run was kept in {kept}") from exc


def _write_run_files(out_dir: Path, *, times, channels, values, qpos, dof_labels, summary, record, csv) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    write_table(out_dir / "timeseries.parquet", times, channels, values)
    if csv:
        write_csv(out_dir / "timeseries.csv", ["time_s"] + channels, ([t, *row] for t, row in zip(times, values)))
    write_states(out_dir / STATES_FILE, times, qpos, dof_labels)
    write_json(out_dir / "summary.json", summary)
    write_json(out_dir / "run.json", record)


def run_record(*, status: str, message: str, time_reached_s: float, sources: dict, step, case, n_dof: int,
               wall_s: float, cpu_s: float, cpu_s_per_dof_per_sim_s: float, damping_ratios: list[dict],
               flywheel: dict | None) -> dict:
    """The content of run.json. ``sources``: ``model``, ``model_sha256``, ``case``, ``case_sha256``
    (``file_sources`` or ``memory_sources``); ``step``: the ``StepChoice``; ``case``: the ``LoadCase``."""
    return {
        "status": status, "message": message, "time_reached_s": float(time_reached_s),
        "model": sources["model"], "model_sha256": sources["model_sha256"],
        "case": sources["case"], "case_sha256": sources["case_sha256"],
        "mjdrive_version": package_version("mjdrive"), "mujoco_version": mujoco.__version__, "python": platform.python_version(),
        "integrator": step.integrator, "time_step_s": step.dt, "time_step_choice": step.how,
        "bandwidth_hz": step.bandwidth_hz, "probe": step.probe,
        "output_rate_hz": case.output_rate_hz, "n_dof": n_dof,
        "wall_s": wall_s, "cpu_s": cpu_s, "cpu_s_per_dof_per_sim_s": cpu_s_per_dof_per_sim_s,
        "damping_ratios": damping_ratios, "flywheel": flywheel,
    }


def _sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def file_sources(model_path: str | Path, case_path: str | Path) -> dict:
    """Provenance of a run from files: their paths as given and the sha256 of their bytes."""
    return {"model": str(model_path), "model_sha256": _sha(model_path), "case": str(case_path), "case_sha256": _sha(case_path)}


def memory_sources(drive_train, case) -> dict:
    """Provenance of a run from objects in memory: their names and the sha256 of their canonical JSON."""
    def sha(obj) -> str:
        return hashlib.sha256(json.dumps(obj.model_dump(mode="json"), sort_keys=True).encode()).hexdigest()

    return {"model": f"<in memory: {drive_train.name}>", "model_sha256": sha(drive_train),
            "case": f"<in memory: {case.name}>", "case_sha256": sha(case)}


def write_states(path: str | os.PathLike, times: np.ndarray, qpos: np.ndarray, labels) -> Path:
    """Write a recorded run (``time_s`` plus one column per DOF label), atomically."""
    return write_table(path, times, list(labels), qpos)


def read_states(run_dir: str | os.PathLike, cdt: CompiledDriveTrain,
                model_path: str | os.PathLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(times, qpos (n, nq)) of a recorded run for this model; ValueError names what does not fit.
    ``model_path``: the model file given with the run; a run whose run.json records another model file
    (by sha256 of its bytes) is refused, so another model's run is never played on this one."""
    import pyarrow.parquet as pq

    p = Path(run_dir) / STATES_FILE
    if not p.exists():
        raise ValueError(f"--run: {p} does not exist (a run folder holds {STATES_FILE})")
    _check_run_model(Path(run_dir), cdt, model_path)
    table = pq.read_table(p)
    names = set(table.column_names)
    missing = [lab for lab in cdt.dof_labels if lab not in names]
    if "time_s" not in names or missing:
        raise ValueError(f"--run: {p} does not match model '{cdt.name}' (missing "
                         f"{', '.join((['time_s'] if 'time_s' not in names else []) + missing[:5])})")
    t = table.column("time_s").to_numpy()
    q = np.column_stack([table.column(lab).to_numpy() for lab in cdt.dof_labels])
    return t, q


def _check_run_model(run_dir: Path, cdt: CompiledDriveTrain, model_path) -> None:
    """The run folder's run.json names the model it was made with: the same file bytes, or the same name for
    a run from memory (ValueError otherwise)."""
    rj = run_dir / "run.json"
    if not rj.is_file():
        return
    try:
        rec = json.loads(rj.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"--run: {rj} cannot be read: {exc}") from None
    made_with = str(rec.get("model", "?"))
    memory = made_with.startswith("<in memory: ")
    if model_path is not None and not memory and rec.get("model_sha256") not in (None, _sha(model_path)):
        raise ValueError(f"--run: {run_dir} was recorded with model file '{made_with}' (sha256 "
                         f"{str(rec['model_sha256'])[:12]}...), not with '{model_path}': give the model the run was made with")
    if memory and made_with != f"<in memory: {cdt.name}>":
        raise ValueError(f"--run: {run_dir} was recorded with model {made_with[len('<in memory: '):-1]!r}, not '{cdt.name}'")


def load_run(out_dir: str | Path):
    """(times, {channel: values}) of a finished or partial run."""
    import pyarrow.parquet as pq

    t = pq.read_table(Path(out_dir) / "timeseries.parquet")
    return t.column("time_s").to_numpy(), {n: t.column(n).to_numpy() for n in t.column_names if n != "time_s"}
