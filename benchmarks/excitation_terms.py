"""Term by term after the excited NREL grid fault (issue 24, item 5): where linear-local's equations differ from
MuJoCo's, at the states of MuJoCo's own trajectory.

    python -m benchmarks.excitation_terms [--model models/nrel_5mw_drivetrain_excited.yaml] [--h 4e-6]
        [--times 0.05,0.1,0.15,0.2,0.25,0.3,0.35]

MuJoCo's RK4 of the excited model (the run's ``MeshExcitation`` hook, its dead bands installed) from the case's start
state (``models/cases/nrel_grid_fault.yaml``) at ``--h``; at each of ``--times``:

1. the bulk: MuJoCo's qacc of the model as compiled (mean stiffness, no dead band) at that state against the followed
   equations' (``LinearEquations.following``: the turning tendons and inertia at the angle reached; ``FollowingMap
   .first`` and ``spin_force``, ``LinearEquations.states``), as a force residual M(phi) a_lin - M(q) a_MuJoCo with the
   linear model's mass at the angles reached (``M(phi)``: MuJoCo's at the start pose turned to them), without and
   with the spin speed terms (``angle_follow.SpinSpeedTerms``); and with MuJoCo's own M(q) (what is left: the mass
   matrix's dependence on the displacements, which the linear model has not);
2. the local forces: the force linear-local's laws give each excited mesh at that state (``angle_follow._local_laws``
   and ``_local_coefficients`` over a step of zero length) against MuJoCo's tendon force with the excitation updated
   at the state (``MeshExcitation.update``, no look-ahead, no step mean);
3. once: the start-pose equations' in-band frequencies at 1.02 v0 against v0 (the gyroscopic terms of a speed change);
4. once: the mass matrix's dependence on the displacements (dM/dq_j at the start pose, central differences, every
   DOF but the spins): how many DOFs j and rows / columns it has (what following it implicitly would add to the
   followed map's solve) and the largest entries of e_j dM/dq_j at the state of the last time.

``--timing``: instead, the CPU time a step of linear-local's followed map takes (8000 steps at 1.25e-5 s from the
start state, twice each, alternating) with and without the spin speed terms, side by side in one process.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np

from mjdrive.description.case import load_case
from mjdrive.description.loader import load_model
from mjdrive.transient.angle_follow import FollowingMap, _local_coefficients, _local_laws
from mjdrive.transient.core import MujocoStepper
from mjdrive.transient.excitation import MeshExcitation
from mjdrive.transient.inputs import Loads
from mjdrive.transient.linear_map import LinearEquations, LinearMap
from mjdrive.transient.local_forces import LocalForces
from mjdrive.transient.loop import initial_state
from mjdrive.transient.probes import model_state, set_method
from mjdrive.transient.run import prepare
from mjdrive.transient.schemes import reference

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"


def _states(cdt, gears, q0, v0, loads, h: float, times) -> tuple[np.ndarray, np.ndarray]:
    """(Q, V) of MuJoCo's RK4 at h at ``times`` (the excitation's per-step hook, its step mean)."""
    m = cdt.model
    d = mujoco.MjData(m)
    refresh = cdt.refresh if cdt.has_rotating_coefficients() else None
    Q, V, t = [], [], 0.0
    with model_state(m):
        set_method(m, h, reference())
        d.qpos[:], d.qvel[:] = q0, v0
        if refresh is not None:
            refresh(d)
        st = MujocoStepper(m, d, h, refresh=refresh, before_step=gears.hook(0.5 * h, h))
        for tk in times:
            n = int(round((tk - t) / h))
            Qb, Vb = np.empty((n + 1, m.nv)), np.empty((n + 1, m.nv))
            st.run(Qb, Vb, loads(t + (np.arange(n) + 0.5) * h))
            t += n * h
            Q.append(Qb[-1].copy())
            V.append(Vb[-1].copy())
    return np.array(Q), np.array(V)


def _mass(cdt, d, q) -> np.ndarray:
    M = np.zeros((cdt.nv, cdt.nv))
    d.qpos[:] = q
    mujoco.mj_forward(cdt.model, d)
    mujoco.mj_fullM(cdt.model, d, M)
    return M


def _bulk(cdt, lm, maps, q0, v0, q, v, t, f) -> tuple[dict, str]:
    """The force residuals of the followed equations at (q, v, t) under f (module docstring, 1.)."""
    m, labels = cdt.model, cdt.dof_labels
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q, v, f
    cdt.refresh(d)
    mujoco.mj_forward(m, d)
    a_mj = d.qacc.copy()
    M = _mass(cdt, d, q)
    qs = q0 + v0 * t
    qs[lm.turning] = q[lm.turning]
    Ms = _mass(cdt, d, qs)
    out = {}
    for name, (lf, fm) in maps.items():
        w = lf.to_w(q, v, t)
        F = f + fm.spin_force(w, t)
        F[fm.tt.dofs] += fm.first(w, t, F)
        a = lf.states(w[None], np.array([t]), F[None])[2][0]
        out[name] = Ms @ a - M @ a_mj
        if name == "with":
            out["own M(q)"] = M @ a - M @ a_mj
    worst = {k: f"{np.abs(r).max():.3g} ({labels[int(np.argmax(np.abs(r)))]})" for k, r in out.items()}
    return worst, ""


def _local(cdt, gears, fm, lf, ll, q, v, t) -> float:
    """max |local force - MuJoCo's tendon force| over the excited meshes at (q, v, t) (module docstring, 2.)."""
    m = cdt.model
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q, v
    cdt.refresh(d)
    gears.update(m, d, ahead=0.0, span=0.0)
    mujoco.mj_forward(m, d)
    T = lf.tendons
    L, Ld = d.ten_length[T], d.ten_velocity[T]
    lo_m, hi_m = m.tendon_lengthspring[T, 0], m.tendon_lengthspring[T, 1]
    k_m, b_m = m.tendon_stiffness[T], m.tendon_damping[T]
    f_mj = np.where(L > hi_m, k_m * (L - hi_m), np.where(L < lo_m, k_m * (L - lo_m), 0.0)) + b_m * Ld
    loc, tt, nr = fm.local, fm.tt, fm.nr
    x = fm._outputs(ll.to_w(q, v, t))
    nl = len(loc.idx)
    ka, kb, lo, hi = (np.empty(nl) for _ in range(4))
    _local_laws(loc, x, t, 0.0, nr, ka, kb, lo, hi)
    Jl = tt.J(tt.q0a + tt.v0a * t + x[2 * nr:2 * nr + fm.na])[loc.idx]
    dd, dv = Jl @ (tt.q0R + x[:nr]), Jl @ x[nr:2 * nr]
    kk, off, bb = (np.zeros(len(tt.tendons)) for _ in range(3))
    _local_coefficients(loc, ka, kb, lo, hi, dd, dv, dd, kk, off, bb, np.empty(nl))
    return float(np.abs(kk[loc.idx] * dd - off[loc.idx] + bb[loc.idx] * dv - f_mj).max())


def _timing(cdt, gears, lm, q0, v0, loads) -> None:
    import copy
    import time

    gears.restore()
    ll = lm.with_local(LocalForces(gears))
    gears.install()
    h, n = 1.25e-5, 8000
    t = h * np.arange(n + 1)
    F = loads(t)
    for _ in range(2):
        for on in (True, False):
            lx = ll if on else copy.copy(ll)
            if not on:
                lx.spin_terms = None
            fm = FollowingMap(lx, h, LinearMap(lx, h))
            w0 = lx.to_w(q0, v0, 0.0)
            fm.run(w0, F[:50], np.arange(0, 50, 10), t[:50])  # compiled before the clock
            c = time.process_time()
            fm.run(w0, F, np.arange(0, n + 1, 40), t)
            print(f"spin speed terms {'on ' if on else 'off'}: {(time.process_time() - c) / n * 1e6:.1f} us a step",
                  flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=str(MODEL))
    ap.add_argument("--h", type=float, default=4e-6, help="MuJoCo RK4's step (s)")
    ap.add_argument("--times", default="0.05,0.1,0.15,0.2,0.25,0.3,0.35")
    ap.add_argument("--timing", action="store_true", help="time a step with and without the spin speed terms")
    a = ap.parse_args(argv)
    dt = load_model(a.model)
    case, cdir = load_case(CASE)
    p = prepare(dt, case, cdir, integrator="rk4", time_step=a.h, unchecked=True)
    cdt = p.cdt
    loads = Loads(cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, case.duration)
    gears = MeshExcitation(cdt, dt)
    q0, v0 = initial_state(cdt, p.generator, p.qvel0, loads, 0.0)
    if a.timing:
        gears.restore()
        _timing(cdt, gears, LinearEquations(cdt, q0, v0), q0, v0, loads)
        return 0
    times = [float(x) for x in a.times.split(",")]
    Q, V = _states(cdt, gears, q0, v0, loads, a.h, times)
    gears.restore()  # the bulk as compiled
    lm = LinearEquations(cdt, q0, v0)
    maps = {}
    for name in ("without", "with"):
        lf = lm.following()
        if name == "without":
            lf.spin_terms = None
        maps[name] = (lf, FollowingMap(lf, 1e-5, LinearMap(lf, 1e-5)))
    local = LocalForces(gears) if len(gears) else None
    ll = lm.with_local(local) if local is not None else None
    fl = FollowingMap(ll, 1e-5, LinearMap(ll, 1e-5)) if ll is not None else None
    gears.install()
    print("force residual M(phi) a_lin - M(q) a_MuJoCo, max over DOFs (N or N m), without / with the spin speed terms; "
          "with MuJoCo's own M(q); the local forces against MuJoCo's tendon forces (N)")
    for tk, q, v in zip(times, Q, V):
        gears.restore()
        worst, _ = _bulk(cdt, lm, maps, q0, v0, q, v, tk, loads(np.array([tk]))[0])
        gears.install()
        loc = f"; local forces {_local(cdt, gears, fl, local, ll, q, v, tk):.3g} N" if fl is not None else ""
        spin = [i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")]
        print(f"t = {tk:.3f} s (spin speeds moved up to {np.abs((v - v0)[spin]).max():.3g} rad/s): without "
              f"{worst['without']}, with {worst['with']}, own M(q) {worst['own M(q)']}{loc}", flush=True)
    gears.restore()
    f0, _ = lm.frequencies()
    f1, _ = LinearEquations(cdt, q0, 1.02 * v0).frequencies()
    sel = (f0 > 1.0) & (f0 < case.bandwidth_hz)
    sh = f1[sel] / f0[sel] - 1
    i = np.argsort(-np.abs(sh))[:4]
    print("in-band modes that move most at 1.02 v0:", ", ".join(f"{f0[sel][j]:.1f} Hz {sh[j]:+.2g}" for j in i))
    _mass_terms(cdt, q0, v0, Q[-1] - q0 - v0 * times[-1])
    return 0


def _mass_terms(cdt, q0, v0, e) -> None:
    """The mass matrix's displacement dependence (module docstring, 4.)."""
    m, labels = cdt.model, cdt.dof_labels
    d = mujoco.MjData(m)
    spins = {i for i, lb in enumerate(labels) if lb.endswith(":spin")}
    h = 1e-5
    D = {}
    for j in range(m.nv):
        if j in spins:
            continue
        u = np.zeros(m.nv)
        u[j] = h
        D[j] = (_mass(cdt, d, q0 + u) - _mass(cdt, d, q0 - u)) / (2 * h)
    top = max(np.abs(X).max() for X in D.values())
    js = [j for j, X in D.items() if np.abs(X).max() > 1e-9 * top]
    rc = set()
    for j in js:
        r, c = np.nonzero(np.abs(D[j]) > 1e-9 * top)
        rc |= set(r) | set(c)
    big = sorted(js, key=lambda j: -np.abs(e[j] * D[j]).max())[:5]
    print(f"dM/dq: {len(js)} displacement DOFs, {len(rc)} rows / columns (above 1e-9 of the largest); largest "
          "e_j dM/dq_j at the last time: " + ", ".join(f"{labels[j]} {np.abs(e[j] * D[j]).max():.3g}" for j in big))


if __name__ == "__main__":
    sys.exit(main())
