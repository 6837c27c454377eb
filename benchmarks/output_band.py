"""A regression item's run judged at its case's output rate and at one that resolves its band (docs/transient.md,
"The regression benchmarks judge the same contract").

    python -m benchmarks.output_band [ITEM]        (default: run_flexible_pinion_stage_1500rpm at its case's 1 kHz)
    python -m benchmarks.output_band [ITEM] --at-item-rate

The item's case (its shipped output rate, not ``Item.output_rate_hz``) runs with the default choice; that scheme and
step run again at an output rate 1 / (m h) near 4 x the band (m whole, dividing the run), beside MuJoCo's RK4 at h / 6 and h / 12
(the coefficients refreshed every step, the Richardson extrapolation of the two the reference). Printed: the
default's stated error and windows; the element-scaled error (``probes.element_error``) at the case's own samples
(where the band's low-pass is no filter) and in band at the fine rate; the swings each element is scaled by (in
band, the reference's; at the own samples, the run's, as ``verify`` takes them); the in-band error inside and after
the start window.

``--at-item-rate``: at the item's own rate (``Item.output_rate_hz``, where the band is resolved) the default run and
MuJoCo's RK4 at the step its shadow windows took (through ``run_case``: the coefficients refreshed at every step's
start pose, no windows), each against the stored baseline's force channels, and against each other: where the plain
RK4 at the windows' step agrees with the baseline and the run does not, the windows' own set-up differs.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np
import scipy.interpolate

from benchmarks import regression as reg
from mjdrive.transient.probes import element_error, element_swings, lowpass


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("item", nargs="?", default="run_flexible_pinion_stage_1500rpm")
    ap.add_argument("--at-item-rate", action="store_true", help="the run and RK4 at its windows' step, at the item's rate")
    args = ap.parse_args(argv)
    item = next((i for i in reg.ITEMS if i.name == args.item), None)
    if item is None or item.case is None:
        print(f"item: no run item {args.item!r}", file=sys.stderr)
        return 2
    if args.at_item_rate:
        return at_item_rate(item)
    item = dataclasses.replace(item, output_rate_hz=None)  # the case's own rate
    own, rec = reg.simulate(item)
    sc = rec["step_choice"]
    h, band, rate = float(sc["time_step_s"]), own["inband"]["bandwidth_hz"], float(reg.case_data(item)["output_rate_hz"])
    print(f"{item.name}: default {sc['scheme']} at {h:.6g} s, {rate:g} Hz output, band {band:g} Hz; states "
          f"{rec['response_error']['stated']:.3g}; windows " + ", ".join(
              f"[{w['start_s']:.3g}, {w['start_s'] + w['length_s']:.3g}] s {w['error']:.3g} ({w['worst_channel']})"
              for w in rec["verification"].get("windows", [])))
    duration = float(own["duration_s"])
    m = max(1, int(1.0 / (4.0 * band * h)))  # the largest that divides the run into whole output intervals
    while m > 1 and abs(duration / (m * h) - round(duration / (m * h))) > 1e-6:
        m -= 1
    case = {**reg.case_data(item), "output_rate_hz": 1.0 / (m * h), "duration": duration}
    fine, _ = reg.simulate(item, case=case, integrator=sc["scheme"], time_step=h, verify=False)
    refs = [reg.simulate(item, case=case, integrator="rk4", time_step=h / k, unchecked=True, refresh_every=1,
                         verify=False)[0]["inband"] for k in (6, 12)]
    names = sorted(fine["inband"]["channels"])

    def mat(r):
        return np.column_stack([np.asarray(r["channels"][n], float) for n in names])

    t = fine["inband"]["time_s"]
    Y, R6, R12 = mat(fine["inband"]), mat(refs[0]), mat(refs[1])
    R = 2 * R12 - R6
    fs = 1.0 / (t[1] - t[0])
    print(f"reference: rk4 at {h / 6:.4g} and {h / 12:.4g} s, in band {element_error(t, R6, t, R12, names, band)[0]:.3g} "
          f"apart; fine output {fs:.6g} Hz")
    # the run's own samples (at the case's rate) against the reference put there (cubic): the band's low-pass no filter
    t_own = np.asarray(own["inband"]["time_s"], float)
    Y_own = mat(own["inband"])
    R_own = scipy.interpolate.CubicSpline(t, R, axis=0)(t_own)
    raw = element_error(t_own, Y_own, t_own, R_own, names, band)
    inband = element_error(t, Y, t, R, names, band)
    sw_in, sw_own = element_swings(lowpass(R, fs, band), names), element_swings(lowpass(Y_own, rate, band), names)
    print(f"element-scaled error at the {rate:g} Hz samples {raw[0]:.3g} ({raw[1]}); in band at {fs:.6g} Hz "
          f"{inband[0]:.3g} ({inband[1]})")
    by_own = element_error(t, Y, t, R, names, band, swings=sw_own)
    print(f"in band scaled by the swings of the run's {rate:g} Hz samples (as verify takes them): {by_own[0]:.3g} "
          f"({by_own[1]})")
    for e in sorted(sw_in, key=lambda e: -sw_in[e])[:6]:
        print(f"    {e}: in-band swing {sw_in[e]:.4g}, at the {rate:g} Hz samples {sw_own[e]:.4g}")
    first = rec["verification"]["windows"][0] if rec["verification"].get("windows") else None
    if first is not None:
        end = first["start_s"] + first["length_s"]
        for lab, sel in (("inside the start window", t <= end), ("after it", t >= end)):
            e = element_error(t[sel], Y[sel], t[sel], R[sel], names, band, swings=sw_in)
            print(f"in band {lab}: {e[0]:.3g} ({e[1]})")
    return 0


def at_item_rate(item) -> int:
    """The ``--at-item-rate`` comparison (module docstring)."""
    base = reg.load_baseline(item)
    if base is None or "inband" not in base:
        print(f"{item.name}: no baseline with in-band channels", file=sys.stderr)
        return 2
    run, rec = reg.simulate(item)
    ref_text = rec["verification"].get("reference", "")
    if not ref_text.startswith("rk4 at "):
        print(f"{item.name}: no shadow windows ({rec['verification'].get('note', '')})", file=sys.stderr)
        return 2
    h = float(ref_text.split()[2])
    rk4, _ = reg.simulate(item, integrator="rk4", time_step=h, unchecked=True, refresh_every=1, verify=False)
    ref = base["inband"]
    print(f"{item.name} at {ref['rate_hz']:g} Hz: default {rec['step_choice']['scheme']} at "
          f"{rec['step_choice']['time_step_s']:.4g} s states {rec['response_error']['stated']:.3g}; windows "
          + ", ".join(f"[{w['start_s']:.3g}, {w['start_s'] + w['length_s']:.3g}] s {w['error']:.3g}"
                      for w in rec["verification"]["windows"]) + f"; their reference rk4 at {h:.4g} s")
    for lab, a, b in (("the run against the baseline", run["inband"], ref),
                      (f"rk4 at {h:.4g} s against the baseline", rk4["inband"], ref),
                      (f"the run against rk4 at {h:.4g} s", run["inband"], {**rk4["inband"]})):
        e, where = reg.inband_error(a, b)
        print(f"    {lab}: {e:.3g} ({where})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
