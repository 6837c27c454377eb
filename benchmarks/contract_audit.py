"""Audit of the accuracy contract (issue 24, first acceptance item) on variants of the NREL grid fault nobody tuned for.

    python -m benchmarks.contract_audit [VARIANT ...] [--list] [--keep DIR] [--integrator NAME]

For each variant of ``models/cases/nrel_grid_fault.yaml`` on ``models/nrel_5mw_drivetrain.yaml`` (the case cut and
changed in memory, as ``whole_process.case_of`` does: a band sets ``bandwidth_hz`` and the output rate
max(2 kHz, 4 x band)):

1. the DEFAULT choice (no integrator, no time step: the probes choose, the shadow windows are enforced, a failed
   window redoes the run) — its scheme, step and the error ``run.json`` states (``response_error.stated``);
2. MuJoCo's RK4 over the whole run at H, the step the run's own shadow windows took (``verification.reference``; a
   run verified by construction — RK4 itself — takes half its own step), the turning coefficients refreshed at every
   step, no verification;
3. RK4 again at H/2: the reference's own error (H against H/2), which must be far below the stated error.

Printed per variant: scheme and step, stated error, the measured whole-run error against RK4 at H
(``probes.element_error``, the one metric: each mesh/bearing force low-passed at the band edge, max |x - x_ref| over
the run, divided by the element's in-band swing; worst channel, and the time of its largest difference), the
reference's own error (H vs H/2), the ratio measured / stated and PASS when measured <= stated <= 1e-2. The measured
error is the output files' (point samples): where the output rate folds the modes above the band into it (the
variants with their own output rate), run.json states that comparison apart (``response_error.output_samples``,
column "samples": the windows' output samples against their shadow's at the same instants), and for those variants
the claim checked is the larger of the two (the in-band error, judged at rates that resolve the modes, still <= 1e-2;
every other variant: the in-band error alone). A summary table at
the end. Exit status 1 when a variant fails.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from mjdrive.description.case import LoadCase
from mjdrive.description.loader import load_model
from mjdrive.transient import load_run, run_case
from mjdrive.transient.probes import ZERO_SWING, _inband, element_error, element_swings, force_elements, lowpass
from mjdrive.transient.verify import VerificationError

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain.yaml"
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"
BOUND = 1e-2
RATED_RPM, RATED_TORQUE = 12.1, 43093.55

# name: (duration s, band Hz, {grid_fault field: value} (a list: the case's fault changed by the first, further faults
# the case's changed by the others), fraction of rated speed and torque, what it varies)
VARIANTS = {
    "start013": (0.5, 100.0, {"start": 0.13}, 1.0, "fault at 0.13 s"),
    "start027": (0.6, 100.0, {"start": 0.27}, 1.0, "fault at 0.27 s"),
    "deep": (0.5, 100.0, {"peak": -250000.0, "decay_s": 0.1}, 1.0, "fault -250 kN m, decay 0.1 s"),
    "long": (0.8, 100.0, {"frequency_hz": 5.0, "periods": 2}, 1.0, "fault 5 Hz x 2 periods (0.4 s)"),
    "post15": (1.5, 100.0, {}, 1.0, "1.5 s total (1.4 s after the fault)"),
    "part70": (0.6, 100.0, {"start": 0.15}, 0.7, "70 % of rated speed and torque"),
    "b1500": (0.3, 1500.0, {"start": 0.15}, 1.0, "1.5 kHz band, fault at 0.15 s"),
    "b1500_shallow": (0.3, 1500.0, {"start": 0.08, "peak": -60000.0}, 0.7,
                      "1.5 kHz, 70 % rated, -60 kN m fault at 0.08 s"),
    # beyond the brief's list: where a window or the accumulated-phase estimate could be placed badly
    "late": (0.5, 100.0, {"start": 0.44}, 1.0, "fault at 0.44 s of 0.5 s (it runs past the end)"),
    "twofaults": (0.9, 100.0, [{}, {"start": 0.5, "peak": 120000.0}], 1.0,
                  "a second fault, +120 kN m at 0.5 s"),
    "post3": (3.0, 100.0, {}, 1.0, "3 s total (2.9 s after the fault)"),
    "b1500_long": (0.6, 1500.0, {"start": 0.1}, 1.0, "1.5 kHz band, 0.6 s, fault at 0.1 s"),
    "b1500_part70": (0.4, 1500.0, {"start": 0.2}, 0.7, "1.5 kHz band, 70 % rated, fault at 0.2 s"),
    "base200": (0.4, 200.0, {}, 1.0, "the shipped case as it is (200 Hz band)"),
    # output rates that fold the modes above the band into it (a sixth field: the output rate, Hz)
    "b100_o250": (1.0, 100.0, {"start": 0.3}, 1.0, "100 Hz band, 250 Hz output (the fatigue case's), fault at 0.3 s",
                  250.0),
    "b1500_o3k": (0.3, 1500.0, {"start": 0.15}, 1.0, "1.5 kHz band, 3 kHz output, fault at 0.15 s", 3000.0),
    "b1500_o2k": (0.3, 1500.0, {"start": 0.15}, 1.0, "1.5 kHz band, the shipped case's 2 kHz output (below twice the "
                  "band: the samples hold it only to 1 kHz)", 2000.0),
    # a load that keeps driving an in-band mode at its own frequency: the accumulated-phase bound is a free ring's
    # (``stepping.accumulated_phase``), a forced one settles at e times it; the windows must catch the rest
    "resonant82": (3.0, 100.0, {}, 1.0, "the fault plus a 2 kN m generator torque at the 82.74 Hz mode (zeta 0.00112, "
                   "memory 1.72 s) over 3 s, 250 Hz output", 250.0),
    # a sweep through that mode after the start's memory window: the crossing lies beside the load changes' windows
    "chirp82": (6.0, 100.0, {}, 1.0, "the fault plus a 2 kN m generator torque sweeping 78 -> 88 Hz over [3, 5] s "
                "through the 82.74 Hz mode, 250 Hz output", 250.0),
}
# further generator torque terms of a variant (added to the case's sum)
EXTRA_TERMS = {"resonant82": [{"sine": {"amplitude": 2000.0, "frequency_hz": 82.74}}],
               "chirp82": [{"chirp": {"amplitude": 2000.0, "f0_hz": 78.0, "f1_hz": 88.0, "start": 3.0, "end": 5.0}}]}


def case_of(name: str) -> LoadCase:
    duration, band, fault, frac, _, *rate = VARIANTS[name]
    data = yaml.safe_load(CASE.read_text())
    data.update(name=f"nrel_grid_fault_{name}", duration=duration, bandwidth_hz=band,
                output_rate_hz=rate[0] if rate else max(2000.0, 4 * band))
    data["initial"]["speed_rpm"] = data["rotor"]["speed_rpm"] = RATED_RPM * frac
    terms = data["generator"]["torque_signal"]["sum"]
    faults = fault if isinstance(fault, list) else [fault]
    for term in list(terms):
        if "constant" in term:
            term["constant"] = RATED_TORQUE * frac
        if "grid_fault" in term:
            base = dict(term["grid_fault"])
            term["grid_fault"].update(faults[0])
            terms.extend({"grid_fault": base | f} for f in faults[1:])
    terms.extend(EXTRA_TERMS.get(name, []))
    return LoadCase.model_validate(data)


def _step(case: LoadCase, h: float) -> float:
    """The step an unchecked run takes for ``h``: a whole number of steps per output interval."""
    dt = 1.0 / case.output_rate_hz
    return dt / int(np.ceil(dt / h - 1e-9))


def _forces(out: Path):
    t, ch = load_run(out)
    names = [k for k in ch if k.startswith(("mesh/", "bearing/")) and k.endswith("_N")]
    return t, names, np.column_stack([ch[k] for k in names])


def _differences(t, Y, tr, Yr, names, band):
    """(times, (n, elements) in-band |difference| / the element's in-band swing over the whole run): what
    ``element_error`` takes the maximum of (both low-passed once over the whole run, the filter's ends left out)."""
    a, b = _inband(t, Y, tr, Yr, band)
    inner = t[(t >= t[0] + 2 / band) & (t <= t[-1] - 2 / band)]
    if len(inner) != len(a):
        inner = t
    groups = force_elements(names)
    top = float(np.abs(b).max())
    cols = []
    for cs in groups.values():
        sw = float(np.ptp(b[:, cs], axis=0).max())
        cols.append(np.abs(a[:, cs] - b[:, cs]).max(axis=1) / sw if sw > ZERO_SWING * top else np.zeros(len(a)))
    return inner, np.column_stack(cols)


def _worst_time(t, Y, tr, Yr, names, band) -> float:
    """The time of the largest element-scaled in-band difference."""
    ti, D = _differences(t, Y, tr, Yr, names, band)
    return float(ti[np.unravel_index(np.argmax(D), D.shape)[0]])


def _per_window(t, Y, tr, Yr, names, band, span=0.1) -> list[float]:
    """The largest element-scaled in-band difference in each ``span`` of the run (one filtering of the whole run)."""
    ti, D = _differences(t, Y, tr, Yr, names, band)
    d = D.max(axis=1)
    return [float(d[(ti >= t0) & (ti < t0 + span)].max()) for t0 in np.arange(t[0], t[-1], span)
            if ((ti >= t0) & (ti < t0 + span)).any()]


def audit(name: str, keep: Path | None, integrator: str | None = None) -> dict:
    case = case_of(name)
    tmp = Path(tempfile.mkdtemp(prefix=f"mjdrive_audit_{name}_")) if keep is None else keep / name
    dm = load_model(MODEL)
    kw = dict(case_dir=CASE.parent)
    c0 = time.process_time()
    row = {"variant": name, "what": VARIANTS[name][4], "band": case.bandwidth_hz, "duration": case.duration}
    run_dir = tmp / (integrator or "default")  # a forced scheme's run beside the default's, never re-read as it
    reuse = keep is not None and (run_dir / "run.json").exists()  # --keep: a finished variant is re-read
    try:
        if not reuse:
            run_case(dm, case, out_dir=run_dir, **kw, **({"integrator": integrator} if integrator else {}))
        row["status"] = "ok"
    except VerificationError as e:  # the run refused its own claim: a named error, the contract kept
        row["status"] = f"refused: {e}"
    rec = json.loads((run_dir / "run.json").read_text())
    # the whole process (preparation, loop, windows, summary, files); re-read: its parts from run.json
    row["default_cpu_s"] = (time.process_time() - c0) if not reuse else (
        rec["preparation_cpu_s"] + rec["cpu_s"] + rec["verification"].get("cpu_s", 0.0))
    sc, v = rec["step_choice"], rec["verification"]
    row.update(scheme=sc.get("integrator", rec.get("integrator")), h=sc.get("time_step_s"),
               stated=rec["response_error"]["stated"], windows=len(v.get("windows", [])),
               output_stated=rec["response_error"].get("output_samples") or 0.0,
               accumulated=v.get("accumulated_phase_error"), redone=[(x["scheme"], x["time_step_s"], x["error"])
                                                                     for x in v.get("redone", [])])
    if "reference" in v and v["reference"]:
        H = float(v["reference"].split()[2])
    else:
        H = sc["time_step_s"] / 2
    row["H"] = H
    refs = {}
    for tag, h in (("rk4", H), ("rk4_half", H / 2)):
        kept = tmp / tag / "run.json"
        if not (keep is not None and kept.exists()
                and abs(json.loads(kept.read_text())["time_step_s"] - _step(case, h)) <= 1e-9 * h):
            run_case(dm, case, out_dir=tmp / tag, integrator="rk4", time_step=h, unchecked=True, verify=False,
                     refresh_every=1, **kw)
        refs[tag] = _forces(tmp / tag)
        row[f"{tag}_cpu_s"] = json.loads((tmp / tag / "run.json").read_text())["cpu_s"]  # its loop
    t, names, Y = _forces(run_dir)
    tr, _, Yr = refs["rk4"]
    th, _, Yh = refs["rk4_half"]
    band = case.bandwidth_hz
    # each element's swing as the shadow windows take it (the "largest force swing": over the whole run,
    # low-passed, its ends included), the reference's; over the span judged alone (element_error's default) a fault
    # at the run's end, whose swing grows in the last 2 / band, reads more: printed beside it
    swings = element_swings(lowpass(Yr, 1.0 / (tr[1] - tr[0]), band), names)
    row["measured"], row["worst"] = element_error(t, Y, tr, Yr, names, band, swings=swings)
    row["measured_span_swing"] = element_error(t, Y, tr, Yr, names, band)[0]
    row["worst_t"] = _worst_time(t, Y, tr, Yr, names, band) if row["worst"] else float("nan")
    row["ref_error"], row["ref_worst"] = element_error(tr, Yr, th, Yh, names, band)
    row["per_0.1s"] = _per_window(t, Y, tr, Yr, names, band)
    # the measured error is the output files' (point samples, low-passed at the band edge): where a variant's own
    # output rate folds the modes above the band into it, run.json states that comparison apart (``response_error.output_samples``, the windows'
    # output samples against their shadow's at the same instants) beside the in-band error judged at resolving rates
    claim = max(row["stated"], row["output_stated"]) if len(VARIANTS[name]) > 5 else row["stated"]
    row["ratio"] = row["measured"] / claim if claim else float("inf")
    row["pass"] = bool(row["status"] == "ok" and row["measured"] <= claim and row["stated"] <= BOUND
                       and row["ref_error"] < 0.1 * row["stated"])
    if keep is None:
        shutil.rmtree(tmp, ignore_errors=True)
    return row


def _line(r: dict) -> str:
    return (f"{r['variant']:14s} {r['band']:6g} {r['duration']:4g} {r['scheme']:>17s} {r['h']:9.4g} {r['stated']:9.3g} "
            f"{r['output_stated']:9.3g} "
            f"{r['measured']:9.3g} {r['ratio']:6.3g} {r['H']:9.4g} {r['ref_error']:9.3g}  "
            f"{'PASS' if r['pass'] else 'FAIL'}  {r['measured_span_swing']:9.3g}  {r['worst']} at {r['worst_t']:.3f} s")


HEADER = (f"{'variant':14s} {'band':>6s} {'T':>4s} {'scheme':>17s} {'h':>9s} {'stated':>9s} {'samples':>9s} "
          f"{'measured':>9s} "
          f"{'ratio':>6s} {'H (RK4)':>9s} {'H vs H/2':>9s}  verdict  {'span-swing':>9s}  worst channel")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("variants", nargs="*", help=f"any of {', '.join(VARIANTS)} (default: all)")
    p.add_argument("--list", action="store_true", help="list the variants and exit")
    p.add_argument("--keep", type=Path, help="keep every run's files under this folder (runs found there are re-read)")
    p.add_argument("--integrator", help="force this scheme in the run audited (its step still chosen by its probes)")
    a = p.parse_args(argv)
    if a.list:
        for k, v in VARIANTS.items():
            print(f"{k:14s} {v[0]:g} s, band {v[1]:g} Hz: {v[4]}")
        return 0
    bad = [v for v in a.variants if v not in VARIANTS]
    if bad:
        p.error(f"unknown variant(s) {', '.join(bad)}; choose from {', '.join(VARIANTS)}")
    rows = []
    for name in a.variants or list(VARIANTS):
        r = audit(name, a.keep, a.integrator)
        rows.append(r)
        print(f"{name}: {r['what']}; {r['status']}; {r['scheme']} at {r['h']:.4g} s, {r['windows']} window(s), "
              f"accumulated phase {r['accumulated']}, redone {r['redone']}; stated {r['stated']:.3g} (output samples "
              f"{r['output_stated']:.3g}); measured "
              f"{r['measured']:.3g} ({r['worst']} at {r['worst_t']:.3f} s); per 0.1 s "
              f"{[float(f'{x:.2g}') for x in r['per_0.1s']]}; RK4 H = {r['H']:.4g} s vs H/2: {r['ref_error']:.3g} "
              f"({r['ref_worst']}); CPU-s default {r['default_cpu_s']:.1f}, RK4 loops {r['rk4_cpu_s']:.1f} + "
              f"{r['rk4_half_cpu_s']:.1f}", flush=True)
    print("\n" + HEADER)
    for r in rows:
        print(_line(r))
    return 0 if all(r["pass"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
