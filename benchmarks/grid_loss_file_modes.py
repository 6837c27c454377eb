"""What an OpenFAST grid-loss file says about its own drive-train ring, beyond RotTorq: the ring (frequency and damping
from `RotTorq`, `mjdrive.loads.ring`) fitted by linear least squares, at that frequency and damping, in other
channels over the fit window after the drop, as complex amplitudes relative to RotTorq's.

    python -m benchmarks.grid_loss_file_modes [--openfast models/inputs/DLC2.3_1.out] [--fit 4]

Printed: the fit over 3, 4 and 5 s (how much the reference's frequency and damping depend on the window); the sum of
the blades' in-plane root moments (RootMxc1-3: the blades' torque on the hub) and their in-plane tip deflection
(IPDefl1-3) against RotTorq (the blades in the ring); the generator's speed (GenSpeed / gearbox ratio) and the hub's
(RotSpeed) rings, the generator-side inertia they imply, T / (w |w_g|), and the hub's ring over the generator's
(what a drive-train model's mode shape must reproduce); and the ring in the channels a torsional chain on a rigid
nacelle does not have, per MN m of RotTorq's ring: the tower-top and tower-base roll moments (YawBrMxp, TwrBsMxt: the
gearbox's reaction on the nacelle and what the tower makes of it), the tower-top side-side deflection (TTDspSS) and
blade 1's out-of-plane against its in-plane tip deflection (OoPDefl1, IPDefl1). Before the drop (the 20 s before it):
RotTorq against GBRatio GenTq + J_gen dOmega_g/dt (1 when the gearbox is lossless: ElastoDyn's GBoxEff scales the
generator DOF's inertia and torque by GBoxEff^(+-1) with the sign of the shaft torque, a friction that would damp a
ring reversing the torque) and GenPwr / (GenTq GenSpeed) (the electrical efficiency GenEff).

The check of the generator-side inertia: the generator speed the published GenIner implies after the drop (GenTq = 0:
Omega_g = Omega_g(drop) + int RotTorq / (GenIner GBRatio^2) dt), through the same fit, exact and written as the file
writes its numbers (three significant digits: GenSpeed steps of 10 rpm above 1000 rpm, 0.0108 rad/s on the low-speed
side; RotSpeed steps of 0.1 rpm, 0.0105 rad/s), and its largest distance from the file's GenSpeed over 4 s."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import cumulative_trapezoid

from mjdrive.io.openfast import channel, read_openfast
from mjdrive.loads.ring import drop_time, ring_metrics

ROOT = Path(__file__).resolve().parents[1]


def ring_amplitude(t, y, event: float, f_hz: float, zeta: float, span: float) -> complex:
    """The complex amplitude of exp(-sigma tau) cos(w tau) + i sin at the ring's frequency and damping, on a quadratic
    trend, over (event + 0.05, event + span] (tau = t - event)."""
    k = (t >= event + 0.05) & (t <= event + span + 1e-9)
    tau = t[k] - event
    w = 2 * np.pi * f_hz
    s = zeta * w / np.sqrt(1 - zeta ** 2)
    X = np.column_stack([np.ones_like(tau), tau, tau ** 2, np.exp(-s * tau) * np.cos(w * tau),
                         np.exp(-s * tau) * np.sin(w * tau)])
    c = np.linalg.lstsq(X, y[k], rcond=None)[0]
    return complex(c[3], c[4])


def _rpm_step(rpm):
    """The step of three significant digits at ``rpm`` (as the file writes them: 1.09E+03)."""
    return 10.0 ** (np.floor(np.log10(np.maximum(np.abs(rpm), 1e-30))) - 2)


def three_digits(omega):
    """The speeds ``omega`` [rad/s] as the file writes them: in rpm, three significant digits, back in rad/s."""
    rpm = np.asarray(omega, float) * 30.0 / np.pi
    step = _rpm_step(rpm)
    return np.round(rpm / step) * step * np.pi / 30.0


def three_digits_step(omega: float) -> float:
    """The file's resolution [rad/s] of a speed near ``omega`` [rad/s]."""
    return float(_rpm_step(omega * 30.0 / np.pi)) * np.pi / 30.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--openfast", default=str(ROOT / "models" / "inputs" / "DLC2.3_1.out"))
    ap.add_argument("--fit", type=float, default=4.0)
    ap.add_argument("--gearbox-ratio", type=float, default=97.0)
    ap.add_argument("--generator-inertia", type=float, default=534.116, help="GenIner [kg m^2, high-speed side]")
    a = ap.parse_args(argv)
    rec = read_openfast(a.openfast)
    t = rec.time
    T = channel(rec, "RotTorq", "N-m")
    event = drop_time(t, channel(rec, "GenTq", "N-m"))
    if event is None:
        print(f"error: --openfast: {a.openfast}: no generator-torque drop", file=sys.stderr)
        return 2
    print(f"{a.openfast}: the drop at {event:g} s")
    for fit in (3.0, 4.0, 5.0):
        m = ring_metrics(t, T, event, fit_s=fit)
        print(f"RotTorq ring fitted over {fit:g} s: {m.frequency_hz:.3f} Hz, {100 * m.damping_ratio:.2f} %, "
              f"residual {m.fit_residual:.3f} of the ring")
    m = ring_metrics(t, T, event, fit_s=a.fit)
    f, z = m.frequency_hz, m.damping_ratio
    w = 2 * np.pi * f
    amp = lambda y: ring_amplitude(t, np.asarray(y, float), event, f, z, a.fit)  # noqa: E731
    aT = amp(T)
    print(f"at {f:.3f} Hz, {100 * z:.2f} % over {a.fit:g} s: RotTorq ring {abs(aT) / 1e3:.0f} kN m")
    names = set(rec.names)
    if {"RootMxc1", "RootMxc2", "RootMxc3"} <= names:
        root = sum(channel(rec, f"RootMxc{i}", "N-m") for i in (1, 2, 3))
        r = amp(root) / aT
        print(f"sum of the blades' in-plane root moments / RotTorq: {abs(r):.3f} at {np.degrees(np.angle(r)):+.1f} deg")
        if {"IPDefl1", "IPDefl2", "IPDefl3"} <= names:
            ip = sum(channel(rec, f"IPDefl{i}", "m") for i in (1, 2, 3))
            q = amp(ip) / amp(root)
            print(f"sum of the blades' in-plane tip deflections / sum of root moments: {abs(q) * 1e6:.3f} m per MN m")
    g = amp(channel(rec, "GenSpeed", "rad/s") / a.gearbox_ratio)
    h = amp(channel(rec, "RotSpeed", "rad/s"))
    kd = int(np.argmin(np.abs(t - event)))
    print(f"generator speed ring (low-speed side) {abs(g):.4f} rad/s, hub speed ring {abs(h):.4f} rad/s (the file's "
          f"steps at the drop: {three_digits_step(channel(rec, 'GenSpeed', 'rad/s')[kd]) / a.gearbox_ratio:.4f} and "
          f"{three_digits_step(channel(rec, 'RotSpeed', 'rad/s')[kd]):.4f} rad/s)")
    print(f"generator-side inertia T / (w |w_g|) = {abs(aT) / (w * abs(g)):.4g} kg m^2 (low-speed side)")
    print(f"hub / generator speed ring: {abs(h / g):.3f} at {np.degrees(np.angle(h / g)):+.1f} deg")
    k0 = int(np.argmin(np.abs(t - event)))
    J = a.generator_inertia * a.gearbox_ratio ** 2
    gs = channel(rec, "GenSpeed", "rad/s") / a.gearbox_ratio
    syn = gs.copy()
    syn[k0:] = gs[k0] + cumulative_trapezoid(T[k0:], t[k0:], initial=0.0) / J
    for label, y in (("exact", syn), ("in the file's 3 significant digits", three_digits(syn * a.gearbox_ratio)
                                                                            / a.gearbox_ratio)):
        print(f"the generator speed GenIner {a.generator_inertia:g} implies, {label}: T / (w |w_g|) = "
              f"{abs(aT) / (w * abs(amp(y))):.4g} kg m^2 (GenIner GBRatio^2 = {J:.4g}: the fit's bias)")
    span = slice(k0, k0 + int(round(a.fit / float(np.median(np.diff(t))))) + 1)
    print(f"largest |GenSpeed / GBRatio - that speed| over the {a.fit:g} s: {np.abs(gs[span] - syn[span]).max():.4f} "
          f"rad/s (the file's step there: {three_digits_step(gs[k0] * a.gearbox_ratio) / a.gearbox_ratio:.4f})")
    pre = (t >= event - 20.0) & (t < event - 0.1)
    ws = channel(rec, "GenSpeed", "rad/s")
    gen_side = a.gearbox_ratio * (channel(rec, "GenTq", "N-m") + a.generator_inertia * np.gradient(ws, t))
    print(f"before the drop: RotTorq / (GBRatio (GenTq + GenIner dOmega_g/dt)) = {T[pre].mean() / gen_side[pre].mean():.5f} "
          f"(1: a lossless gearbox, GBoxEff 100 %)")
    if "HSSBrTq" in names:
        print(f"HSS brake torque, largest over the file: {np.abs(channel(rec, 'HSSBrTq', 'N-m')).max():g} N m")
    if "GenPwr" in names:
        eff = channel(rec, "GenPwr", "W")[pre] / (channel(rec, "GenTq", "N-m")[pre] * ws[pre])
        print(f"before the drop: GenPwr / (GenTq GenSpeed) = {eff.mean():.4f} (the generator's electrical efficiency)")
    for name, unit in (("YawBrMxp", "N-m"), ("TwrBsMxt", "N-m"), ("TTDspSS", "m"), ("IPDefl1", "m"), ("OoPDefl1", "m")):
        if name in names:
            x = amp(channel(rec, name, unit)) / aT
            scale, shown = (1.0, "N m per N m") if unit == "N-m" else (1e6, "m per MN m")
            print(f"{name} ring / RotTorq's: {abs(x) * scale:.4g} {shown} at {np.degrees(np.angle(x)):+.1f} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
