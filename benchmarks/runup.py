"""Run-up of the NREL 5 MW drive train through 6.9 -> 12.1 rpm (models/cases/nrel_runup.yaml, a FAST 10 s
ramp: see the case file) on the excited model (TVMS + backlash on every mesh), and its waterfall:
docs/images/runup_waterfall.png (mjdrive.report.waterfall; the same as ``mjdrive waterfall RUN --channel
mesh/hs/force_N --speed-of rotor --model models/nrel_5mw_drivetrain_excited.yaml --out PNG``).

    PYTHONPATH=$PWD python benchmarks/runup.py [--run DIR] [--channel mesh/hs/force_N] [--fmax 1000] [--out PNG]

``--run DIR``: an existing run folder of the case (skips the run; else the run goes to a temporary folder).
Prints the run's cost, the mesh orders in band, and per Campbell crossing of an order line with a natural
frequency (first harmonic, in band): the order-tracked amplitude's nearest local peak and its distance from
the crossing speed, against the sweep's resolution (the speed change over one STFT window).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from mjdrive.description.loader import load_model
from mjdrive.mjcf.builder import build
from mjdrive.report.waterfall import compute, plot
from mjdrive.transient import load_run, run

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"
CASE = ROOT / "models" / "cases" / "nrel_runup.yaml"


def order_track(wf, key: str) -> np.ndarray:
    """The waterfall amplitude along an order line (the bin nearest the line at each speed; NaN above band)."""
    f = wf.frequencies_hz
    line = wf.lines[key]
    j = np.clip(np.searchsorted(f, line), 0, len(f) - 1)
    out = wf.amplitude[j, np.arange(len(line))]
    return np.where(line <= f.max(), out, np.nan)


def _peaks_to_crossings(wf, dspeed: float) -> None:
    """The other way round, for dense crossings (the hs mesh order crosses a mode every ~10 Hz, so the largest
    response near a crossing may be the next one's): each resonance peak of an order track (a local maximum
    standing out by 3 dB, scipy.signal.find_peaks) and its distance to the nearest Campbell crossing of that
    line; the count within the sweep's resolution."""
    import scipy.signal

    rows, near = [], 0
    for key in sorted({k for _, _, k in wf.crossings if k.endswith("x1")}):
        A = order_track(wf, key)
        ok = np.isfinite(A)
        if ok.sum() < 3:
            continue
        cross = np.array([sp for sp, _, k in wf.crossings if k == key])
        idx, _ = scipy.signal.find_peaks(np.where(ok, 20 * np.log10(np.maximum(A, 1e-300)), -1e9), prominence=3.0)
        for k in idx:
            d = float(np.min(np.abs(cross - wf.speeds_rpm[k])))
            near += d <= dspeed
            rows.append((key, wf.speeds_rpm[k], d))
    print(f"resonance peaks of the order tracks (3 dB prominence) and the nearest crossing of their line: "
          f"{near} of {len(rows)} within {dspeed:.3f} rpm")
    for key, sp, d in rows:
        print(f"  {key:10s} peak {sp:7.3f} rpm  nearest crossing {d:6.3f} rpm away")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", default=None)
    ap.add_argument("--channel", default="mesh/hs/force_N")
    ap.add_argument("--speed-of", default="rotor")
    ap.add_argument("--window", type=float, default=0.4)
    ap.add_argument("--fmax", type=float, default=1000.0)
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "runup_waterfall.png"))
    a = ap.parse_args(argv)
    run_dir = Path(a.run) if a.run else Path(tempfile.mkdtemp(prefix="mjdrive_runup_")) / "run"
    if not (run_dir / "timeseries.parquet").exists():
        r = run(MODEL, CASE, run_dir)
        print(f"run: {r.status} {r.message} {r.step.integrator} dt = {r.step.dt:.4g} s, time loop {r.cpu_s:.1f} CPU-s, "
              f"wall {r.wall_s:.1f} s -> {run_dir}", flush=True)
        if r.status != "completed":
            return 1
    cdt = build(load_model(MODEL))
    t, ch = load_run(run_dir)
    wf = compute(t, ch, a.channel, a.speed_of, cdt, harmonics=3, window_s=a.window, fmax_hz=a.fmax)
    title = f"NREL 5 MW run-up 6.9-12.1 rpm in {t[-1]:.0f} s (TVMS + backlash): {a.channel}"
    plot(wf, Path(a.out), title=title)
    print(f"wrote {a.out}: {wf.amplitude.shape[1]} spectra, window {a.window} s, bins {wf.frequencies_hz[1]:.3g} Hz")
    dspeed = float(np.ptp(wf.speeds_rpm)) / max(len(wf.speeds_rpm) - 1, 1) * 2  # one window = two hops
    fmax = wf.frequencies_hz.max()
    for key, line in wf.lines.items():
        if line.min() <= fmax:
            print(f"  order line {key}: {line.min():.1f} -> {line.max():.1f} Hz")
    print(f"crossings in band (first harmonic), sweep resolution {dspeed:.3f} rpm of {a.speed_of} per window:")
    print(f"  {'line':10s} {'crossing rpm':>12s} {'f Hz':>8s} {'peak rpm':>9s} {'diff rpm':>9s} {'peak/median':>11s}")
    for sp, fr, key in wf.crossings:
        if not key.endswith("x1"):
            continue
        A = order_track(wf, key)
        s = wf.speeds_rpm
        win = np.abs(s - sp) <= 3 * dspeed
        if not win.any() or np.all(np.isnan(A[win])):
            continue
        k = np.flatnonzero(win)[int(np.nanargmax(A[win]))]
        print(f"  {key:10s} {sp:12.3f} {fr:8.1f} {s[k]:9.3f} {s[k] - sp:9.3f} {A[k] / np.nanmedian(A):11.2f}")
    _peaks_to_crossings(wf, dspeed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
