"""The per-step gear-excitation hook's cost (``MeshExcitation.update``, compiled ``excitation._update``) on the excited
NREL 5 MW model against its vectorised numpy form (tests/test_excitation.py ``_numpy_update``, the formulas it was
before) and an explicit ``mj_step`` of the same model, per call, CPU time.

    python -m benchmarks.excitation_hook [--calls 3000]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import mujoco

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--calls", type=int, default=3000)
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "tests"))
    from test_excitation import _numpy_update

    from mjdrive.description.loader import load_model
    from mjdrive.mjcf import build
    from mjdrive.transient.excitation import MeshExcitation

    dt = load_model(ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml")
    cdt = build(dt)
    ex = MeshExcitation(cdt, dt)
    m, d = cdt.model, mujoco.MjData(cdt.model)
    mujoco.mj_forward(m, d)
    ahead, span = 3.3e-6, 6.6e-6
    ex.update(m, d, ahead, span)  # compiled before the clock
    for _ in range(2):
        out = []
        for f in (lambda: ex.update(m, d, ahead, span), lambda: _numpy_update(ex, m, d, ahead, span),
                  lambda: mujoco.mj_step(m, d)):
            c = time.process_time()
            for _ in range(a.calls):
                f()
            out.append((time.process_time() - c) / a.calls * 1e6)
        print(f"{len(ex)} excited terms: update (compiled) {out[0]:.1f} us a call, its numpy form {out[1]:.1f} us, "
              f"mj_step (integrator {int(m.opt.integrator)}) {out[2]:.1f} us", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
