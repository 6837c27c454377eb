"""The ``linear`` scheme: the exact discrete map of the run's linearised equations, the loads held first-order
(linear between steps), so that no mode has a frequency or amplitude error at any step and the step follows
from the loads, not from the modes.

The drive train's springs are exact linear springs and its joints scalar, so about the start of a run (pose q0,
rigid spin v0) MuJoCo's generalised force is F(q, v) = F0 - K e - C e' with e = q - q0 - v0 t: ``K`` and ``C``
are minus the central-difference derivatives of ``qfrc_passive - qfrc_bias`` and F0 the force of the steady spin,
all from the one linearisation of the package (``analysis.linear.linearise_state``; at speed ``K`` holds the
centrifugal and ``C`` the Coriolis and gyroscopic terms). In the coordinates of the rigid ties (q = T r, exact ties) and of the undamped modes of (M, K)
(mass-normalised, so the stiff and the rigid ones are equally well scaled) the state x = (eta, eta') obeys
x' = A x + B f(t). A is put in block-diagonal form once (real Schur form with the eigenvalues near zero, the
rigid-body roots and their Jordan blocks, sorted first, decoupled by a Sylvester equation; the rest diagonalised),
and one step of size h is x_{k+1} = exp(A h) x_k + h (phi1 - phi2)(A h) B f_k + h phi2(A h) B f_{k+1} with
phi1(z) = (e^z - 1)/z, phi2(z) = (e^z - 1 - z)/z^2 (exact when f is linear over the step): per step one
complex multiply per mode.

What it is not: the carrier-angle-dependent coefficients are frozen at the start (the map is that of the pose
q0), and a speed-dependent generator or an excited mesh (varying stiffness, dead bands) is not linear. The step
choice (``stepping.py``) admits the scheme only where the response probe shows it within the bound against
MuJoCo's own integration; while carriers turn and the response depends on their angle (the angle probe,
``angle_spread``), the equations are stepped with the angles followed (``angle_follow.FollowingMap``, the
trapezoidal rule: ``LinearEquations.following``), which ``LinearStepper`` takes the same way.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import scipy.linalg

from ..analysis.linear import StateLinearisation, linearise_state
from ..mjcf.builder import CompiledDriveTrain
from .angle_follow import FollowingMap, SpinSpeedTerms, Turning, TurningInertia
from .bearing_forces import BearingForces, refusal
from .gauss_follow import GaussFollowingMap, phi_moments

CLUSTER = 1e-6  # eigenvalues below this fraction of the largest |s| (and below 1e-3 rad/s) form the rigid block
MAX_CONDITION = 1e10  # the diagonalising basis of the rest must be at least this well conditioned
SERIES = 1e-4  # |z| below which phi1, phi2 take their Taylor series


class NotLinear(ValueError):
    """The linear scheme does not apply to this run (the reason names the part of the model or case)."""


def _phi(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """phi1(z) = (e^z - 1)/z, phi2(z) = (e^z - 1 - z)/z^2 elementwise, by series near zero."""
    z = np.asarray(z, complex)
    small = np.abs(z) < SERIES
    zs = np.where(small, 1.0, z)
    e = np.exp(z)
    p1 = np.where(small, 1 + z / 2 + z * z / 6, (e - 1) / zs)
    p2 = np.where(small, 0.5 + z / 6 + z * z / 24, (e - 1 - z) / (zs * zs))
    return p1, p2


def _dense_phi(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e^Z, phi1(Z), phi2(Z)) of a small square matrix, from one exponential of the block [[Z, I, 0], [0, 0, I], [0, 0, 0]]."""
    e, (p1, p2) = phi_moments(Z, 1.0, 2)
    return e, p1, p2


class LinearEquations:
    """The continuous linearised equations of ``cdt`` about (``q0``, ``v0``), in block-diagonal form.

    ``P_out`` (2n, r + k) complex: x = Re(P_out w) with w = (y, z), y (``r``,) the rigid block (real, ``A1``), z
    the k roots kept of the diagonal part (``s``: the real ones and one of each conjugate pair); ``P_inv``
    (r + k, 2n); ``B_w`` (r + k, nv) the generalised force into w; ``F0`` (nv,) MuJoCo's generalised force at the
    start state (the deflected springs, the steady spin's centrifugal terms); ``Phi`` (nv, n) the
    mass-normalised modes in which x = (eta, eta'), e = Phi eta; ``MQ``, ``MV``, ``MA`` the output maps of w."""

    def __init__(self, cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray, lin: StateLinearisation | None = None):
        """Linearised at (q0, v0) with the coefficients of that pose (``analysis.linear.linearise_state``; ``lin``: that
        linearisation when the run already has it); the model's own coefficients are left as they were."""
        m = cdt.model
        if m.nq != m.nv:
            raise NotLinear("the linear scheme needs scalar joints only (nq = nv)")
        self.q0, self.v0 = np.array(q0, float), np.array(v0, float)
        self.cdt, self.follow = cdt, False  # follow: the carrier angles followed (``following``, angle_follow.py)
        self.laws = None  # the rolling bearings' laws beyond this bulk (``loaded_equations``; None: none)
        self.turning = cdt.turning_angles() if cdt.has_rotating_coefficients() else np.zeros(0, int)
        if lin is None:
            lin = linearise_state(cdt, self.q0, self.v0)
        elif not (np.array_equal(lin.qpos, self.q0) and np.array_equal(lin.qvel, self.v0)):
            raise ValueError("LinearEquations: the linearisation given is not at the start state (q0, v0)")
        self.linearisation = lin
        M, K, C, self.F0 = lin.M, lin.K, lin.C, lin.F0
        scale = max(np.abs(K).max(), 1e-300)
        if np.abs(K @ self.v0).max() > 1e-6 * scale * max(np.abs(self.v0).max(), 1e-300):
            raise NotLinear("the start spin strains the springs (K v0 != 0): it is not a rigid rotation")
        T = lin.T
        modes = lin.modes()
        Phi = T @ modes.vectors  # (nv, n): e = Phi eta, Phi^T M Phi = I
        n = Phi.shape[1]
        Km, Cm = Phi.T @ K @ Phi, Phi.T @ C @ Phi
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Km, -Cm]])
        self.M, self.K, self.C, self.Phi, self.n = M, K, C, Phi, n
        self.MPhi = M @ Phi  # Phi^T M Phi = I: eta = (M Phi)^T e
        self.rigid = Phi[:, modes.zero]  # the zero-strain motions (mass-normalised)
        self.Km, self.Cm = Km, Cm
        self._block_form(A)
        B = np.vstack([np.zeros((n, m.nv)), Phi.T])
        self.B_w = self.P_inv @ B
        # the output maps of w: e = Re(w MQ^T), e' = Re(w MV^T), a = Re(w MA^T) + Phi Phi^T (F + F0)
        Po = self.P_out
        self.MQ, self.MV = Phi @ Po[:n], Phi @ Po[n:]
        self.MA = Phi @ (np.hstack([-Km, -Cm]) @ Po)
        self.Minv = Phi @ Phi.T  # the inverse mass matrix on the motions the ties allow
        self.a0 = self.Minv @ self.F0

    def _block_form(self, A: np.ndarray) -> None:
        smax = max(float(np.abs(np.linalg.eigvals(A)).max()), 1e-300)
        tol = min(CLUSTER * smax, 1e-3)
        Tm, Z, r = scipy.linalg.schur(A, output="real", sort=lambda re, im: abs(complex(re, im)) < tol)
        T11, T12, T22 = Tm[:r, :r], Tm[:r, r:], Tm[r:, r:]
        X = scipy.linalg.solve_sylvester(T11, -T22, -T12) if r and len(T22) else np.zeros((r, len(T22)))
        s, V2 = scipy.linalg.eig(T22)
        cond = np.linalg.cond(V2) if len(V2) else 1.0
        if not cond < MAX_CONDITION:
            raise NotLinear(f"the linearised equations are not diagonalisable in double precision (condition "
                            f"{cond:.3g}): repeated damped roots")
        N = len(A)
        S = np.eye(N, dtype=complex)
        S[:r, r:] = X
        D = np.eye(N, dtype=complex)
        D[r:, r:] = V2
        Si = np.eye(N)
        Si[:r, r:] = -X
        Di = np.eye(N, dtype=complex)
        Di[r:, r:] = np.linalg.inv(V2)
        P, P_inv = Z @ S @ D, Di @ Si @ Z.T
        # real states: the roots of a conjugate pair carry conjugate coordinates, so one of each pair is kept (twice
        # in the output map) beside the real roots and the rigid block
        kept = np.flatnonzero(s.imag >= 0)
        keep = np.concatenate([np.arange(r), r + kept])
        weight = np.concatenate([np.ones(r), np.where(s[kept].imag > 0, 2.0, 1.0)])
        self.P_out, self.P_inv = P[:, keep] * weight, P_inv[keep]
        self.A1, self.s, self.r = T11, s[kept], r

    # ---- state <-> block coordinates
    def to_w(self, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> np.ndarray:
        """w of the state (q, v) at time t (least squares onto the tie-allowed motions)."""
        e = q - self.q0 - self.v0 * t
        de = v - self.v0
        return self.P_inv @ np.concatenate([self.MPhi.T @ e, self.MPhi.T @ de])

    def physical(self, W: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q, V) (k, nv) of the block coordinates W (k, len(w)) at the times t (k,)."""
        return self.q0 + np.outer(t, self.v0) + _re(W, self.MQ), self.v0 + _re(W, self.MV)

    def states(self, W: np.ndarray, t: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, ...]:
        """(Q, V, A, E, dE) (k, nv) of the block coordinates W at the times t under the generalised forces F (k, nv):
        positions, velocities, accelerations and the displacements e, e' from the start's rigid spin. With the
        angles followed F holds the followed map's g (``FollowingMap.run``), whose inertial part -dM e'' - dc is
        solved with these same accelerations: A is then M(phi)^-1 of the force with the bias at the angle reached."""
        E, dE = _re(W, self.MQ), _re(W, self.MV)
        cols = np.flatnonzero(np.any(F != 0, axis=0))
        A = _re(W, self.MA) + self.a0 + F[:, cols] @ self.Minv[:, cols].T
        return self.q0 + np.outer(t, self.v0) + E, self.v0 + dE, A, E, dE

    def rigid_part(self, E: np.ndarray) -> np.ndarray:
        """(k, nv) the rigid-body (zero-strain) part of the displacements E (k, nv)."""
        return (E @ self.M @ self.rigid) @ self.rigid.T

    def following(self, inertia: bool = True) -> "LinearEquations":
        """These equations with the carrier angles followed (``angle_follow``: the turning tendons in
        ``turning_parts``; with ``inertia`` also M, G, K_b and the bias force at the angle reached,
        ``turning_inertia``, else None, and the velocity terms' change with the spin speeds, ``spin_terms``
        (``SpinSpeedTerms``); the arrays shared)."""
        out = copy.copy(self)
        ti = TurningInertia(self.cdt, self.q0, self.v0) if inertia and len(self.turning) else None
        out.turning_inertia = ti
        out.spin_terms = SpinSpeedTerms(self.cdt, self.q0, self.v0) if inertia else None
        out.turning_parts = Turning(self.cdt, self.q0, self.v0, extra=() if ti is None else ti.dofs)
        out.follow = True
        return out

    def with_local(self, local) -> "LinearEquations":
        """These equations (followed or not) with the carrier angles followed and the excited meshes' and dead bands'
        piecewise-linear forces ``local`` (``local_forces.LocalForces``) on the DOFs their tendons touch, taken
        implicitly each step by the followed map (the turning inertia, when built, shared)."""
        out = copy.copy(self)
        ti = getattr(self, "turning_inertia", None)
        if not self.follow:
            ti = TurningInertia(self.cdt, self.q0, self.v0) if len(self.turning) else None
        out.turning_inertia = ti
        sp = getattr(self, "spin_terms", None)
        out.spin_terms = sp if self.follow else SpinSpeedTerms(self.cdt, self.q0, self.v0)
        extra = np.union1d(ti.dofs if ti is not None else np.zeros(0, np.int64), local.dofs)
        out.turning_parts = Turning(self.cdt, self.q0, self.v0, extra=extra, local=local.tendons)
        out.local_forces = local.about(self.q0, self.v0)
        out.follow = True
        return out

    def with_laws(self) -> "LinearEquations":
        """These equations (the bulk with the laws' tangents at the start, ``loaded_equations``) with the carrier angles
        followed and the rolling bearings' laws beyond the bulk as a local force on the DOFs their laminae touch,
        taken implicitly each step by the followed map (``bearing_forces.py``)."""
        laws = self.laws
        out = self if self.follow else self.following()
        out = copy.copy(out)
        ti = out.turning_inertia
        extra = np.union1d(ti.dofs if ti is not None else np.zeros(0, np.int64), laws.dofs)
        out.turning_parts = Turning(self.cdt, self.q0, self.v0, extra=extra)
        out.bearing_laws = laws.about(self.q0, self.v0)
        return out

    def frozen(self, Q: np.ndarray) -> np.ndarray:
        """The positions Q (k, nq) with the turning angles at the start pose's: what the channel maps (whose
        carrier-dependent entries follow those angles) must see of a state of this map, frozen at that pose
        (Q itself when the angles are followed)."""
        if not len(self.turning) or self.follow:
            return Q
        out = np.array(Q, float)
        out[:, self.turning] = self.q0[self.turning]
        return out

    def constraint(self, E: np.ndarray, dE: np.ndarray, A: np.ndarray, F: np.ndarray) -> np.ndarray:
        """(k, nv) the generalised forces of the rigid ties: M a + C e' + K e - F0 - F (zero along the tie-allowed
        motions; e, e' from ``states``, so the spin's growing angle v0 t never meets K)."""
        return A @ self.M.T + dE @ self.C.T + E @ self.K.T - self.F0 - F

    def frequencies(self) -> tuple[np.ndarray, np.ndarray]:
        """(f_hz, damping ratio) of the oscillating roots (one per conjugate pair), ascending."""
        s = self.s[self.s.imag > 0]
        w = np.abs(s)
        order = np.argsort(s.imag)
        return s.imag[order] / (2 * np.pi), (-s.real / np.maximum(w, 1e-300))[order]


def loaded_equations(cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray,
                     lin: StateLinearisation | None = None) -> LinearEquations:
    """The equations of a run whose rolling bearings run as their laws (``cdt.nonlinear_bearings``): the bulk
    linearised about (q0, v0) with the laws' tangents and force there (``lin``: the compiled model's linearisation at
    that state, when the run has it), the laws on ``laws`` for ``with_laws``; NotLinear where the laws are not taken
    (ball bearings: ``bearing_forces.refusal``)."""
    why = refusal(cdt)
    if why:
        raise NotLinear(why)
    laws = BearingForces(cdt.nonlinear_bearings)
    if lin is None:
        with cdt.nonlinear_bearings.suspended():  # the compiled model's tangent springs, which ``loaded`` replaces
            lin = linearise_state(cdt, np.asarray(q0, float), np.asarray(v0, float))
    lm = LinearEquations(cdt, q0, v0, lin=laws.loaded(lin))
    lm.laws = laws
    return lm


def _re(W: np.ndarray, Mc: np.ndarray) -> np.ndarray:
    """Re(W Mc^T) in real arithmetic."""
    return W.real @ Mc.real.T - W.imag @ Mc.imag.T


class LinearMap:
    """One step h of ``LinearEquations`` ``lm``: w_{k+1} = E w_k + Ga f_k + Gb f_{k+1}."""

    def __init__(self, lm: LinearEquations, h: float):
        self.lm, self.h = lm, h
        r = lm.r
        p1, p2 = _phi(lm.s * h)
        self.mu = np.exp(lm.s * h)
        E1, P1, P2 = _dense_phi(lm.A1 * h) if r else (np.zeros((0, 0)),) * 3
        self.E1 = E1
        Ga, Gb = np.empty_like(lm.B_w), np.empty_like(lm.B_w)
        Ga[:r], Gb[:r] = h * (P1 - P2) @ lm.B_w[:r].real, h * P2 @ lm.B_w[:r].real
        Ga[r:], Gb[r:] = h * (p1 - p2)[:, None] * lm.B_w[r:], h * p2[:, None] * lm.B_w[r:]
        self.Ga, self.Gb = Ga, Gb
        self.const = (Ga + Gb) @ lm.F0  # the steady spin's force, every step

    def run(self, w0: np.ndarray, F: np.ndarray, keep: np.ndarray) -> np.ndarray:
        """W (len(keep), len(w0)) at the step indices ``keep`` (ascending, 0 = the start w0) of len(F) - 1 steps
        under the generalised forces F (steps + 1, nv) at the step times."""
        cols = np.flatnonzero(np.any(F != 0, axis=0))
        Fc = F[:, cols]
        drive = Fc[:-1] @ self.Ga[:, cols].T + Fc[1:] @ self.Gb[:, cols].T + self.const
        r, mu, E1 = self.lm.r, self.mu, self.E1
        out = np.empty((len(keep), len(w0)), complex)
        w = np.array(w0, complex)
        j = 0
        if len(keep) and keep[0] == 0:
            out[0], j = w, 1
        y, z = w[:r].real.copy(), w[r:].copy()
        dy, dz = drive[:, :r].real, drive[:, r:]
        ey = np.empty_like(y)
        for k in range(len(drive)):  # in place: no allocation per step
            z *= mu
            z += dz[k]
            if r:
                np.dot(E1, y, out=ey)
                np.add(ey, dy[k], out=y)
            if j < len(keep) and keep[j] == k + 1:
                out[j, :r], out[j, r:] = y, z
                j += 1
        return out


def map_of(lm: LinearEquations, h: float, stages: int | None = None, exponential: float = 0.0):
    """The discrete map of ``lm`` at h: the exact one (``LinearMap``), or with the angles followed the trapezoidal rule
    (``FollowingMap``, ``stages`` None) or the Gauss-Legendre rule of that many stages (``GaussFollowingMap``;
    ``exponential``: the exponential collocation at its nodes, ``gauss_follow.exp_collocation``)."""
    if lm.follow and stages:
        return GaussFollowingMap(lm, h, stages, exponential)
    return FollowingMap(lm, h, LinearMap(lm, h)) if lm.follow else LinearMap(lm, h)


def run_map(m, w0: np.ndarray, F: np.ndarray, keep: np.ndarray, t: np.ndarray, loads):
    """(W, G) of the map ``m`` (``map_of``) from w0 under the loads F (steps + 1, nv) at the step times t, at the steps
    ``keep``: G the followed maps' force there (None for the exact map); the Gauss rule takes ``loads`` at its stage
    times."""
    if isinstance(m, GaussFollowingMap):
        ts = m.stage_times(t)
        return m.run(w0, F, keep, t, loads(ts.ravel()).reshape(ts.shape + (F.shape[1],)))
    if isinstance(m, FollowingMap):
        return m.run(w0, F, keep, t)
    return m.run(w0, F, keep), None


class LinearStepper:
    """The time loop's stepper for the linear scheme: blocks of output samples at once; ``stages``: the followed
    equations stepped by the Gauss-Legendre rule of that many stages (``gauss_follow.py``; None: the trapezoidal rule,
    ``angle_follow.FollowingMap``)."""

    def __init__(self, lm: LinearEquations, h: float, ties: bool, stages: int | None = None, exponential: float = 0.0):
        self.lm, self.h, self.ties, self.w = lm, h, ties, None
        self.map = map_of(lm, h, stages, exponential)

    def start(self, q: np.ndarray, v: np.ndarray, f: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, np.ndarray | None]:
        """Start at (q, v) at time t (0: the run's start; later: a shadow window's replay of the run from a sample)
        under the loads f (nv,): (acceleration, tie forces or None) of that sample."""
        self.w = self.lm.to_w(q, v, t)
        F = np.array(f[None], float)
        if self.lm.follow:
            F[0] += self.map.spin_force(self.w, t)  # both followed maps take the spin speed terms
            F[0, self.map.tt.dofs] += self.map.first(self.w, t, F[0])
        _, _, A, E, dE = self.lm.states(self.w[None], np.full(1, float(t)), F)
        return A[0], (self.lm.constraint(E, dE, A, F)[0] if self.ties else None)

    def block(self, t0: float, samples: int, sub: int, loads):
        """(Q, V, A, C) (samples, nv) at the output samples after t0, ``sub`` steps each, under ``loads(t)``
        (C None without ties); the state moves on to the last sample."""
        t = t0 + self.h * np.arange(samples * sub + 1)
        F = loads(t)
        keep = np.arange(sub, samples * sub + 1, sub)
        W, G = run_map(self.map, self.w, F, keep, t, loads)
        Fk = F[keep] if G is None else F[keep] + G
        self.w = W[-1]
        Q, V, A, E, dE = self.lm.states(W, t[keep], Fk)
        return Q, V, A, (self.lm.constraint(E, dE, A, Fk) if self.ties else None)


__all__ = ["LinearEquations", "LinearMap", "LinearStepper", "NotLinear", "loaded_equations", "map_of", "run_map"]
