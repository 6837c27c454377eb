"""The core's metric-solve tolerance against cost and in-band error (the choice of core.CORE_SOLVE_TOLERANCE).

    python -m benchmarks.solve_tolerance [--model nrel] [--band 100] [--duration 1.0]

MuJoCo 4.0's ``discrete`` substep solves M + h'D + h'^2 K by conjugate gradients to ``opt.tolerance``; the stiff
out-of-band modes cost the iterations. The seed grid-fault case on the model (``benchmarks.transient_perf``'s
set-up) runs with the midpoint rule at its chosen step, the metric solved to each tolerance, against RK4 at
2.5e-6 s; printed: CPU-s per DOF per simulated second and the in-band error (transient_perf's metric). The
probes run with the same tolerance: where the solve's error breaks the bounds they choose a smaller step, or
none.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
from pathlib import Path

from threadpoolctl import threadpool_limits

from benchmarks.transient_perf import MODELS, ROOT, case_for, channel_matrix, error
from mjdrive.description.loader import load_model
from mjdrive.transient import RunError, load_run, run_case

TOLERANCES = (1e-8, 1e-6, 1e-5, 1e-4)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="nrel", choices=sorted(MODELS))
    ap.add_argument("--band", type=float, default=100.0)
    ap.add_argument("--duration", type=float, default=1.0)
    a = ap.parse_args(argv)
    threadpool_limits(1, "blas")
    core = importlib.import_module("mjdrive.transient.core")
    label, model, level = MODELS[a.model]
    dt = load_model(ROOT / "models" / f"{model}.yaml")
    case = case_for(a.duration, a.band, level)
    cases = ROOT / "models" / "cases"
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_tol_"))
    run_case(dt, case, case_dir=cases, out_dir=tmp / "ref", integrator="rk4", time_step=2.5e-6, unchecked=True)
    t_ref, ch = load_run(tmp / "ref")
    names = [n for n in ch if n.startswith(("mesh/", "bearing/"))]
    Y_ref = channel_matrix(ch, names)
    print(f"{label}, {a.band:g} Hz band, {a.duration:g} s seed grid fault; reference RK4 at 2.5e-6 s")
    print(f"{'tolerance':>10s} {'h [s]':>9s} {'CPU-s/DOF/s':>12s} {'in-band error':>14s}")
    for tol in TOLERANCES:
        core.CORE_SOLVE_TOLERANCE = tol  # read by core.use_core at every (re)setting of the model
        try:
            r = run_case(dt, case, case_dir=cases, out_dir=tmp / f"tol{tol:g}", integrator="midpoint")
        except RunError as exc:  # the probes see the solve's error: no step of the scheme passes
            print(f"{tol:10.0e} {'-':>9s} {'-':>12s} {'-':>14s}  ({exc})", flush=True)
            continue
        t, c = load_run(tmp / f"tol{tol:g}")
        print(f"{tol:10.0e} {r.step.dt:9.3g} {r.cpu_s_per_dof_per_sim_s:12.4g} "
              f"{error(t, channel_matrix(c, names), t_ref, Y_ref, names, a.band):14.3g}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
