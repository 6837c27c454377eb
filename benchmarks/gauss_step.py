"""The Gauss followed map's cost per step on the 600 s fatigue case (NREL 5 MW, ``linear-gauss`` at 8e-4 s), and its
stage solve against one factorised at every step.

    python -m benchmarks.gauss_step [--steps 2000] [--repeat 3] [--exact] [--integrator linear-gauss-exp]
        [--time-step 1e-3] [--no-spin-accelerations] [--save FILE] [--against FILE]

From the case's start state (``TimeLoop.start``, unchecked: no probes), ``GaussFollowingMap.run`` over ``--steps``
steps with the run's loads at the steps and stage times, timed by ``time.process_time`` (best of ``--repeat``; the
first call compiles or loads the kernels and is not counted): µs a step, the refinements and factorisations
(``stats``). ``--exact``: the same steps with the solve factorised at every step (``refactor = -1``), and the largest
difference of the kept states and of the stage forces g, each over its largest. ``--save FILE``: the kept states and
forces into an ``.npz``; ``--against FILE``: their largest difference from such a file (another commit's kernel on
the same steps: a refactor's "within rounding"). ``--integrator``: the Gauss nodes'
other rule, ``linear-gauss-exp`` (the exponential collocation: the same steps, other matrices), ``--time-step`` its step.
``--no-spin-accelerations``: the spin terms without their acceleration entries (``angle_follow.SpinSpeedTerms``), the
map as before issue 24's dM/dq finding: that term's cost a step.
"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain.yaml"
CASE = ROOT / "models" / "cases" / "nrel_fatigue_600s.yaml"


def main(argv=None) -> int:
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.loop import TimeLoop
    from mjdrive.transient.probes import set_method

    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--exact", action="store_true", help="also against a solve factorised at every step")
    ap.add_argument("--integrator", default="linear-gauss", choices=("linear-gauss", "linear-gauss-exp"))
    ap.add_argument("--time-step", type=float, default=8e-4)
    ap.add_argument("--no-spin-accelerations", action="store_true")
    ap.add_argument("--save", default=None, help="the kept states and forces into this .npz")
    ap.add_argument("--against", default=None, help="their largest difference from this --save file")
    a = ap.parse_args(argv)
    if a.no_spin_accelerations:
        import functools

        from mjdrive.transient import angle_follow, linear_map

        linear_map.SpinSpeedTerms = functools.partial(angle_follow.SpinSpeedTerms, accelerations=False)
    run_mod = importlib.import_module("mjdrive.transient.run")
    case, cdir = load_case(CASE)
    case = case.with_options(duration=1.0)
    p = run_mod.prepare(load_model(MODEL), case, cdir, integrator=a.integrator, time_step=a.time_step, unchecked=True)
    set_method(p.cdt.model, p.step.dt, p.step.scheme)
    loop = TimeLoop(p, 10, None)
    loop.start()
    ls = loop.stepper.stepper
    gm, h = ls.map, ls.h
    sub = loop.sub
    n = max(sub, a.steps // sub * sub)
    t = h * np.arange(n + 1)
    F = loop.loads(t)
    keep = np.arange(sub, n + 1, sub)
    ts = gm.stage_times(t)
    Fs = loop.loads(ts.ravel()).reshape(ts.shape + (F.shape[1],))
    w0 = ls.w.copy()

    def timed(label: str):
        gm.run(w0, F, keep, t, Fs)  # compiled or loaded from the cache
        best = np.inf
        for _ in range(a.repeat):
            c = time.process_time()
            W, G = gm.run(w0, F, keep, t, Fs)
            best = min(best, time.process_time() - c)
        print(f"{label}: {1e6 * best / n:.1f} us a step over {n} steps (best of {a.repeat}); refinements "
              f"{gm.stats[0]}, factorisations {gm.stats[1]}")
        return W, G

    W, G = timed(f"refactorised at {gm.refactor:g} rad")
    _spin_cost(gm)
    if a.save:
        np.savez(a.save, W=W, G=G, stats=gm.stats)
    if a.against:
        ref = np.load(a.against)
        print(f"against {a.against}: states {np.abs(W - ref['W']).max() / np.abs(ref['W']).max():.3g}, forces "
              f"{np.abs(G - ref['G']).max() / np.abs(ref['G']).max():.3g} of their largest (identical: "
              f"{np.array_equal(W, ref['W'])}, {np.array_equal(G, ref['G'])}); counts {ref['stats']} there")
    if a.exact:
        gm._step, gm.refactor = None, -1.0
        Wx, Gx = timed("factorised at every step")
        print(f"difference: states {np.abs(W - Wx).max() / np.abs(Wx).max():.3g}, stage forces g "
              f"{np.abs(G - Gx).max() / np.abs(Gx).max():.3g} of their largest")
    return 0


def _spin_cost(gm, n: int = 20000) -> None:
    """The spin terms' evaluation a step (``angle_follow._spin_at``: x from the state, the entries at the angles, the
    force) on its own, best of 5 runs of n calls at successive step times."""
    import numba

    from mjdrive.transient.angle_follow import _spin_at

    sp = gm.spin
    if not len(sp.value):
        print("spin terms: none")
        return

    @numba.njit
    def calls(f, spin, wr, wi, delta, dvs, svals, n, h):
        for k in range(n):
            _spin_at(f, spin, wr, wi, delta, dvs, svals, k * h)

    nw = sp.Or.shape[1]
    rng = np.random.default_rng(0)
    wr, wi = rng.normal(size=nw) * 1e-9, rng.normal(size=nw) * 1e-9
    args = (np.zeros(len(gm.spin_terms.rows)), sp, wr, wi, np.zeros(len(sp.p0)), np.empty(sp.Or.shape[0] + len(sp.ai)),
            np.empty(len(sp.value)))
    calls(*args, 10, gm.h)
    best = np.inf
    for _ in range(5):
        c = time.process_time()
        calls(*args, n, gm.h)
        best = min(best, time.process_time() - c)
    print(f"spin terms ({len(sp.value)} entries, {len(sp.ai)} accelerated spins): {1e6 * best / n:.2f} us a step "
          f"for their evaluation (_spin_at)")


if __name__ == "__main__":
    raise SystemExit(main())
