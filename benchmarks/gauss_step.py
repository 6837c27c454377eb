"""The Gauss followed map's cost per step on the 600 s fatigue case (NREL 5 MW, ``linear-gauss`` at 8e-4 s), and its
stage solve against one factorised at every step.

    python -m benchmarks.gauss_step [--steps 2000] [--repeat 3] [--exact] [--integrator linear-gauss-exp]
        [--time-step 1e-3] [--save FILE] [--against FILE]

From the case's start state (``TimeLoop.start``, unchecked: no probes), ``GaussFollowingMap.run`` over ``--steps``
steps with the run's loads at the steps and stage times, timed by ``time.process_time`` (best of ``--repeat``; the
first call compiles or loads the kernels and is not counted): µs a step, the refinements and factorisations
(``stats``). ``--exact``: the same steps with the solve factorised at every step (``refactor = -1``), and the largest
difference of the kept states and of the stage forces g, each over its largest. ``--save FILE``: the kept states and
forces into an ``.npz``; ``--against FILE``: their largest difference from such a file (another commit's kernel on
the same steps: a refactor's "within rounding"). ``--integrator``: the Gauss nodes'
other rule, ``linear-gauss-exp`` (the exponential collocation: the same steps, other matrices), ``--time-step`` its step.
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
    ap.add_argument("--save", default=None, help="the kept states and forces into this .npz")
    ap.add_argument("--against", default=None, help="their largest difference from this --save file")
    a = ap.parse_args(argv)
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


if __name__ == "__main__":
    raise SystemExit(main())
