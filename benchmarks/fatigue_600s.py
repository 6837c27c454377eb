"""The 600 s fatigue case of the NREL 5 MW drive train: issue 24's accuracy contract at issue 13's cost target.

    python -m benchmarks.fatigue_600s [--out DIR] [--predict] [--reference DIR] [--window T0,SECONDS]
        [--integrator NAME]

Gates (exit 1 when one is missed): the **whole process** of ``mjdrive simulate models/nrel_5mw_drivetrain.yaml
--case models/cases/nrel_fatigue_600s.yaml --out DIR`` (a child process, its CPU from the operating system: import,
preparation and probes, loop, shadow windows, output files) within ``TARGET_CPU_S`` = 150 CPU-s, the run verified
(status completed) and every shadow window's element-scaled in-band error, plus the a-priori accumulated phase the
windows cannot see, within ``TARGET_ERROR`` = 1e-2 (run.json ``verification``; the windows include the grid fault and
the end of the run). Printed: the scheme and step the chooser took and why (``step_choice``), the a-priori error
(``phase_error_over_memory``: 2 pi f delta max over t <= T of t exp(-2 pi f zeta t) of the worst in-band mode, plus
the response probe's), every window, and where the CPU went (preparation, loop, verification, the rest: import and
output).

``--predict``: only the step choice (``run.prepare``, in this process) and the loop's CPU predicted from 2000 steps
of the chosen scheme: for a choice whose full run takes far longer than the target. ``--reference DIR``: a run of
the same case by another scheme, compared over the whole run. ``--window T0,SECONDS``: the in-band error of the
followed linear map (at the run's step) and of the core (generalized-alpha, rho_inf 0.6, 1.905e-4 s) against RK4
at a quarter step over that window from the case's quasi-static state (RK4: about 30 CPU-s per simulated second).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain.yaml"
CASE = ROOT / "models" / "cases" / "nrel_fatigue_600s.yaml"
TARGET_CPU_S = 150.0  # the whole process
TARGET_ERROR = 1e-2  # every verified window (with the accumulated phase)
FAULT_S = 300.0


def _forces(run_dir: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    table = pq.read_table(run_dir / "timeseries.parquet")
    names = [n for n in table.column_names if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]
    return table.column("time_s").to_numpy(), names, np.column_stack([table.column(n).to_numpy() for n in names])


def compare(run_dir: Path, ref_dir: Path, band_hz: float) -> None:
    from mjdrive.transient.probes import element_error

    t, names, Y = _forces(run_dir)
    tr, names_r, Yr = _forces(ref_dir)
    if names != names_r or len(t) != len(tr):
        raise SystemExit("the reference is not a run of the same model and case")
    for label, sel in (("before the fault", t < FAULT_S - 1.0), ("the whole run", np.ones(len(t), bool))):
        err, worst = element_error(t[sel], Y[sel], tr[sel], Yr[sel], names, band_hz)
        print(f"against the reference, {label}: element-scaled in-band error {err:.3g} ({worst})")


def window(t0: float, seconds: float, h_linear: float) -> None:
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.probes import element_error
    from mjdrive.transient.schemes import get
    from mjdrive.transient.stepping import AccuracyBounds, Prover

    run_mod = importlib.import_module("mjdrive.transient.run")
    case, cdir = load_case(CASE)
    p = run_mod.prepare(load_model(MODEL), case, cdir, integrator="rk4", time_step=1e-5, unchecked=True)
    ex = run_mod._excitation(p.cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, case.duration,
                             case.bandwidth_hz)
    pr = Prover(p.cdt, bandwidth_hz=case.bandwidth_hz, bounds=AccuracyBounds(), qvel0=p.qvel0,
                 duration=case.duration, excitation=dataclasses.replace(ex, t0=t0, duration=seconds))
    (tr, Yr), h_ref = pr.reference(h_linear)
    lf = pr.linear.followed()
    for label, fn in ((f"linear, angles followed, h {h_linear:.4g} s", lambda: pr.linear.window(lf, h_linear)),
                      ("core, generalized-alpha rho_inf 0.6, h 1.905e-4 s",
                       lambda: pr.simulated(get("generalized-alpha", 0.6), 1.9047619e-4))):
        t, Y = fn()
        e, worst = element_error(t, Y, tr, Yr, ex.names, case.bandwidth_hz)
        print(f"window [{t0:g}, {t0 + seconds:g}] s against RK4 at {h_ref:.3g} s: {label}: element-scaled in-band "
              f"error {e:.3g} ({worst})")


def predict(integrator: str | None = None) -> int:
    """The step choice and the loop's CPU predicted from 2000 steps of it (``--predict``; ``integrator``: that scheme
    forced)."""
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.loop import TimeLoop
    from mjdrive.transient.probes import set_method

    run_mod = importlib.import_module("mjdrive.transient.run")
    case, cdir = load_case(CASE)
    cpu = time.process_time()
    p = run_mod.prepare(load_model(MODEL), case, cdir, **({"integrator": integrator} if integrator else {}))
    prep = time.process_time() - cpu
    _choice(p.step.record())
    n_out = max(1, int(round(2000 * p.step.dt * case.output_rate_hz)))  # about 2000 steps, whole output intervals
    short = case.with_options(duration=n_out / case.output_rate_hz)
    n_probe = round(short.duration / p.step.dt)
    q = run_mod.Prepared(**{**vars(p), "case": short})
    set_method(p.cdt.model, p.step.dt, p.step.scheme)
    loop = TimeLoop(q, 10, None)
    loop.start()
    cpu = time.process_time()
    loop.integrate()
    per = (time.process_time() - cpu) / n_probe
    n = case.duration / p.step.dt
    print(f"preparation {prep:.1f} CPU-s; {1e6 * per:.1f} us a step ({n_probe} steps with outputs): the loop predicted "
          f"{per * n:.0f} CPU-s for {n:.3g} steps; with the preparation {prep + per * n:.0f} CPU-s (target "
          f"{TARGET_CPU_S:g} for the whole process)")
    return 0 if prep + per * n <= TARGET_CPU_S else 1


def _choice(rec: dict) -> None:
    m = rec.get("measured", {})
    print(f"step choice: {rec['scheme']} at {rec['time_step_s']:.4g} s ({rec['why']})")
    print(f"  a-priori: accumulated phase {m.get('phase_error_over_memory', float('nan')):.3g} (the "
          f"{m.get('phase_worst_mode_hz', 0):.4g} Hz mode, zeta {m.get('phase_worst_damping_ratio', 0):.3g}, memory "
          f"{m.get('phase_memory_s', 0):.3g} s) + response probe {m.get('response_error', float('nan')):.3g} = "
          f"{m.get('a_priori_error', float('nan')):.3g}")
    for x in rec.get("tried", []):
        print(f"  tried {x['scheme']} at {x['time_step_s']:.4g} s: {x['failed']}")


def simulate(out: Path, integrator: str | None = None) -> tuple[float, float, int]:
    """``mjdrive simulate`` of the case in a child process: (its CPU seconds, wall seconds, exit code); ``integrator``:
    that scheme forced (its step still chosen by its probes)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    rc = subprocess.call([sys.executable, "-m", "mjdrive.cli", "simulate", str(MODEL), "--case", str(CASE), "--out",
                          str(out)] + (["--integrator", integrator] if integrator else []))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, time.perf_counter() - wall, rc


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=None, help="where the run goes (default: a temporary folder)")
    ap.add_argument("--predict", action="store_true", help="only the step choice and the predicted loop CPU")
    ap.add_argument("--reference", default=None, help="a run of the same case by another scheme")
    ap.add_argument("--window", default=None, help="T0,SECONDS: the in-band error against RK4 there")
    ap.add_argument("--integrator", default=None, help="force this scheme (its step still chosen by its probes)")
    a = ap.parse_args(argv)
    if a.predict:
        return predict(a.integrator)
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="mjdrive_fatigue_")) / "run"
    cpu, wall, rc = simulate(out, a.integrator)
    if not (out / "run.json").exists():
        print(f"mjdrive simulate exited {rc} without run.json")
        return 1
    rec = json.loads((out / "run.json").read_text())
    _choice(rec["step_choice"])
    v = rec.get("verification", {})
    print(f"{rec['status']}: {rec['time_reached_s']:g} s with {rec['integrator']} at {rec['time_step_s']:.4g} s, "
          f"{rec['cpu_s_per_dof_per_sim_s']:.4g} CPU-s/DOF/s")
    for w in v.get("windows", []):
        print(f"  shadow window [{w['start_s']:.6g}, {w['start_s'] + w['length_s']:.6g}] s ({w['why']}): "
              f"{w['error']:.3g} ({w['worst_channel']}), {w['cpu_s']:.2f} CPU-s")
    windows_ok = bool(v.get("windows")) and all(w["error"] + v.get("accumulated_phase_error", 0.0) <= TARGET_ERROR
                                                for w in v["windows"])
    prep, loop, ver = rec.get("preparation_cpu_s", 0.0), rec["cpu_s"], v.get("cpu_s", 0.0)
    print(f"whole process {cpu:.1f} CPU-s ({wall:.0f} s wall; target {TARGET_CPU_S:g}): preparation and probes "
          f"{prep:.1f}, loop {loop:.1f}, verification {ver:.1f} ({100 * ver / max(loop, 1e-300):.3g} % of the loop), "
          f"the rest (import, summary, files) {cpu - prep - loop - ver:.1f}")
    if v.get("enabled"):
        print(f"stated error {rec['response_error']['stated']:.3g} (largest window {v.get('max_window_error', 0):.3g} "
              f"+ accumulated phase {v.get('accumulated_phase_error', 0):.3g}); probe "
              f"{rec['response_error']['probe']:.3g}; every window within {TARGET_ERROR:g}: {windows_ok}")
    if a.reference:
        from mjdrive.description.case import load_case

        compare(out, Path(a.reference), load_case(CASE)[0].bandwidth_hz)
    if a.window:
        t0, seconds = (float(x) for x in a.window.split(","))
        window(t0, seconds, rec["time_step_s"])
    ok = rc == 0 and rec["status"] == "completed" and windows_ok and cpu <= TARGET_CPU_S
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
