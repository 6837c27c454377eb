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
blade 1's out-of-plane against its in-plane tip deflection (OoPDefl1, IPDefl1)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--openfast", default=str(ROOT / "models" / "inputs" / "DLC2.3_1.out"))
    ap.add_argument("--fit", type=float, default=4.0)
    ap.add_argument("--gearbox-ratio", type=float, default=97.0)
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
    print(f"generator speed ring (low-speed side) {abs(g):.4f} rad/s, hub speed ring {abs(h):.4f} rad/s")
    print(f"generator-side inertia T / (w |w_g|) = {abs(aT) / (w * abs(g)):.4g} kg m^2 (low-speed side)")
    print(f"hub / generator speed ring: {abs(h / g):.3f} at {np.degrees(np.angle(h / g)):+.1f} deg")
    for name, unit in (("YawBrMxp", "N-m"), ("TwrBsMxt", "N-m"), ("TTDspSS", "m"), ("IPDefl1", "m"), ("OoPDefl1", "m")):
        if name in names:
            x = amp(channel(rec, name, unit)) / aT
            scale, shown = (1.0, "N m per N m") if unit == "N-m" else (1e6, "m per MN m")
            print(f"{name} ring / RotTorq's: {abs(x) * scale:.4g} {shown} at {np.degrees(np.angle(x)):+.1f} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
