"""The route named for issue 24's 1.5 kHz speed target, measured: the Gauss followed map on a reduced basis, the 3-stage
rule at twice the step, and what a step of the shipped map is made of.

    python -m benchmarks.reduced_basis [--duration 0.3] [--cutoffs 3000,4500,6000,10000] [--repeat 3]

NREL 5 MW, ``models/cases/nrel_grid_fault.yaml`` at the 1.5 kHz band with 6 kHz output (the shipped choice there:
``linear-gauss`` at 8.333e-5 s, two steps a sample), from the case's start state (``TimeLoop.start``, unchecked: no
probes), ``GaussFollowingMap.run`` over ``--duration`` s with the run's loads at the steps and stage times, all in one
process, side by side:

- *full*: the shipped map (2 stages) at the run's step, and at a quarter of it (the reference of the differences);
- *reduced at f_c*: the roots above f_c held at their quasi-static response (w = -B u / s: the static correction, in the
  stage rows' response to the loads and to the stage forces g, so the stage solve keeps their compliance, and in the
  kept displacements), the others stepped as before, so the state has fewer roots;
- *3 stages*: the 3-stage rule (order 6, frequency error about (omega h)^6 / 100800: 1.35e-4 at 1500 Hz at 1.667e-4
  s, where the 2-stage rule's 0.724 % there, 0.696 % at the highest in-band mode, fails the 0.5 % bound) at twice the
  step, full and reduced, and the 2-stage rule at that step beside them (what its errors are where the bound refuses
  it);
- *the spin speed terms' part of the step*: the full map at the run's step without them (``lm.spin_terms`` None; its
  difference from the reference is then the equations' own, ``docs/transient.md``); the full map again last, to show the
  timing's noise.

Printed: the block coordinates stepped (the rigid block's and the roots'), µs a step (process time of ``run`` alone,
the loads evaluated before it; best of ``--repeat``; the first call compiles or loads the kernels and is not counted;
one BLAS thread, as a run), that as CPU-s per DOF per simulated second (247 DOFs: the map's stepping alone, less than a
run's loop, which also evaluates the loads and records; the target 0.003 is for the whole process), the refinements and
factorisations, and the largest difference of the kept displacements from the reference as a share of each DOF's
range over the run (DOFs above 1e-6 of the largest range; a proxy of the run's error, not the contract's
element-scaled metric). ``--duration`` is rounded to whole output samples. Study code, not a scheme: the truncated
roots' static part is in the stage rows' response to the loads, F0 and g only, not to the spin speed terms' force (it
reaches the stepped roots alone), nor in the kept states' own g and accelerations and the spin force at a step's start,
which see it only through the outputs' correction.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain.yaml"
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"
BAND_HZ, OUTPUT_HZ = 1500.0, 6000.0
TARGET = 0.003  # CPU-s per DOF per simulated second, the whole process (issue 24)


def reduced(lm, cutoff_hz: float):
    """A shallow copy of the block-form equations ``lm`` (``LinearEquations``, followed) with only the roots below
    ``cutoff_hz`` (and the rigid block) as states; ``static`` the truncated roots' quasi-static displacement per unit
    generalised force (nv, nv), ``cols`` the kept block coordinates, ``truncated`` the others and ``per_force`` their
    w per unit force."""
    r = lm.r
    keep = np.abs(lm.s) < 2 * np.pi * cutoff_hz
    out = copy.copy(lm)
    out.cols = np.concatenate([np.arange(r), r + np.flatnonzero(keep)])
    out.truncated = r + np.flatnonzero(~keep)
    out.per_force = (-1.0 / lm.s[~keep])[:, None] * lm.B_w[out.truncated]
    out.s = lm.s[keep]
    out.P_out, out.P_inv, out.B_w = lm.P_out[:, out.cols], lm.P_inv[out.cols], lm.B_w[out.cols]
    out.MQ, out.MV, out.MA = lm.MQ[:, out.cols], lm.MV[:, out.cols], lm.MA[:, out.cols]
    out.static = np.real(lm.MQ[:, out.truncated] @ out.per_force)
    return out


def reduced_map(lm_r, lm, h: float, stages: int):
    """``GaussFollowingMap`` of the reduced equations ``lm_r`` whose stage rows' response to the stage forces (loads,
    F0, g) holds the truncated roots' static part (on each stage's own force), taken from the full ``lm``."""
    from mjdrive.transient.gauss_follow import GaussFollowingMap

    gm = GaussFollowingMap(lm_r, h, stages=stages)
    dofs, nr = gm.tt.dofs, gm.nr
    Ox = np.vstack([lm.MQ[dofs], lm.MV[dofs], lm.MA[dofs][gm.ac]])
    D = np.real(Ox[:, lm_r.truncated] @ lm_r.per_force)
    for i in range(stages):
        gm.OxQB[i][i] = gm.OxQB[i][i] + D
    Minv = lm.Minv[np.ix_(dofs, dofs)][gm.ac]
    gm.Z = np.array([np.hstack([gm.OxQB[i][j][:, dofs] + (np.vstack([np.zeros((2 * nr, nr)), Minv]) if i == j else 0.0)
                                for j in range(stages)]) for i in range(stages)])
    return gm


def timed(gm, w0, loop, h: float, duration: float, repeat: int):
    """(µs a step, the displacements (samples, nv) kept at the output samples, stats) of ``gm`` over ``duration`` from
    w0."""
    n = int(round(duration / h))
    t = h * np.arange(n + 1)
    F = loop.loads(t)
    sub = int(round(1.0 / (OUTPUT_HZ * h)))
    keep = np.arange(0, n + 1, sub)
    ts = gm.stage_times(t)
    Fs = loop.loads(ts.ravel()).reshape(ts.shape + (F.shape[1],))
    gm.run(w0, F[:sub + 1], np.array([0, sub]), t[:sub + 1], Fs[:sub])  # compiled or loaded from the cache
    best = np.inf
    for _ in range(repeat):
        c = time.process_time()
        W, G = gm.run(w0, F, keep, t, Fs)
        best = min(best, time.process_time() - c)
    lm = gm.lm
    E = np.real(W @ lm.MQ.T)
    static = getattr(lm, "static", None)
    if static is not None:
        E = E + (F[keep] + G + lm.F0) @ static.T
    return 1e6 * best / n, E, gm.stats.copy()


def main(argv=None) -> int:
    from threadpoolctl import threadpool_limits

    from mjdrive.transient.run import BLAS_THREADS

    with threadpool_limits(BLAS_THREADS, user_api="blas"):  # as a run (``run_case``)
        return _main(argv)


def _main(argv=None) -> int:
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.gauss_follow import GaussFollowingMap
    from mjdrive.transient.loop import TimeLoop
    from mjdrive.transient.probes import set_method

    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=0.3)
    ap.add_argument("--cutoffs", default="3000,4500,6000,10000")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    cutoffs = [float(x) for x in a.cutoffs.split(",") if x]
    a.duration = max(1, round(a.duration * OUTPUT_HZ)) / OUTPUT_HZ
    run_mod = importlib.import_module("mjdrive.transient.run")
    case, cdir = load_case(CASE)
    case = case.with_options(duration=max(a.duration, 0.4), bandwidth_hz=BAND_HZ, output_rate_hz=OUTPUT_HZ)
    h = 1.0 / (2 * OUTPUT_HZ)
    p = run_mod.prepare(load_model(MODEL), case, cdir, integrator="linear-gauss", time_step=h, unchecked=True)
    set_method(p.cdt.model, p.step.dt, p.step.scheme)
    loop = TimeLoop(p, 10, None)
    loop.start()
    ls = loop.stepper.stepper
    lm, w0 = ls.map.lm, ls.w.copy()
    nv = p.cdt.model.nv
    f = np.abs(lm.s) / (2 * np.pi)
    print(f"NREL 5 MW, {nv} DOFs, {lm.r} rigid + {len(lm.s)} roots (one of each pair), {int(np.sum(f < BAND_HZ))} "
          f"below {BAND_HZ:g} Hz, the stiffest {f.max():.0f} Hz; {a.duration} s of the grid fault from its start, "
          f"output {OUTPUT_HZ:g} Hz; budget of the target {TARGET * nv:.3f} CPU-s per simulated second = "
          f"{1e6 * TARGET * nv * h:.1f} us a step at {h:.4g} s, {2e6 * TARGET * nv * h:.1f} at {2 * h:.4g} s")
    rows = [("reference: full, 2 stages", None, 2, h / 4)]
    rows += [("full, 2 stages", None, 2, h), ("full, 3 stages", None, 3, 2 * h),
             ("full, 2 stages at twice the step", None, 2, 2 * h)]
    rows += [(f"reduced at {fc:g} Hz, {st} stages", fc, st, hh) for fc in cutoffs for st, hh in ((2, h), (3, 2 * h))]
    out, ref = [], None
    for label, fc, st, hh in rows:
        lmx = lm if fc is None else reduced(lm, fc)
        gm = GaussFollowingMap(lmx, hh, stages=st) if fc is None else reduced_map(lmx, lm, hh, st)
        us, E, stats = timed(gm, w0 if fc is None else w0[lmx.cols], loop, hh, a.duration, a.repeat)
        ref = E if ref is None else ref
        out.append((label, len(lmx.cols) if fc is not None else lm.r + len(lm.s), hh, us, E, stats))
    nospin = copy.copy(lm)
    nospin.spin_terms = None
    us, E, stats = timed(GaussFollowingMap(nospin, h), w0, loop, h, a.duration, a.repeat)
    out.append(("full, 2 stages, no spin speed terms", lm.r + len(lm.s), h, us, E, stats))
    us, E, stats = timed(GaussFollowingMap(lm, h), w0, loop, h, a.duration, a.repeat)
    out.append(("full, 2 stages (again: the timing's noise)", lm.r + len(lm.s), h, us, E, stats))
    span = np.abs(ref - ref.mean(axis=0)).max(axis=0)
    big = span > 1e-6 * span.max()
    for label, nw, hh, us, E, stats in out:
        diff = f"{(np.abs(E - ref).max(axis=0)[big] / span[big]).max():.3g}"
        print(f"{label:42s} coordinates {nw:3d}  h {hh:.4g} s  {us:7.1f} us a step  "
              f"stepping {us / (1e6 * hh * nv):.5f} CPU-s/DOF/s  refinements {stats[0] / round(a.duration / hh):.2f} "
              f"a step, factorisations {stats[1]}  displacements {diff} of their range")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
