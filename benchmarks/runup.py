"""Run-up of the NREL 5 MW drive train through 6.9 -> 12.1 rpm (models/cases/nrel_runup.yaml, a FAST 10 s
ramp: see the case file) on the excited model (TVMS + backlash on every mesh), and its waterfall:
docs/images/runup_waterfall.png (mjdrive.report.waterfall; the same as ``mjdrive waterfall RUN --channel
mesh/hs/force_N --speed-of rotor --model models/nrel_5mw_drivetrain_excited.yaml --out PNG --fmax 1400``).

    PYTHONPATH=$PWD python benchmarks/runup.py [--run DIR] [--window 0.4] [--fmax 1400] [--out PNG]

``--run DIR``: an existing run folder of the case (skips the run; else the run goes to a temporary folder).

The acceptance (issue 15): the high-speed mesh orders hs x1..x3 show resonances at the Campbell crossing speeds
within the sweep's resolution (the speed change over one STFT window). Not every crossing is a resonance: the hs
order lines cross a natural frequency every ~10 Hz, but only modes that strain the hs mesh respond to its
excitation. The run's mesh force at order h is predicted from the linear model of the run's system (the case's
stiffness-proportional damping, the rotor held by the case's flywheel): the stiffness wave's h-th harmonic
a_h k_mean (rectangular ISO 6336 wave, Fourier amplitude a_h = (hi - lo) 2 |sin(pi h frac)| / (pi h)) acts on
the static deflection, so the dynamic mesh force per mean mesh force is a_h |1 - H_FF(h f_mesh)| with H_FF the
mesh-force-to-mesh-force FRF (`analysis.frf.analytic_frf`, input and output mesh/hs/force_N). A crossing is
*predicted* to show when that predicted track, averaged over each window like the STFT, has a peak of 3 dB
prominence within the resolution of it; the measured track (computed order tracking, `Waterfall.orders`, per
mean mesh force of the window) is tested for a peak of 3 dB prominence within the resolution of each predicted
crossing. Every crossing is printed with its mode's share of strain energy in the hs mesh.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import scipy.signal
from threadpoolctl import threadpool_limits

from mjdrive.analysis.campbell import campbell, held_modes
from mjdrive.analysis.damping import add_stiffness_proportional_damping, beta_for_ratio
from mjdrive.analysis.frf import analytic_frf
from mjdrive.analysis.linear import linearise, mass_matrix
from mjdrive.analysis.modes import normal_modes
from mjdrive.analysis.steady import rigid_rotation
from mjdrive.description.case import load_case
from mjdrive.description.loader import load_model
from mjdrive.mjcf.builder import build
from mjdrive.report.waterfall import compute, held_of_run, plot
from mjdrive.transient import load_run, run
from mjdrive.transient.excitation import mesh_terms

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"
CASE = ROOT / "models" / "cases" / "nrel_runup.yaml"
STAGE, PROMINENCE_DB = "hs", 3.0


def run_system(dt, case):
    """The compiled model as the run has it: the case's stiffness-proportional damping and the held rotor's
    flywheel (``flywheel_factor`` x the drive train's inertia on the rotor's spin, as `transient.run`)."""
    cdt = build(dt, level=case.level)
    add_stiffness_proportional_damping(cdt, beta_for_ratio(case.damping.modal_ratio, case.damping.at_hz))
    rot = dt.drive.input
    mode = rigid_rotation(cdt, rot)
    cdt.model.dof_armature[cdt.components[rot].dofs["spin"]] += case.rotor.flywheel_factor * float(
        mode @ mass_matrix(cdt) @ mode)
    return cdt


def wave_harmonic(cdt, dt, name: str, h: int) -> float:
    """Amplitude of the h-th harmonic of the mesh's relative stiffness wave (the rectangular ISO 6336 wave)."""
    (term,) = [t for t in mesh_terms(cdt, dt) if t.name == name]
    frac, lo, hi = term.wave
    return (hi - lo) * 2 * abs(np.sin(np.pi * h * frac)) / (np.pi * h)


def predicted_tracks(cdt, lin, dt, wf, t, speed_rad_s, nper: int) -> dict[int, np.ndarray]:
    """Per order h: a_h |1 - H_FF(h f_mesh(t))|, averaged (rms, Hann-weighted) over each window of ``wf``."""
    per = wf.lines[f"{STAGE} x1"] / wf.speeds_rpm  # Hz per rpm of the reference
    f_of_t = per.mean() * np.abs(speed_rad_s) * 60 / (2 * np.pi)
    win = scipy.signal.get_window("hann", nper)
    out = {}
    for h in range(1, 4):
        grid = np.linspace(h * f_of_t.min() * 0.999, h * f_of_t.max() * 1.001, 2000)
        H = analytic_frf(cdt, lin, f"mesh/{STAGE}/force_N", [f"mesh/{STAGE}/force_N"], grid)[0].H
        P = wave_harmonic(cdt, dt, STAGE, h) * np.interp(h * f_of_t, grid, np.abs(1 - H))
        seg = []
        for c in wf.times_s:
            i0 = int(np.searchsorted(t - t[0], c)) - nper // 2
            w = win[: len(P[i0:i0 + nper])]
            seg.append(np.sqrt(np.sum(w * P[i0:i0 + nper] ** 2) / w.sum()))
        out[h] = np.array(seg)
    return out


def peaks(track: np.ndarray) -> np.ndarray:
    ok = np.isfinite(track) & (track > 0)
    idx, _ = scipy.signal.find_peaks(np.where(ok, 20 * np.log10(np.where(ok, track, 1.0)), -300.0),
                                     prominence=PROMINENCE_DB)
    return idx


def mesh_shares(cdt, held) -> np.ndarray:
    """Share of each mode's strain energy in the hs mesh, per branch (a repeated root counted per shape)."""
    return np.concatenate([[m.strain_energy.get(STAGE, 0.0)] * m.multiplicity for m in held_modes(cdt, held).modes])


def contact_loss(t, ch, s_of_t) -> str:
    c = np.asarray(ch.get(f"mesh/{STAGE}/contact", np.ones_like(t)))
    lost = c != 1
    if not lost.any():
        return f"the {STAGE} mesh stays in contact throughout"
    return (f"the {STAGE} mesh loses contact in {lost.mean():.1%} of the samples, between {t[lost].min():.2f} and "
            f"{t[lost].max():.2f} s ({s_of_t[lost].min():.2f}-{s_of_t[lost].max():.2f} rpm): nonlinear there")


def nearest_bin(wf, key: str) -> np.ndarray:
    """The former order track: the STFT bin nearest the line (NaN above the band), for comparison only."""
    f, line = wf.frequencies_hz, wf.lines[key]
    j = np.clip(np.searchsorted(f, line), 0, len(f) - 1)
    return np.where(line <= f.max(), wf.amplitude[j, np.arange(len(line))], np.nan)


def order_rows(h, crossings, share, pred, meas, s, dspeed, lossy):
    """(rows of the predicted crossings of order h, measured peaks unexplained by the linear model). Each peak
    of the predicted track is the crossing within the resolution whose mode strains the mesh most."""
    ip, im = peaks(pred), peaks(meas)
    rows, used = [], set()
    for k in ip:
        near = [c for c in crossings if abs(c.speed - s[k]) <= dspeed]
        if not near:
            rows.append((h, None, s[k], None))
            continue
        c = max(near, key=lambda c: share[c.mode_index - 1])
        m = im[np.argmin(np.abs(s[im] - c.speed))] if len(im) else None
        rows.append((h, c, s[k], m))
        used |= {m} if m is not None and abs(s[m] - c.speed) <= dspeed else set()
    extra = [(s[m], bool(lossy[m])) for m in im if m not in used]
    return rows, extra


def acceptance(wf, t, ch, cdt, lin, dt, nper: int, fmax: float, held: list[str]) -> tuple[int, int, list]:
    """Print the predicted resonance crossings of the hs orders in band with the measured peak nearest each and
    its offset, the other crossings and the unexplained measured peaks; return (predicted, within resolution,
    [(speed, frequency)] of the predicted crossings)."""
    w = np.asarray(ch[f"body/{wf.component}/speed_rad_s"])
    s_of_t = np.abs(w) * 60 / (2 * np.pi)
    F = np.asarray(ch[f"mesh/{STAGE}/force_N"])
    contact = np.asarray(ch.get(f"mesh/{STAGE}/contact", np.ones_like(t)))
    half = nper / 2 * float(np.median(np.diff(t)))
    seg = [np.abs(t - t[0] - c) <= half for c in wf.times_s]
    Fm = np.array([F[m].mean() for m in seg])
    lossy = np.array([np.any(contact[m] != 1) for m in seg])
    pred = predicted_tracks(cdt, lin, dt, wf, t, w, nper)
    s = wf.speeds_rpm
    dspeed = float(np.ptp(s)) / max(len(s) - 1, 1) * 2  # one window = two hops
    free = build(dt)
    res = campbell(free, speed_range=(s.min(), s.max()), unit="rpm", harmonics=3, reference=wf.component, points=201,
                   held=held)
    share = mesh_shares(free, held)
    print(contact_loss(t, ch, s_of_t))
    print(f"resonance crossings of the {STAGE} orders in band (<= {fmax:.0f} Hz), sweep resolution {dspeed:.3f} rpm "
          f"(share: the crossed mode's strain energy in the {STAGE} mesh)")
    print(f"  {'order':5s} {'predicted peak':>14s} {'crossing rpm':>12s} {'f Hz':>7s} {'share':>7s} "
          f"{'measured peak':>13s} {'offset rpm':>10s}")
    n_pred = n_hit = 0
    marks = []
    for h in range(1, 4):
        cr = [c for c in res.crossings if c.stage == STAGE and c.order == h and c.frequency_hz <= fmax]
        meas = wf.orders[f"{STAGE} x{h}"] / Fm
        rows, extra = order_rows(h, cr, share, pred[h], meas, s, dspeed, lossy)
        for _, c, sp, m in rows:
            n_pred += 1
            if c is None:
                print(f"  x{h:<4d} {sp:14.3f}  (no crossing within the resolution)")
                continue
            off = s[m] - c.speed if m is not None else np.nan
            n_hit += bool(abs(off) <= dspeed)
            marks.append((c.speed, c.frequency_hz))
            print(f"  x{h:<4d} {sp:14.3f} {c.speed:12.3f} {c.frequency_hz:7.1f} {share[c.mode_index - 1]:7.4f} "
                  f"{s[m] if m is not None else np.nan:13.3f} {off:+10.3f}{'  within' if abs(off) <= dspeed else ''}")
        named = {id(c) for _, c, _, _ in rows}
        rest = [share[c.mode_index - 1] for c in cr if id(c) not in named]
        old = peaks(nearest_bin(wf, f"{STAGE} x{h}") / Fm)
        print(f"  x{h}: {len(rest)} other crossings, share <= {max(rest, default=0):.4f}, no predicted peak; measured "
              f"peaks without one: {', '.join(f'{v:.3f}' + (' (contact loss)' if lo else '') for v, lo in extra) or 'none'};"
              f" measured / predicted track: median {np.median(meas / pred[h]):.2f}; nearest-bin track: {len(old)} peaks")
    return n_pred, n_hit, marks


def evidence(dt, cdt, held) -> None:
    """The checks of the suspects: the stiffness wave's mean, and the modes of the run's system (the flywheel on
    the rotor) against campbell's, free (before) and with the rotor held (the waterfall of a held-rotor run)."""
    (term,) = [t for t in mesh_terms(cdt, dt) if t.name == STAGE]
    frac, lo, hi = term.wave
    print(f"{STAGE} stiffness wave: mean k(theta) / k = {(1 - frac) * lo + frac * hi:.6f} (k = {term.k_mean:.4g} N/m, "
          "the lumped stiffness campbell uses)")
    fly, free = normal_modes(cdt).frequencies_hz, normal_modes(build(dt)).frequencies_hz
    hold = held_modes(build(dt), held).frequencies_hz
    band = (free > 200) & (free < 1400)
    print(f"natural frequencies of the run (flywheel on the rotor) vs the free drive train: max |df| "
          f"{np.abs(fly - free)[band].max():.2g} Hz in 200-1400 Hz; lowest elastic: run {fly[fly > 0.1][:3].round(3)}, "
          f"free {free[free > 0.1][:3].round(3)}, held {held} {hold[hold > 0.1][:3].round(3)} Hz")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", default=None)
    ap.add_argument("--window", type=float, default=0.4)
    ap.add_argument("--fmax", type=float, default=1400.0)
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "runup_waterfall.png"))
    a = ap.parse_args(argv)
    run_dir = Path(a.run) if a.run else Path(tempfile.mkdtemp(prefix="mjdrive_runup_")) / "run"
    if not (run_dir / "timeseries.parquet").exists():
        r = run(MODEL, CASE, run_dir)
        print(f"run: {r.status} {r.message} {r.step.integrator} dt = {r.step.dt:.4g} s, time loop {r.cpu_s:.1f} CPU-s, "
              f"wall {r.wall_s:.1f} s -> {run_dir}", flush=True)
        if r.status != "completed":
            return 1
    dt = load_model(MODEL)
    case, _ = load_case(CASE)
    t, ch = load_run(run_dir)
    held = held_of_run(run_dir)
    wf = compute(t, ch, f"mesh/{STAGE}/force_N", "rotor", build(dt), harmonics=3, window_s=a.window, fmax_hz=a.fmax,
                 held=held)
    nper = max(16, round(a.window / float(np.median(np.diff(t)))))
    print(f"{wf.amplitude.shape[1]} spectra, window {a.window} s, bins {wf.frequencies_hz[1]:.3g} Hz; held in the "
          f"modes: {held or 'none'}")
    for key, line in wf.lines.items():
        if key.startswith(STAGE) and line.min() <= wf.frequencies_hz.max():
            print(f"  order line {key}: {line.min():.1f} -> {line.max():.1f} Hz")
    cdt = run_system(dt, case)
    evidence(dt, cdt, held)
    with threadpool_limits(1):  # ~250-DOF solves: threads only contend
        n_pred, n_hit, marks = acceptance(wf, t, ch, cdt, linearise(cdt), dt, nper, float(wf.frequencies_hz.max()),
                                          held)
    lost = np.asarray(ch.get(f"mesh/{STAGE}/contact", np.ones_like(t))) != 1
    rpm = np.abs(np.asarray(ch["body/rotor/speed_rad_s"])) * 60 / (2 * np.pi)
    spans = [(rpm[lost].min(), rpm[lost].max(), f"{STAGE} mesh loses contact")] if lost.any() else []
    title = f"NREL 5 MW run-up 6.9-12.1 rpm in {t[-1]:.0f} s (TVMS + backlash): mesh/{STAGE}/force_N"
    plot(wf, Path(a.out), title=title, marks=(f"predicted {STAGE} resonances (linear model)", marks), spans=spans)
    print(f"wrote {a.out}")
    print(f"ACCEPTANCE: {n_hit} of {n_pred} predicted resonance crossings of the {STAGE} orders have a measured peak "
          "within the sweep's resolution")
    return 0


if __name__ == "__main__":
    sys.exit(main())
