"""The rolling bearings' laws as local forces in the followed map (`mjdrive/transient/bearing_forces.py`) on the NREL
5 MW rolling model at rated: its cost per step side by side with the tangent springs' followed map in one process,
the laws' evaluations per step, and its element-scaled in-band error against MuJoCo's RK4 with the laws in the
callback over a short window from the loaded start at two steps (the trapezoidal rule's order).

    python -m benchmarks.bearing_laws_local [--steps 2000] [--window 0.01]

The whole run (probes, loop, shadow windows) is `mjdrive simulate models/nrel_5mw_drivetrain_rolling.yaml --case
CASE --integrator linear-followed` (docs/rolling_bearings.md section 7).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import mjdrive as md
from mjdrive.description.case import LoadCase
from mjdrive.io.yaml import read_yaml_file
from mjdrive.transient.angle_follow import FollowingMap
from mjdrive.transient.gauss_follow import GaussFollowingMap
from mjdrive.transient.inputs import Loads
from mjdrive.transient.linear_map import LinearEquations, LinearMap, loaded_equations
from mjdrive.transient.loop import initial_state
from mjdrive.transient.probes import element_error, model_state, set_method
from mjdrive.transient.run import prepare

ROOT = Path(__file__).resolve().parents[1]


def _setup():
    dt = md.load_model(ROOT / "models" / "nrel_5mw_drivetrain_rolling.yaml")
    spec = read_yaml_file(ROOT / "models" / "cases" / "nrel_rated_10s.yaml")
    spec["duration"] = 1.0
    case = LoadCase.model_validate(spec)
    p = prepare(dt, case, ROOT / "models" / "cases", integrator="rk4", time_step=1.724e-5, unchecked=True)
    loads = Loads(p.cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, case.duration)
    q0, v0 = initial_state(p.cdt, p.generator, p.qvel0, loads, 0.0)
    return p.cdt, loads, q0, v0


def _map(lm, h, q0, v0, loads, n, every, gauss=False):
    """(W at every ``every`` step, CPU-s, the laws' counts) of n steps of the followed map (``gauss``: the 2-stage
    Gauss-Legendre one) from the loaded start."""
    fm = GaussFollowingMap(lm, h) if gauss else FollowingMap(lm, h, LinearMap(lm, h))
    t = h * np.arange(n + 1)
    F = loads(t)

    def run(m):
        if not gauss:
            return fm.run(lm.to_w(q0, v0, 0.0), F[:m + 1], np.arange(0, m + 1, every if m > 2 else 1), t[:m + 1])[0]
        ts = fm.stage_times(t[:m + 1])
        Fs = loads(ts.ravel()).reshape(ts.shape + (F.shape[1],))
        return fm.run(lm.to_w(q0, v0, 0.0), F[:m + 1], np.arange(0, m + 1, every if m > 2 else 1), t[:m + 1], Fs)[0]

    run(2)  # compiled before the clock
    fm.laws.stats[:] = 0
    c = time.process_time()
    W = run(n)
    return W, time.process_time() - c, fm.laws.stats.copy()


def _rk4_forces(cdt, loads, q0, v0, h, n, every, forces):
    import mujoco

    from mjdrive.transient.core import MujocoStepper
    from mjdrive.transient.schemes import reference

    m, d = cdt.model, mujoco.MjData(cdt.model)
    with model_state(m), cdt.nonlinear_bearings:
        set_method(m, h, reference())
        d.qpos[:], d.qvel[:] = q0, v0
        cdt.refresh(d)
        st = MujocoStepper(m, d, h, refresh=cdt.refresh)
        Q, V = np.empty((n + 1, m.nv)), np.empty((n + 1, m.nv))
        st.run(Q, V, loads((np.arange(n) + 0.5) * h))
    return forces(Q[::every])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000, help="steps of the cost comparison")
    ap.add_argument("--window", type=float, default=0.01, help="length of the error window [s]")
    ap.add_argument("--gauss-step", type=float, default=5e-4 / 24, help="the Gauss map's step [s]")
    a = ap.parse_args()
    cdt, loads, q0, v0 = _setup()
    nl = cdt.nonlinear_bearings
    h = 9.803921568627451e-06  # the step the chooser proves for the rated case (run.json)
    laws = loaded_equations(cdt, q0, v0).with_laws()
    tangent = LinearEquations(cdt, q0, v0).following()
    for name, lm, hh, gauss in (("trapezoidal, laws as local forces", laws, h, False),
                                ("trapezoidal, tangent springs", tangent, h, False),
                                ("Gauss, laws as local forces", laws, a.gauss_step, True),
                                ("Gauss, tangent springs", tangent, a.gauss_step, True)):
        _, cpu, stats = _map(lm, hh, q0, v0, loads, a.steps, 100, gauss)
        print(f"{name}: {1e6 * cpu / a.steps:.0f} us a step at h = {hh:.4g} s over {len(lm.turning_parts.dofs)} DOFs; "
              f"law evaluations {stats[0] / a.steps:.2f}, tangents {stats[1] / a.steps:.4f} a step, "
              f"not converged {stats[2]}", flush=True)
    rate = 1.0 / 5e-4
    n_out = int(round(a.window * rate))
    t = np.arange(n_out + 1) / rate
    names = [f"bearing/{b}/F{c}_N" for b in nl.laws for c in "xyz"]

    def forces(Q):
        F = nl.block_loads(Q)
        return np.column_stack([F[b][:, i] for b in nl.laws for i in range(3)])

    h_ref = 5e-4 / 200
    ref = _rk4_forces(cdt, loads, q0, v0, h_ref, n_out * 200, 200, forces)
    for gauss, steps in ((False, (24, 48)), (True, (12, 24))):
        for per in steps:
            hh = 5e-4 / per
            W, _, _ = _map(laws, hh, q0, v0, loads, n_out * per, per, gauss)
            err = element_error(t, forces(laws.physical(W, t)[0]), t, ref, names, 1500.0)[0]
            print(f"{'Gauss' if gauss else 'trapezoidal'} h = {hh:.4g} s: element-scaled in-band error of the bearing "
                  f"forces against RK4 at {h_ref:.3g} s with the laws over {a.window:g} s from the loaded start: {err:.3g}",
                  flush=True)


if __name__ == "__main__":
    main()
