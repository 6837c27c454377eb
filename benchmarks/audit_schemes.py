"""A contract-audit variant run by given schemes and steps, unchecked, against MuJoCo's RK4 over the whole run: whether an
error is the step's (it falls with h) or the equations' (it does not).

    python -m benchmarks.audit_schemes VARIANT SCHEME@STEP [SCHEME@STEP ...] [--h-ref H] [--no-spin-terms]
        [--no-spin-accelerations] [--keep DIR]

``VARIANT`` one of ``benchmarks.contract_audit``'s (its case, cut and changed in memory); each ``SCHEME@STEP`` is run by
``run_case(..., integrator=SCHEME, time_step=STEP, unchecked=True, verify=False)`` and measured as the audit measures
(``probes.element_error`` over the whole run, each element's swing the reference's low-passed over the run, as the
shadow windows take it) against RK4 at ``--h-ref`` (default 1.389e-5 s, the shadow windows' step on NREL), the turning
coefficients refreshed at every step. ``--no-spin-terms``: both followed maps without the velocity terms at the spins'
speed reached (``angle_follow.SpinSpeedTerms`` left out), as before issue 24's b1500_long finding;
``--no-spin-accelerations``: the terms without their acceleration entries (the spins' accelerations through dM/dq, as
before benchmarks/equation_residual.py's finding). Printed per run: the
whole-run error, its worst channel, the error per 0.1 s, the run's CPU-s.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from pathlib import Path

from benchmarks.contract_audit import CASE, MODEL, VARIANTS, _forces, _per_window, _step, case_of
from mjdrive.description.loader import load_model
from mjdrive.transient import angle_follow, linear_map, run_case
from mjdrive.transient.probes import element_error, element_swings, lowpass


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("variant", choices=list(VARIANTS))
    p.add_argument("runs", nargs="+", help="SCHEME@STEP, e.g. linear-gauss@8.333333333333333e-05")
    p.add_argument("--h-ref", type=float, default=1.3888888888888888e-05)
    p.add_argument("--no-spin-terms", action="store_true")
    p.add_argument("--no-spin-accelerations", action="store_true")
    p.add_argument("--keep", type=Path, help="keep the runs here (runs found there are re-read)")
    a = p.parse_args(argv)
    if a.no_spin_terms:
        angle_follow.SpinSpeedTerms.__len__ = lambda self: 0  # both maps then take none
    tag = "_nospin" if a.no_spin_terms else "_noacc" if a.no_spin_accelerations else ""
    if a.no_spin_accelerations:
        linear_map.SpinSpeedTerms = functools.partial(angle_follow.SpinSpeedTerms, accelerations=False)
    case = case_of(a.variant)
    band = case.bandwidth_hz
    dm = load_model(MODEL)
    root = a.keep or Path(f"/tmp/mjdrive_audit_schemes_{a.variant}")
    ref = root / "rk4"
    if not ((ref / "run.json").exists()
            and abs(json.loads((ref / "run.json").read_text())["time_step_s"] - _step(case, a.h_ref)) <= 1e-9 * a.h_ref):
        run_case(dm, case, case_dir=CASE.parent, out_dir=ref, integrator="rk4", time_step=a.h_ref, unchecked=True,
                 verify=False, refresh_every=1)
    tr, names, Yr = _forces(ref)
    swings = element_swings(lowpass(Yr, 1.0 / (tr[1] - tr[0]), band), names)
    for spec in a.runs:
        scheme, h = spec.split("@")
        out = root / f"{scheme}_{float(h):.6g}{tag}"
        c0 = time.process_time()
        if not (out / "run.json").exists():
            run_case(dm, case, case_dir=CASE.parent, out_dir=out, integrator=scheme, time_step=float(h),
                     unchecked=True, verify=False)
        t, _, Y = _forces(out)
        e, worst = element_error(t, Y, tr, Yr, names, band, swings=swings)
        per = [float(f"{x:.2g}") for x in _per_window(t, Y, tr, Yr, names, band)]
        print(f"{a.variant} {scheme} h={float(h):.4g}{tag.replace('_', ' ')}: whole run {e:.3g} "
              f"({worst}); per 0.1 s {per}; CPU-s {time.process_time() - c0:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
