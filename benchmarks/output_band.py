"""Why a regression item's output samples cannot judge its in-band error while its shadow windows can (docs/transient.md,
"The regression benchmarks judge the same contract").

    python -m benchmarks.output_band [ITEM]        (default: run_flexible_pinion_stage_1500rpm)

The item runs with the default choice, the first attempt's start window's two sides kept (``verify.ShadowVerifier``'s
shadow, RK4 at every step, and the run's side, its scheme replayed at every step: both at rates that resolve the
model's modes) and its verifier's swings (``verify.run_swings``: each element's in-band swing over the run, the larger
of the shadow's in-band range over the windows and the output samples' swing less twice what they fold in); MuJoCo's
RK4 at the windows' step runs the whole case through ``run_case`` (no windows). Printed, each by the element-scaled
in-band error (``probes.element_error``): the first attempt's start window as the windows scale it, the same scaled by
the output samples' swings (the scale before issue 24's mend: at 1 kHz they alias, mesh 15.7 N against 3.32 N in
band, and the window read 0.00539 where it is 0.0191) and by the shadow's own swing over the window; the same two
sides point-sampled at the output instants; the shadow against the stored baseline (both MuJoCo); the baseline's
samples low-passed against the shadow resolved (what the check's reference itself folds in); the run's output and the
plain RK4 against the baseline (the regression's figures); and the largest spectral line of the window's mesh force
difference in bands of the band edge, which shows where the difference is. The final run (after any redo of a failed
window, ``run_case``) is named on the first line.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import mjdrive.transient.verify as verify
from benchmarks import regression as reg
from mjdrive.transient.probes import element_error, element_swings, lowpass


def _start_window(item):
    """(result, run.json, shadow (t, Y), run side (t, Y), names, swings) of the item's default run, its first window."""
    kept = {}
    shadow, run_side = verify.ShadowVerifier._shadow, verify.ShadowVerifier._run_side

    def keep_shadow(self, k0, n, decimate=False):
        out = shadow(self, k0, n, decimate)
        kept.setdefault("shadow", (out, self))
        return out

    def keep_run(self, k0, n, decimate=False):
        out = run_side(self, k0, n, decimate)
        kept.setdefault("run", out)
        return out

    verify.ShadowVerifier._shadow, verify.ShadowVerifier._run_side = keep_shadow, keep_run
    try:
        result, record = reg.simulate(item)
    finally:
        verify.ShadowVerifier._shadow, verify.ShadowVerifier._run_side = shadow, run_side
    if "shadow" not in kept:
        return result, record, None, None, [], {}
    (sh, first), rs = kept["shadow"], kept["run"]  # the first attempt's verifier (its swings: once it verified)
    return result, record, sh, rs[:2], list(first.names), first


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("item", nargs="?", default="run_flexible_pinion_stage_1500rpm")
    args = ap.parse_args(argv)
    item = next((i for i in reg.ITEMS if i.name == args.item), None)
    base = reg.load_baseline(item) if item is not None and item.case is not None else None
    if base is None or "inband" not in base:
        print(f"item: no run item {args.item!r} with a baseline's in-band channels", file=sys.stderr)
        return 2
    result, rec, sh, rs, names, first = _start_window(item)
    if sh is None:
        print(f"{item.name}: no shadow window ({rec['verification'].get('note', '')})", file=sys.stderr)
        return 2
    sc, ref, band = rec["step_choice"], base["inband"], float(base["inband"]["bandwidth_hz"])
    w0 = rec["verification"]["windows"][0]
    redone = rec["verification"].get("redone", [])
    print(f"{item.name}: default {sc['scheme']} at {sc['time_step_s']:.4g} s, {ref['rate_hz']:g} Hz output, band "
          f"{band:g} Hz; states {rec['response_error']['stated']:.3g}; start window [{w0['start_s']:.3g}, "
          f"{w0['start_s'] + w0['length_s']:.3g}] s {w0['error']:.3g} ({w0['worst_channel']}), "
          f"{rec['verification']['reference']}; attempts before it: "
          + ("; ".join(f"{x['scheme']} at {x['time_step_s']:.4g} s failed its window at {x['window_start_s']} s "
                       f"({x['error']:.3g})" for x in redone) if redone else "none"))
    (ts, Ys), (tr, Yr) = sh[:2], rs
    swings = first.swings  # the first attempt's in-band swings (``verify.run_swings``)
    out = element_swings(first.out_lp, names)  # its output samples', low-passed at the band edge where they can be
    e = element_error(tr, Yr, ts, Ys, names, band, swings=swings)
    print(f"the first attempt's start window ({1 / (tr[1] - tr[0]):.6g} and {1 / (ts[1] - ts[0]):.6g} Hz sides), as "
          f"the windows scale it (verify.run_swings): {e[0]:.3g} ({e[1]}); swings "
          + ", ".join(f"{k} {swings[k]:.3g} (output samples {out[k]:.3g})" for k in sorted(swings)))
    e = element_error(tr, Yr, ts, Ys, names, band, swings=out)
    print(f"the same scaled by the output samples' swings (before the mend of issue 24's aliased swings): "
          f"{e[0]:.3g} ({e[1]})")
    fs_sh = 1.0 / (ts[1] - ts[0])
    own = element_swings(lowpass(Ys, fs_sh, band), names)  # in band, resolved: the shadow's over the window
    e = element_error(tr, Yr, ts, Ys, names, band, swings=own)
    print(f"the same, each element scaled by its in-band swing over the window (the shadow's, low-passed at "
          f"{fs_sh:.6g} Hz): {e[0]:.3g} ({e[1]}); swings " + ", ".join(f"{k} {own[k]:.3g}" for k in sorted(own)))
    swings = out
    t = np.asarray(ref["time_s"], float)
    t = t[t <= ts[-1] + 1e-12]
    at = [np.abs(x[:, None] - t[None, :]).argmin(axis=0) for x in (tr, ts)]
    e = element_error(t, Yr[at[0]], t, Ys[at[1]], names, band, swings=swings)
    print(f"the same sides point-sampled at the output instants: {e[0]:.3g} ({e[1]})")
    R = np.column_stack([np.asarray(ref["channels"][n], float) for n in names])[:len(t)]
    e = element_error(t, Ys[at[1]], t, R, names, band, swings=swings)
    print(f"the shadow against the baseline, at the output instants: {e[0]:.3g} ({e[1]})")
    e = element_error(t, R, ts, Ys, names, band, swings=first.swings)
    print(f"the baseline's samples low-passed against the shadow resolved (what the check's reference folds in), "
          f"scaled as the windows scale: {e[0]:.3g} ({e[1]})")
    e = element_error(t, Yr[at[0]], t, R, names, band, swings=first.swings)
    print(f"the run's side point-sampled against the baseline, scaled as the windows scale: {e[0]:.3g} ({e[1]})")
    h = float(rec["verification"]["reference"].split()[2])
    rk4, _ = reg.simulate(item, integrator="rk4", time_step=h, unchecked=True, refresh_every=1, verify=False)
    worst = []
    for lab, r in (("the run's output", result["inband"]), (f"rk4 at {h:.4g} s (run_case)", rk4["inband"])):
        e = reg.inband_error(r, ref)
        worst.append(e[1])
        print(f"{lab} against the baseline over the run (the regression's figure): {e[0]:.3g} ({e[1]})")
    i = names.index(worst[0]) if worst[0] in names else 0
    d = Yr[:, i] - np.interp(tr, ts, Ys[:, i])
    f = np.fft.rfftfreq(len(d), tr[1] - tr[0])
    A = np.abs(np.fft.rfft(d)) * 2 / len(d)
    for k in range(min(8, int(np.ceil(f[-1] / band)))):
        m = (f >= k * band) & (f < (k + 1) * band)
        if m.any():
            print(f"    window's {names[i]} difference, {k * band:g}-{(k + 1) * band:g} Hz: largest line "
                  f"{A[m].max():.3g} at {f[m][A[m].argmax()]:.0f} Hz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
