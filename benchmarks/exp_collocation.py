"""The followed map's in-band frequency errors at a turned pose: the 2-stage Gauss-Legendre rule (``linear-gauss``)
against the exponential collocation at the same nodes (``gauss_follow.exp_collocation``), all roots or only the roots
with |s h| <= ``gauss_follow.EXP_STIFF`` (the stiffer ones by the Gauss rule).

    python -m benchmarks.exp_collocation [--model lin_parker|nrel|both] [--modes] [--thresholds]

The measurement (no formula): the one-step map of the homogeneous followed equations with the carriers turned rigidly
(``analysis.linear.operating_point``) and held there (H frozen at the turned angles), assembled from the map's own
closed forms (``gauss_follow.held_map``, checked against the map's steps in tests/test_exp_collocation.py); its eigenvalue nearest each in-band continuous root s of that pose's own linearisation
(``LinearEquations`` at the turned pose, independent of the map) against exp(s h): the frequency error arg(mu) / (Im s
h) - 1. Printed per rule: the largest in-band |frequency error|, the Gauss formula's (-(omega h)^4 / 720 ...,
``gauss_errors``) and, on NREL, the 600 s fatigue case's accumulated phase (``stepping.accumulated_phase``'s
2 pi f delta min(T, 1 / (2 pi f zeta)), zeta of its damping, 2 % at 1500 Hz stiffness-proportional, T = 600 s) of the
worst in-band mode with the measured delta; and each map's growth: its largest |eigenvalue| beyond the Gauss map's
(A-stable; its largest is a rigid drift's, 1 + 1e-7). ``--modes``: every in-band mode. ``--thresholds``: the growth
at the second angle and the second step against the threshold (``EXP_STIFF``) between the exponential and the Gauss
roots.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# (model, stage turned, its angles [rad], steps [s], band [Hz])
CASES = {"lin_parker": ("lin_parker_1999_n4", "s1", (1.0, 2.5), (3e-5, 1e-4, 3e-4), 1500.0),
         "nrel": ("nrel_5mw_drivetrain", "ls", (0.7, 2.0), (8e-4, 1.0e-3, 1.2e-3, 1.6e-3), 100.0)}
FATIGUE = (600.0, 0.02, 1500.0)  # the 600 s case: duration, modal ratio at this frequency (stiffness-proportional)


def measure(name: str, show_modes: bool) -> None:
    import mjdrive as md
    from mjdrive.analysis.linear import operating_point
    from mjdrive.transient.gauss_follow import EXP_STIFF, gauss_errors, held_map, held_root_errors
    from mjdrive.transient.linear_map import LinearEquations

    model, stage, angles, steps, band = CASES[name]
    cdt = md.build(md.load_model(ROOT / "models" / f"{model}.yaml"), level="rigid")
    v0 = np.zeros(cdt.nv)
    lm = LinearEquations(cdt, operating_point(cdt, {stage: 0.0}), v0).following()
    rules = (("gauss", 0.0), ("exp, all roots", np.inf), (f"exp, |s h| <= {EXP_STIFF:g}", EXP_STIFF))
    T, zr, fr = FATIGUE
    for phi in angles:
        qt = operating_point(cdt, {stage: phi})
        st = LinearEquations(cdt, qt, v0).s
        osc = st[(st.imag > 1.0) & (st.imag < 2 * np.pi * band)]
        f = osc.imag / (2 * np.pi)
        phase = 2 * np.pi * f * np.minimum(T, 1 / (2 * np.pi * f * zr * f / fr))  # per unit delta
        print(f"{model}: stage {stage} turned {phi} rad, {len(osc)} modes <= {band:g} Hz, stiffest |s| "
              f"{np.abs(lm.s).max() / (2 * np.pi):.0f} Hz")
        for h in steps:
            fe, _ = gauss_errors(osc, h)
            line = [f"  h {h:.3g} s (stiffest |s h| {np.abs(lm.s).max() * h:.3g}): Gauss formula max "
                    f"{np.abs(fe).max():.3g}"]
            per = {}
            top = 1.0
            for label, ex in rules:
                c = time.process_time()
                X = held_map(lm, h, qt[lm.turning_parts.angles], ex)
                d = held_root_errors(X, osc, h)[0]
                mu = float(np.abs(np.linalg.eigvals(X)).max())
                top = max(top, mu) if ex == 0.0 else top  # the Gauss rule's largest: its rigid drift's
                per[label] = d
                k = int(np.argmax(np.abs(d)))
                extra = (f", fatigue phase {np.max(np.abs(d) * phase):.3g} rad" if name == "nrel" else "")
                line.append(f"    {label}: max |frequency error| {np.abs(d).max():.3g} at {f[k]:.2f} Hz{extra}; "
                            f"growth |mu| - max(1, Gauss's) {mu - top:.3g} per step ({time.process_time() - c:.1f} CPU-s)")
            print("\n".join(line), flush=True)
            if show_modes:
                for k in np.argsort(f):
                    print(f"      {f[k]:8.2f} Hz omega h {osc[k].imag * h:.3f} formula {fe[k]: .3e} "
                          + " ".join(f"{lab}: {per[lab][k]: .3e}" for lab, _ in rules))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", choices=("lin_parker", "nrel", "both"), default="both")
    ap.add_argument("--modes", action="store_true", help="every in-band mode")
    ap.add_argument("--thresholds", action="store_true", help="the growth against the exponential roots' threshold")
    a = ap.parse_args(argv)
    for name in (("lin_parker", "nrel") if a.model == "both" else (a.model,)):
        thresholds(name) if a.thresholds else measure(name, a.modes)
    return 0


def thresholds(name: str) -> None:
    """The map's growth per step with the roots |s h| <= x exponential, x from 0 (the Gauss rule) to inf (all)."""
    import mjdrive as md
    from mjdrive.analysis.linear import operating_point
    from mjdrive.transient.gauss_follow import held_map
    from mjdrive.transient.linear_map import LinearEquations

    model, stage, angles, steps, _ = CASES[name]
    cdt = md.build(md.load_model(ROOT / "models" / f"{model}.yaml"), level="rigid")
    lm = LinearEquations(cdt, operating_point(cdt, {stage: 0.0}), np.zeros(cdt.nv)).following()
    ang = operating_point(cdt, {stage: angles[1]})[lm.turning_parts.angles]
    h = steps[1]
    top = None
    row = []
    for x in (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, np.inf):
        mu = float(np.abs(np.linalg.eigvals(held_map(lm, h, ang, x))).max())
        top = max(mu, 1.0) if top is None else top
        row.append(f"{x:g}: {mu - top:.3g}")
    print(f"{model}, stage {stage} turned {angles[1]} rad, h {h:g} s: growth per step by threshold " + ", ".join(row))


if __name__ == "__main__":
    raise SystemExit(main())
