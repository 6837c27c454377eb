"""The summary's quasi-static references with the rigid-body basis reused across poses, against the tolerance before
and against every pose's own eigenproblem (``analysis.steady.RIGID_REUSE_RTOL``, the review's F3 of 51ccf01).

    python -m benchmarks.static_reuse

Each shipped model and case below runs three times at one step (the first run's choice, then taken unchecked), without
shadow windows: ``RIGID_REUSE_RTOL`` at 1e-8 (main), 1e-10 (before 51ccf01) and 0 (no reuse: each peak's pose solved
through its own eigenproblem). Printed per case: the largest difference of a channel's quasi-static reference at its
peak (summary.json ``static_at_time_of_max``) over that channel's largest |x|, among the channels whose largest |x| is
at least ``FLOOR`` of the largest of their unit (a channel at roundoff zero, such as a sun bearing's side force of
4.7e-9 N on the MW three-stage drive train, has a roundoff-zero reference either way).
"""

from __future__ import annotations

import importlib
import json
import sys
import tempfile
from pathlib import Path

from mjdrive.description.case import load_case
from mjdrive.description.loader import load_model
from mjdrive.transient.run import run_case

ROOT = Path(__file__).resolve().parents[1]
# (model, case, duration (None: the case's))
ITEMS = (("lin_parker_1999_n4", "carrier_spin_60rpm", None), ("flexible_pinion_stage", "flexible_pinion_1500rpm", 0.2),
         ("mw_three_stage_drivetrain", "seed_grid_fault", 0.3), ("seed_two_stage_gearbox", "seed_grid_fault", None),
         ("nrel_5mw_drivetrain_excited", "nrel_grid_fault", None), ("nrel_5mw_drivetrain", "nrel_grid_fault", None))
TOLERANCES = (1e-8, 1e-10, 0.0)
FLOOR = 1e-6


def summaries(model: str, case: str, duration: float | None) -> tuple[tuple[str, float], dict[float, dict]]:
    """((scheme, step), {tolerance: summary.json channels}) of the case's runs at each of ``TOLERANCES``."""
    steady = importlib.import_module("mjdrive.analysis.steady")
    c, d = load_case(ROOT / "models" / "cases" / f"{case}.yaml")
    if duration:
        c = c.model_copy(update={"duration": duration})
    dm = load_model(ROOT / "models" / f"{model}.yaml")
    out, step, kept = {}, None, steady.RIGID_REUSE_RTOL
    try:
        for tol in TOLERANCES:
            steady.RIGID_REUSE_RTOL = tol
            with tempfile.TemporaryDirectory() as tmp:
                kw = {} if step is None else dict(integrator=step[0], time_step=step[1], unchecked=True)
                r = run_case(dm, c, case_dir=d, out_dir=tmp, verify=False, **kw)
                step = (r.step.integrator, r.step.dt)
                out[tol] = json.loads((Path(tmp) / "summary.json").read_text())["channels"]
    finally:
        steady.RIGID_REUSE_RTOL = kept
    return step, out


def largest_difference(base: dict, other: dict) -> tuple[float, str, int]:
    """(largest |reference - other's| / the channel's largest |x|, its channel, channels judged)."""
    top: dict[str, float] = {}
    for n, a in base.items():
        u = n.rsplit("_", 1)[-1]
        top[u] = max(top.get(u, 0.0), a.get("max_abs", 0.0))
    judged = [n for n, a in base.items() if a.get("static_at_time_of_max") is not None
              and other[n].get("static_at_time_of_max") is not None
              and a["max_abs"] >= FLOOR * top[n.rsplit("_", 1)[-1]]]
    d, worst = max(((abs(base[n]["static_at_time_of_max"] - other[n]["static_at_time_of_max"]) / base[n]["max_abs"], n)
                    for n in judged), default=(0.0, ""))
    return d, worst, len(judged)


def main(argv=None) -> int:
    for model, case, duration in ITEMS:
        (scheme, h), out = summaries(model, case, duration)
        parts = []
        for tol in TOLERANCES[1:]:
            d, worst, n = largest_difference(out[TOLERANCES[0]], out[tol])
            parts.append(f"against {tol:g}: {d:.3g} ({worst})")
        print(f"{model} / {case}: {scheme} at {h:.4g} s, {n} references judged; " + "; ".join(parts), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
