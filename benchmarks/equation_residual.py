"""Issue 24, b1500_long: the followed equations' residual after the NREL grid fault, term by term, and which term,
put into a replay, takes the drift away.

    python -m benchmarks.equation_residual [--variant b1500_long] [--until 0.6] [--every 3] [--replay all,mass,...]
        [--keep DIR] [--stages 2] [--h 8.333333333333333e-05]

1. MuJoCo's RK4 of the plain NREL 5 MW model (``benchmarks.contract_audit`` variant, default b1500_long) at 1.389e-5 s
   from the run's start state, the turning coefficients refreshed at every step (as the audit's reference); its state
   (q, v) every ``--every`` steps.
2. At each of those states: MuJoCo's qacc a_MJ (``mj_forward``, the loads applied) against the followed equations'
   a_lin (``LinearEquations.following``, with the spin speed terms, as ``benchmarks.excitation_terms``). The residual
   force the linear model would need to move as MuJoCo does along MuJoCo's trajectory, dF = M(phi) (a_MJ - a_lin)
   (M(phi): MuJoCo's mass at the start pose turned to the angles reached, the linear model's mass), split as
   - ``mass``: (M(phi) - M(q)) a_MJ, the mass matrix's dependence on the displacements (dM/dq x accelerations);
   - ``force``: the rest, M(q) a_MJ - M(phi) a_lin (stiffness, velocity terms, loads);
   printed as the largest |dF| per 0.1 s (and its DOF) and the in-band part (low-passed at the band edge).
3. ``--replay``: the scheme (linear-gauss at ``--h``, unchecked) run again with that term added to its loads
   (interpolated cubically between the states), measured against the audit's RK4 reference (``--keep``/rk4; run when
   absent) as ``benchmarks.audit_schemes`` does: the whole-run error and per 0.1 s. ``none`` is the run as it is.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline

from benchmarks.contract_audit import CASE, MODEL, _forces, _per_window, _step, case_of
from mjdrive.description.loader import load_model
from mjdrive.transient import inputs, run_case
from mjdrive.transient.angle_follow import FollowingMap
from mjdrive.transient.core import MujocoStepper
from mjdrive.transient.inputs import Loads
from mjdrive.transient.linear_map import LinearEquations, LinearMap
from mjdrive.transient.loop import initial_state
from mjdrive.transient.probes import element_error, element_swings, lowpass, model_state, set_method
from mjdrive.transient.run import prepare
from mjdrive.transient.schemes import reference

H_REF = 1.3888888888888888e-05


def trajectory(cdt, q0, v0, loads, h: float, until: float, every: int):
    """(t, Q, V) of MuJoCo's RK4 at h every ``every`` steps up to ``until``."""
    m = cdt.model
    d = mujoco.MjData(m)
    n = int(round(until / h))
    Q, V = np.empty((n + 1, m.nv)), np.empty((n + 1, m.nv))
    with model_state(m):
        set_method(m, h, reference())
        d.qpos[:], d.qvel[:] = q0, v0
        cdt.refresh(d)
        MujocoStepper(m, d, h, refresh=cdt.refresh).run(Q, V, loads((np.arange(n) + 0.5) * h))
    k = np.arange(0, n + 1, every)
    return k * h, Q[k], V[k]


def residuals(cdt, lm, q0, v0, t, Q, V, loads):
    """(dF total, dF mass) (k, nv): module docstring, 2."""
    m = cdt.model
    d = mujoco.MjData(m)
    lf = lm.following()
    fm = FollowingMap(lf, 1e-5, LinearMap(lf, 1e-5))
    M, Ms = np.zeros((m.nv, m.nv)), np.zeros((m.nv, m.nv))
    tot, mass = np.empty_like(Q), np.empty_like(Q)
    Fs = loads(t)
    for k, (tk, q, v, f) in enumerate(zip(t, Q, V, Fs)):
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q, v, f
        cdt.refresh(d)
        mujoco.mj_forward(m, d)
        a_mj = d.qacc.copy()
        mujoco.mj_fullM(m, d, M)
        qs = q0 + v0 * tk
        qs[lm.turning] = q[lm.turning]
        d.qpos[:] = qs
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fullM(m, d, Ms)
        w = lf.to_w(q, v, tk)
        F = f + fm.spin_force(w, tk)
        F[fm.tt.dofs] += fm.first(w, tk, F)
        a = lf.states(w[None], np.array([tk]), F[None])[2][0]
        tot[k] = Ms @ (a_mj - a)
        mass[k] = (Ms - M) @ a_mj
    return tot, mass


def _report(name, t, R, labels, band, rate):
    low = lowpass(R, rate, band)
    parts = []
    for t0 in np.arange(0.0, t[-1] - 1e-9, 0.1):
        s = (t >= t0) & (t < t0 + 0.1)
        i, j = np.unravel_index(np.argmax(np.abs(R[s])), R[s].shape)
        parts.append(f"{np.abs(R[s]).max():.3g} ({labels[j]}) in band {np.abs(low[s]).max():.3g}")
    print(f"{name}: " + "; ".join(parts), flush=True)


def replay(dm, case, root: Path, name: str, spline, scheme: str, h: float, tr, names, Yr, swings, band):
    out = root / f"replay_{name}"
    orig = Loads.__call__
    if spline is not None:
        def patched(self, tt):
            u = orig(self, tt)
            tt = np.asarray(tt, float)
            inside = (tt >= spline.x[0]) & (tt <= spline.x[-1])
            u[inside] += spline(tt[inside])
            return u
        inputs.Loads.__call__ = patched
    try:
        c0 = time.process_time()
        run_case(dm, case, case_dir=CASE.parent, out_dir=out, integrator=scheme, time_step=h, unchecked=True,
                 verify=False)
    finally:
        inputs.Loads.__call__ = orig
    t, _, Y = _forces(out)
    e, worst = element_error(t, Y, tr, Yr, names, band, swings=swings)
    per = [float(f"{x:.2g}") for x in _per_window(t, Y, tr, Yr, names, band)]
    print(f"replay {name} ({scheme} h={h:.4g}): whole run {e:.3g} ({worst}); per 0.1 s {per}; "
          f"CPU-s {time.process_time() - c0:.1f}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="b1500_long")
    ap.add_argument("--until", type=float, default=None)
    ap.add_argument("--every", type=int, default=3)
    ap.add_argument("--replay", default="none,all,mass,force")
    ap.add_argument("--scheme", default="linear-gauss")
    ap.add_argument("--h", type=float, default=8.333333333333333e-05)
    ap.add_argument("--keep", type=Path, default=Path("/tmp/mjdrive_equation_residual"))
    a = ap.parse_args(argv)
    case = case_of(a.variant)
    until = a.until or case.duration
    dm = load_model(MODEL)
    h = _step(case, H_REF)
    p = prepare(dm, case, CASE.parent, integrator="rk4", time_step=h, unchecked=True)
    cdt = p.cdt
    loads = Loads(cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, case.duration)
    q0, v0 = initial_state(cdt, p.generator, p.qvel0, loads, 0.0)
    c0 = time.process_time()
    t, Q, V = trajectory(cdt, q0, v0, loads, h, until, a.every)
    lm = LinearEquations(cdt, q0, v0)
    tot, mass = residuals(cdt, lm, q0, v0, t, Q, V, loads)
    print(f"{len(t)} states, CPU-s {time.process_time() - c0:.1f}; the residual force dF (N or N m), largest per 0.1 s",
          flush=True)
    rate, band, labels = 1.0 / (t[1] - t[0]), case.bandwidth_hz, cdt.dof_labels
    terms = {"all": tot, "mass": mass, "force": tot - mass}
    for k, R in terms.items():
        _report(k, t, R, labels, band, rate)
    ref = a.keep / "rk4"
    if not (ref / "run.json").exists():
        run_case(dm, case, case_dir=CASE.parent, out_dir=ref, integrator="rk4", time_step=H_REF, unchecked=True,
                 verify=False, refresh_every=1)
    tr, names, Yr = _forces(ref)
    swings = element_swings(lowpass(Yr, 1.0 / (tr[1] - tr[0]), band), names)
    for name in a.replay.split(","):
        spline = None if name == "none" else CubicSpline(t, terms[name], axis=0)
        replay(dm, case, a.keep, name, spline, a.scheme, a.h, tr, names, Yr, swings, band)
    return 0


if __name__ == "__main__":
    sys.exit(main())
