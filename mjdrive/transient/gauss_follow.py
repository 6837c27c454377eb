"""The followed map by Gauss-Legendre collocation: the linearised equations with the carrier angles followed
(``angle_follow.py``: the turning tendons' and the turning inertia's difference g from the start pose taken implicitly
on the few DOFs they touch), stepped by the s-stage Gauss-Legendre rule instead of the trapezoidal one.

The equations are those of ``angle_follow.FollowingMap`` in the block coordinates w of the start pose: w' = L w + B (F0
+ f(t) + g(t, x)), L the rigid block A1 and the diagonal roots s, x = Re(O w) the DOFs' displacements, velocities and
the turning angles, g affine in (e, e', e'') at a given angle. One step is the collocation at the Gauss nodes
t + c_i h (Butcher tableau A, b, c; order 2 s, A-stable, symplectic): the stage states W_i = w + h sum_j a_ij W'_j.
The map is linear except for g, so per root (z = s h) and for the rigid block (a Kronecker product) the stage states and
the step's end are closed forms in w and the stage forces u_j = F0 + f_j + g_j:

    W = N(z) (1 w + h A B u),   w_{k+1} = R(z) w + h b^T N(z) B u,   N(z) = (I - z A)^-1,   R(z) = 1 + z b^T N 1,

R the (s, s) Pade approximant of exp(z) (s = 2: (1 + z/2 + z^2/12) / (1 - z/2 + z^2/12)). Each step solves the s nl
stage forces g_i (nl the DOFs g acts on): g_i at the stage's angle depends on the stage's displacements, velocities and
accelerations, which depend on every g_j through the constant matrices P_ij = Re(O h N A B) (of L, B and h only, like
the trapezoidal map's P), so the solve is (I + H P) g = g* on s nl unknowns, H block-diagonal (each stage's stiffness,
damping and inertia difference at its angle), factorised when the angles have moved ``REFACTOR_RAD`` (at the angles
half of it ahead, the inverse in single precision: a preconditioner) and refined with the step's own H
(``angle_follow.REFINED``) from the last step's stage forces extrapolated to the stages. The steady spin's force F0
drives every step alike: its drive is taken once per map, the per-step products only over the loads' own columns. The loads are taken at the stage times from the case's inputs (no
interpolation). The stage angles are predicted from the step's start (phi + phi' c h + phi'' (c h)^2 / 2, phi'' the
backward difference of the angle rate: an O(h^3) angle, far below a micro-radian at the steps taken).

Its error per root is that of R against exp(s h) (``gauss_errors``): s = 2 frequency error -(omega h)^4 / 720, no
amplitude change of an undamped mode (|R(i y)| = 1), so at the accuracy the whole-run phase bound asks of lightly damped
modes (``stepping.accumulated_phase``: delta ~ 1e-5) its step is (omega h) ~ 0.3, against the trapezoidal rule's 0.01.
The order of convergence against MuJoCo's RK4, the A-stability at a turned pose and the formula against the map's own
roots: tests/test_gauss_follow.py. Only the followed map without local forces (excited meshes, dead bands: the
trapezoidal kernel, ``angle_follow._steps``); the rolling bearings' laws beyond the bulk (``bearing_forces.py``) are
taken at every stage, the stage solve Newton's iteration with their tangent (``_law_refine``). The velocity terms'
change with the spins' speed (``angle_follow.SpinSpeedTerms``, -c_spin) is taken as the trapezoidal map takes it:
explicitly, at each step's start, extrapolated linearly from the last step's to the stage times (``_spin_arrays``): an
O(h^2) part of a small term. Without it (before) the NREL 5 MW 1.5 kHz grid fault of ``benchmarks.contract_audit
b1500_long`` read 2.76e-3 against MuJoCo's RK4 over 0.6 s at any step (8.3e-5, 4.2e-5, 2.1e-5 s); with it 1.30e-3
(8.3e-5 and 4.2e-5 s): the 2-10 % change of the high-speed spins after the fault moves the 91/94 Hz whirl modes by
3.5e-4 per 2 % of the start speed's equations (docs/turning_linearisation.md section 6). The same terms hold the spins'
accelerations through the mass matrix's dependence on the displacements (their acceleration entries, -sum_s a_s T_s e, a_s
by the backward difference of the spin speeds over the last step): with them the same run reads 2.43e-4 over 0.6 s, all
of it in the first 0.1 s (a step error: 3.0e-5 at 4.2e-5 s), and 1.3e-5 ... 3.1e-5 per 0.1 s after the fault, against
2.8e-4 ... 1.3e-3 without.

``exponential`` > 0: the rigid block and the roots with |s h| <= it by the exponential collocation at the same nodes
(``exp_collocation``: exp(c_i z) and the phi integrals of the Lagrange polynomials, the homogeneous part exact; the
scheme ``linear-gauss-exp``), the stiffer roots by the Gauss rule. Its in-band errors are not a formula: ``held_map``
(the one-step matrix with H held at a pose) and ``held_rule_errors`` measure them, and its growth: unlike the Gauss
rule's map R(h A) of the whole held system, it grows at turned poses (NREL 5 MW at 1e-3 s: |mu| 1 + 0.024 to 0.054 per
step), so the Gauss rule stays the default (docs/transient.md, benchmarks/exp_collocation.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from .angle_follow import (LAW_ITERATIONS, LAW_REFACTOR, LAW_TOL, REFINED, REFINEMENTS, TINY, _coefficients,
                           _flush, _Inertia, _inertia_at, _Kept, _spin_at, no_spin, root_errors, spin_entries, spin_load,
                           spin_terms_of)
from .bearing_forces import law_force, law_tangent, no_laws

STAGES = 2  # the default rule: 2-stage Gauss-Legendre, order 4
# the stage solve refactorised once the angles move this far, factorised half of it ahead (``_factor_ahead``): its
# 120 x 120 inverse (single precision) on the NREL 5 MW gearbox costs about 30 refinements (285 against 8.8 us); each
# step's refinement starts from the last step's stage forces extrapolated to its stages (``_guess``). The 600 s fatigue
# case's first 4 s at 1e-3 s (4000 steps) against the solve refactorised at 0.002 rad and refined to 1e-15: at 0.06 rad
# 4.65 refinements a step (16 % of the steps at ``REFINEMENTS``), the kept states 1.3e-7 of their swing, the forces g
# 7.2e-10 of their largest; 0.045 rad: 4.50 (8 %), 1.1e-7, 3.3e-10, 3 % more CPU; 0.08 rad: 4.94 (32 %), 2.1e-7,
# 5.0e-10, no less CPU. (Factorised at the step's own angles at 0.045 rad and refined from the last two steps' forces
# extrapolated: 5.24 (61 % at the cap), 4.1e-6, 1.15e-8.)
REFACTOR_RAD = 0.06
AHEAD_STEPS = 16  # the factorisation's look-ahead covers at most this many steps of the angles' rate (``_factor_ahead``)
# the exponential collocation's roots: |s h| at most this (``_blocks``); the stiffer ones by the Gauss rule, quasi-static at
# its stages. All roots exponential, the turning differences g couple the in-band modes to the stiff ones (mesh modes,
# |s h| >> 1) and the in-band frequency errors grow to 1e-2 (order reduction, benchmarks/exp_collocation.py)
EXP_STIFF = 1.0


def gauss_tableau(stages: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, b, c) of the s-stage Gauss-Legendre collocation: c the Gauss nodes on [0, 1], b their weights, a_ij the
    integral from 0 to c_i of the j-th Lagrange polynomial on the nodes."""
    x, wts = np.polynomial.legendre.leggauss(stages)
    c, b = (x + 1) / 2, wts / 2
    A = np.empty((stages, stages))
    C = lagrange_coefficients(c)
    for j in range(stages):
        Lj = np.polynomial.Polynomial(C[j]).integ()
        A[:, j] = Lj(c) - Lj(0.0)
    return A, b, c


def gauss_root(z: np.ndarray, stages: int = STAGES) -> np.ndarray:
    """R(z) = 1 + z b^T (I - z A)^-1 1 of the rule (elementwise on complex z): its map of a root s at z = s h."""
    A, b, _ = gauss_tableau(stages)
    z = np.asarray(z, complex)
    N = np.linalg.inv(np.eye(stages)[None] - z.reshape(-1, 1, 1) * A[None])
    return (1 + z.ravel() * (N.sum(axis=2) @ b)).reshape(z.shape)


def gauss_errors(s: np.ndarray, h: float, stages: int = STAGES) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of the rule at step h on the oscillating continuous roots s
    (complex, Im > 0): its root R(s h) against exp(s h), as ``angle_follow.trapezoid_errors``."""
    return root_errors(gauss_root(s * h, stages), s, h)


def gauss_mode_errors(f: np.ndarray, z: np.ndarray, h: float, stages: int = STAGES) -> tuple[np.ndarray, np.ndarray]:
    """``gauss_errors`` on the modes of natural frequency ``f`` [Hz] and damping ratio ``z`` (an overdamped mode,
    zeta >= 1: zero, A-stable on its real roots, as ``linear_probes._trapezoid_mode_errors``)."""
    fe, ae = np.zeros(len(f)), np.zeros(len(f))
    osc = z < 1
    if osc.any():
        s = 2 * np.pi * f[osc] * (-z[osc] + 1j * np.sqrt(1 - z[osc] ** 2))
        fe[osc], ae[osc] = gauss_errors(s, h, stages)
    return fe, ae


def lagrange_coefficients(c: np.ndarray) -> np.ndarray:
    """(s, s) the monomial coefficients of the Lagrange polynomials on the nodes c: l_j(tau) = sum_m C[j, m] tau^m."""
    s = len(c)
    C = np.zeros((s, s))
    for j in range(s):
        others = np.delete(c, j)
        p = np.polynomial.Polynomial.fromroots(others) / np.prod(c[j] - others)
        C[j, :len(p.coef)] = p.coef
    return C


def phi_moments(X: np.ndarray, c: float, stages: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """(exp(c X), [int_0^c exp((c - tau) X) tau^m dtau, m < stages]) of the square matrices X (..., n, n): the blocks of
    exp(c M), M = [[X, I, 0 ..], [0, 0, I ..] ..] of (stages + 1) blocks, whose first block row is c^k phi_k(c X)
    (``scipy.linalg.expm``, batched; stable at small and large |X|, no phi recurrence), times m!. At c = 1, m = 0, 1:
    phi1(X), phi2(X) (the exact map's, ``linear_map._dense_phi``)."""
    from math import factorial

    from scipy.linalg import expm

    n = X.shape[-1]
    M = np.zeros(X.shape[:-2] + ((stages + 1) * n, (stages + 1) * n), np.result_type(X, float))
    M[..., :n, :n] = X
    for k in range(stages):
        M[..., k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = np.eye(n)
    E = expm(c * M)
    return E[..., :n, :n], [factorial(m) * E[..., :n, (m + 1) * n:(m + 2) * n] for m in range(stages)]


def exp_collocation(X: np.ndarray, h: float, stages: int = STAGES):
    """The exponential collocation at the Gauss nodes of w' = X w / h + u(t) over one step h, u interpolated by the
    Lagrange polynomials l_j on the nodes (X = L h, square (..., n, n); a root: n = 1): per stage i the map of w,
    exp(c_i X) (S[i]), and of u_j, h int_0^{c_i} exp((c_i - tau) X) l_j(tau) dtau (Q[i][j]); the end's map of w, exp(X)
    (R), and of u_j, h int_0^1 exp((1 - tau) X) l_j(tau) dtau (E[j]). The homogeneous part is exact; only u's
    interpolation is not."""
    _, _, c = gauss_tableau(stages)
    C = lagrange_coefficients(c)
    S, Q = [], []
    for ci in c:
        e, mom = phi_moments(X, ci, stages)
        S.append(e)
        Q.append([h * sum(C[j, m] * mom[m] for m in range(stages)) for j in range(stages)])
    R, mom = phi_moments(X, 1.0, stages)
    return S, Q, R, [h * sum(C[j, m] * mom[m] for m in range(stages)) for j in range(stages)]


def _gauss_maps(X: np.ndarray, h: float, stages: int):
    """``exp_collocation``'s maps of the Gauss-Legendre rule (Butcher A, b): N = (I - A (x) X)^-1, S = N 1, Q = h N A,
    R = I + X b^T S, E_j = h b_j I + X b^T Q_j (X square (..., n, n))."""
    A, b, _ = gauss_tableau(stages)
    n = X.shape[-1]
    K = np.linalg.inv(np.eye(stages * n) - np.kron(A, X) if X.ndim == 2 else
                      np.eye(stages * n)[None] - np.einsum("ij,kab->kiajb", A, X).reshape(len(X), stages * n, -1))
    S1, Q1 = K @ np.kron(np.ones((stages, 1)), np.eye(n)), h * K @ np.kron(A, np.eye(n))
    S = [S1[..., i * n:(i + 1) * n, :] for i in range(stages)]
    Q = [[Q1[..., i * n:(i + 1) * n, j * n:(j + 1) * n] for j in range(stages)] for i in range(stages)]
    R = np.eye(n) + sum(b[i] * X @ S[i] for i in range(stages))
    E = [h * b[j] * np.eye(n) + sum(b[i] * X @ Q[i][j] for i in range(stages)) for j in range(stages)]
    return S, Q, R, E


def _blocks(lm, h: float, stages: int, exponential: float = 0.0):
    """The rule's closed forms on the block coordinates of ``lm``: per stage i the stage state's map of w (S[i], (nw,
    nw) complex), per stages (i, j) the stage state's map of the stage force B u_j (Q[i][j]), the end's map of w (R) and
    of B u_j (E[j]); the rigid block dense, the roots diagonal. ``exponential`` > 0: the rigid block and the roots with
    |s h| <= ``exponential`` by the exponential collocation at the Gauss nodes (``exp_collocation``: their homogeneous
    part exact), the other roots by the Gauss-Legendre rule (R the (s, s) Pade approximant); 0: all by the Gauss rule."""
    _, _, c = gauss_tableau(stages)
    maps = exp_collocation if exponential > 0 else _gauss_maps
    r, s = lm.r, lm.s
    nw = r + len(s)
    Z = (s * h).astype(complex).reshape(-1, 1, 1)
    Sk, Qk, Rk, Ek = _gauss_maps(Z, h, stages)  # the roots, one at a time
    soft = np.abs(Z[:, 0, 0]) <= exponential
    if soft.any():  # those by the exponential collocation; the stiff ones stay the Gauss rule's (quasi-static at its
        Se, Qe, Re, Ee = exp_collocation(Z[soft], h, stages)  # stages; and no exp of a stiff root's large |z|)
        Rk[soft] = Re
        for i in range(stages):
            Sk[i][soft], Ek[i][soft] = Se[i], Ee[i]
            for j in range(stages):
                Qk[i][j][soft] = Qe[i][j]
    S = [np.zeros((nw, nw), complex) for _ in range(stages)]
    Q = [[np.zeros((nw, nw), complex) for _ in range(stages)] for _ in range(stages)]
    E = [np.zeros((nw, nw), complex) for _ in range(stages)]
    R = np.zeros((nw, nw), complex)
    d = np.arange(r, nw)
    for i in range(stages):
        S[i][d, d] = Sk[i][:, 0, 0]
        E[i][d, d] = Ek[i][:, 0, 0]
        for j in range(stages):
            Q[i][j][d, d] = Qk[i][j][:, 0, 0]
    R[d, d] = Rk[:, 0, 0]
    if r:
        S1, Q1, R1, E1 = maps(h * np.real(lm.A1).astype(complex if exponential > 0 else float), h, stages)
        blk = slice(0, r)
        R[blk, blk] = R1
        for i in range(stages):
            S[i][blk, blk], E[i][blk, blk] = S1[i], E1[i]
            for j in range(stages):
                Q[i][j][blk, blk] = Q1[i][j]
    return S, Q, R, E, c


def held_map(lm, h: float, angles: np.ndarray, exponential: float = 0.0, stages: int = STAGES) -> np.ndarray:
    """The one-step map X (2n, 2n) in the state x = (eta, eta') of the followed map of ``lm`` (``GaussFollowingMap``,
    ``exponential`` as its) with the turning angles at ``angles`` (``lm.turning_parts.angles``' order) and held there
    (no displacement of them; the stage angles advanced by the start spin only, as the steps do), the equations
    homogeneous (no loads, no preload): the steps' own closed forms (``_gauss_steps``: the stage rows, the turning
    differences g at each stage's coefficients, the stage solve's exact inverse ``_factor``, the end) assembled as a
    matrix instead of stepped (tests/test_exp_collocation.py checks it against the map's steps). Without the spin speed
    terms (``angle_follow.SpinSpeedTerms``): they are quadratic in the state, so the map linearised about the start
    speed has none (their effect on the stepped one-step matrix: 3.4e-13 of it on Lin & Parker); after a speed change
    the probe measures the rule at the start speed's equations."""
    fm = GaussFollowingMap(lm, h, stages, exponential)
    if len(fm.laws.d0):
        raise ValueError("held_map: the rolling bearings' laws are not linear")
    step, inertia = fm._arrays()
    tt, ns, nr, na, r = fm.tt, fm.stages, fm.nr, fm.na, fm.r
    nw = len(fm.R) + r
    nt = int(tt.rows.max()) + 1 if len(tt.rows) else 0
    Js, Hs = np.zeros((ns, nt, nr)), np.zeros((ns,) + inertia.H0.shape)
    dcs, cosd, sind = np.zeros((ns, len(inertia.rows))), np.zeros((ns, na)), np.zeros((ns, na))
    turning = len(inertia.rows) > 0
    G = np.zeros((ns * nr, 2 * nw))  # the stage forces g* of the real state [Re w, Im w]
    OxS = fm._stage_maps()
    for i in range(ns):
        phi = np.asarray(angles, float) + tt.v0a * fm.c[i] * h
        _coefficients(Js[i], phi, tt.rows, tt.cols, tt.c0, tt.cc, tt.cs, tt.which)
        J, X = Js[i], OxS[i]
        Gi = (tt.Kv0 - J.T @ (tt.k[:, None] * J)) @ X[:nr] + (tt.Cv0 - J.T @ (tt.b[:, None] * J)) @ X[nr:2 * nr]
        if turning:
            _inertia_at(Hs[i], dcs[i], phi - inertia.p0, inertia)
            Gi[inertia.rows] -= Hs[i] @ X[step.yidx]
            cosd[i], sind[i] = np.cos(phi - inertia.p0) - 1.0, np.sin(phi - inertia.p0)
        G[i * nr:(i + 1) * nr] = Gi
    inv = _factor(step, Js, cosd, sind, tt.k, tt.b, inertia.rows, turning, ns, nr, np.zeros((0, 0, 0)))
    Xw = fm._end_map() @ (inv @ G)  # the end's response to the stage forces, plus R w (``_end``)
    d = np.arange(r, nw)
    Xw[:r, :r] += step.R1
    Xw[d, d] += step.Rr
    Xw[d, nw + d] -= step.Ri
    Xw[nw + d, d] += step.Ri
    Xw[nw + d, nw + d] += step.Rr
    Xw[nw:nw + r] = 0.0  # the rigid block is real
    Pout = np.hstack([lm.P_out.real, -lm.P_out.imag])  # x = Re(P_out w)
    Pin = np.vstack([lm.P_inv.real, lm.P_inv.imag])  # w of x
    return Pout @ Xw @ Pin


def held_root_errors(X: np.ndarray, s: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of the map X's eigenvalue nearest exp(s h) (in log) for each
    continuous root s (Im > 0) against exp(s h) (``angle_follow.root_errors``): a map's errors measured, no formula."""
    mu = np.linalg.eigvals(X).astype(complex)
    lg = np.log(mu)
    got = np.array([mu[np.argmin(np.abs(lg - x * h))] for x in s], complex)
    return root_errors(got, np.asarray(s, complex), h)


def pade_roots(mu: np.ndarray, h: float) -> np.ndarray:
    """The continuous roots s with R(s h) = mu of the 2-stage rule's root (``gauss_root``): the small root of
    (mu - 1) z^2 / 12 - (mu + 1) z / 2 + (mu - 1) = 0, in the form that stays accurate as mu -> 1. The Gauss map of
    equations held at a pose is R(h A) (a Runge-Kutta method on a linear system), so these are A's roots, up to the
    stage angles' advance by the start spin within a step (``held_map``: O(spin h) in the coefficients)."""
    mu = np.asarray(mu, complex)
    b = (mu + 1) / 2
    return 2 * (mu - 1) / (b + np.sqrt(b * b - (mu - 1) ** 2 / 3)) / h


def held_rule_errors(lm, h: float, angles: np.ndarray, exponential: float, band_hz: float):
    """(s, frequency error, amplitude change per 100 periods, growth) of the followed map at h (``exponential`` as
    ``GaussFollowingMap``'s) with H held at ``angles`` (``held_map``), on the in-band oscillating roots s of those held
    equations themselves (Im s in (1, 2 pi band_hz]): s from the Gauss map's eigenvalues inverted exactly
    (``pade_roots``), so that only the rule's error is measured, not the equations' (what the windows measure).
    ``growth``: the map's largest |eigenvalue| beyond the Gauss map's (A-stable; its largest is a rigid drift's, 1 +
    1e-7): > 0, the rule grows where the equations do not."""
    mu_g = np.linalg.eigvals(held_map(lm, h, angles, 0.0))
    s = pade_roots(mu_g, h)
    s = s[(s.imag > 1.0) & (s.imag <= 2 * np.pi * band_hz)]
    if not exponential > 0:
        return (s, *gauss_errors(s, h), 0.0)
    X = held_map(lm, h, angles, exponential)
    growth = float(np.abs(np.linalg.eigvals(X)).max() - max(np.abs(mu_g).max(), 1.0))
    return (s, *held_root_errors(X, s, h), growth)


def _sparse_parts(J0v: np.ndarray, inertia, yidx: np.ndarray) -> tuple:
    """``_GaussStep``'s sparse parts: the tendons' coefficients' entries at the start pose (``Turning.J0v``: Kv0 =
    J0^T k J0, Cv0 = J0^T b J0); the turning inertia's entries that are nonzero at some angle (hpr: their row of g,
    ``inertia.rows`` of H's rows, hpc: their column of y, hpx: that column's stage row, hv0, hvc, hvs: their H0, Hc,
    Hs). On the NREL 5 MW gearbox J's 132 entries of 720, H's 425 of 4400."""
    pat = (inertia.H0 != 0) | np.any(inertia.Hc != 0, axis=0) | np.any(inertia.Hs != 0, axis=0)
    hpr, hpc = np.nonzero(pat)
    c = np.ascontiguousarray
    return (J0v, c(inertia.rows[hpr]).astype(np.int64), hpc.astype(np.int64), c(yidx[hpc]).astype(np.int64),
            c(inertia.H0[hpr, hpc]), c(inertia.Hc[:, hpr, hpc]), c(inertia.Hs[:, hpr, hpc]))


def _real(X: np.ndarray) -> np.ndarray:
    """Re(X w) = [Re X, -Im X] [Re w; Im w]."""
    return np.ascontiguousarray(np.hstack([X.real, -X.imag]))


class GaussFollowingMap:
    """The s-stage Gauss-Legendre rule, step h, of the followed equations ``lm`` (``LinearEquations.following``: its
    ``turning_parts`` and ``turning_inertia``), in the block coordinates w of ``lm`` (module docstring). Same use as
    ``angle_follow.FollowingMap``, the loads also at the stage times (``stage_times``, ``run``)."""

    def __init__(self, lm, h: float, stages: int = STAGES, exponential: float = 0.0):
        if getattr(lm, "local_forces", None) is not None:
            raise ValueError("the Gauss followed map takes no local forces (excited meshes, dead bands): the "
                             "trapezoidal map (angle_follow.FollowingMap) steps them")
        self.lm, self.h, self.stages, self.exponential = lm, h, stages, exponential
        self.refactor, self.refined = REFACTOR_RAD, REFINED
        self.tt = tt = lm.turning_parts
        bl = getattr(lm, "bearing_laws", None)  # the rolling bearings' laws at each stage (``bearing_forces.py``)
        self.laws = bl.arrays(tt) if bl is not None else no_laws()
        S, Q, R, E, self.c = _blocks(lm, h, stages, exponential)
        r = lm.r
        self.r = r
        self.Sd = np.array([np.diag(S[i])[r:] for i in range(stages)])  # (stages, k) the roots' stage maps
        self.S1 = np.array([np.real(S[i][:r, :r]) for i in range(stages)])  # (stages, r, r) the rigid block's
        self.Ed = np.array([np.diag(E[j])[r:] for j in range(stages)])
        self.E1 = np.array([np.real(E[j][:r, :r]) for j in range(stages)])
        self.R, self.R1 = np.diag(R)[r:].copy(), np.real(R[:r, :r]).copy()
        self.Qd = np.array([[np.diag(Q[i][j])[r:] for j in range(stages)] for i in range(stages)])  # (s, s, k)
        self.Q1 = np.array([[np.real(Q[i][j][:r, :r]) for j in range(stages)] for i in range(stages)])
        dofs, ang = tt.dofs, tt.angles
        nr, na = len(dofs), len(ang)
        self.nr, self.na = nr, na
        self.O = np.vstack([lm.MQ[dofs], lm.MV[dofs], lm.MQ[ang], lm.MV[ang]])  # (nout, nw) complex
        ti = getattr(lm, "turning_inertia", None)
        self.inertia = ti.arrays(dofs) if ti is not None and len(ti.dofs) else None
        cols = self.inertia.cols if self.inertia is not None else np.zeros(0, np.int64)
        self.ac = cols[cols >= 2 * nr] - 2 * nr  # the accelerations the turning inertia acts on
        # the stage rows: e, e' on the DOFs and the accelerations ``ac``; y (H's columns) among them
        self.Ox = np.vstack([self.O[:2 * nr], lm.MA[dofs][self.ac]])
        self.yidx = np.where(cols < 2 * nr, cols, 2 * nr + np.searchsorted(self.ac, cols - 2 * nr)).astype(np.int64)
        B = lm.B_w
        self.QB = [[Q[i][j] @ B for j in range(stages)] for i in range(stages)]  # (nw, nv): stage i of B u_j
        self.EB = [E[j] @ B for j in range(stages)]
        Minv = lm.Minv[np.ix_(dofs, dofs)][self.ac]
        # the stage rows' response to the generalised forces of stage j at stage i, and the accelerations' own (constant:
        # ``run`` takes their load columns)
        self.OxQB = [[np.real(self.Ox @ self.QB[i][j]) for j in range(stages)] for i in range(stages)]
        self.MinvAc = lm.Minv[dofs][self.ac]
        # per stage i, the stage rows' response to (g_1 .. g_s) side by side (the accelerations' own Minv g_i)
        self.Z = np.array([np.hstack([self.OxQB[i][j][:, dofs]
                                      + (np.vstack([np.zeros((2 * nr, nr)), Minv]) if i == j else 0.0)
                                      for j in range(stages)]) for i in range(stages)])
        self.BR = lm.B_w[:, dofs]  # (nw, nr) g into the block coordinates
        self.spin_terms, self.spin, self.spin_drive = _spin_arrays(self)

    def spin_force(self, w: np.ndarray, t: float) -> np.ndarray:
        """(nv,) the spin speed terms' force -c_spin at the state w at time t (``angle_follow.spin_load``; zeros when
        left out), for the accelerations of a state the map did not step to."""
        phi = self.tt.q0a + self.tt.v0a * t + np.real(self.O[2 * self.nr:2 * self.nr + self.na] @ w)
        return spin_load(self.spin_terms, self.spin, w, phi, self.lm.cdt.nv)

    def first(self, w: np.ndarray, t: float, f: np.ndarray | None = None) -> np.ndarray:
        """g (dofs,) of the state w at time t at its own angle, under the loads f (nv,) (``FollowingMap.first``)."""
        nv = self.lm.cdt.nv
        f = np.zeros(nv) if f is None else np.asarray(f, float)
        memory = [x.copy() for x in (self.spin.hist, self.spin.vlast, self.spin.alast)]  # a state not stepped to
        _, G = self.run(w, f[None], np.zeros(1, np.int64), np.array([float(t)]), np.zeros((0, self.stages, nv)),
                        spin=False)
        for x, y in zip((self.spin.hist, self.spin.vlast, self.spin.alast), memory):
            x[:] = y
        return G[0, self.tt.dofs]

    def stage_times(self, t: np.ndarray) -> np.ndarray:
        """(steps, stages) the stage times of the steps starting at t[:-1]."""
        t = np.asarray(t, float)
        return t[:-1, None] + self.h * self.c[None, :]

    def _arrays(self):
        """The compiled steps' constant arrays (``_GaussStep``, ``_Inertia``), built once."""
        if getattr(self, "_step", None) is not None:
            return self._step, self._inertia
        tt, ns, nr, na, c = self.tt, self.stages, self.nr, self.na, np.ascontiguousarray
        KC0 = np.hstack([tt.Kv0, tt.Cv0])
        HP0 = np.array([KC0 @ self.Z[i, :2 * nr] for i in range(ns)])  # the start pose's part, constant
        if self.inertia is not None:
            inertia = self.inertia
            Zy = [self.Z[i][self.yidx] for i in range(ns)]
            HZ0 = np.array([inertia.H0 @ Zy[i] for i in range(ns)])
            HZc = np.array([[inertia.Hc[a] @ Zy[i] for a in range(na)] for i in range(ns)])
            HZs = np.array([[inertia.Hs[a] @ Zy[i] for a in range(na)] for i in range(ns)])
            # a kept state's (I + H Minv) g = g* (``_state_force``): H's acceleration columns times Minv, by harmonic
            MinvA = self.MinvAc[:, tt.dofs]
            ned = int(np.sum(inertia.cols < 2 * nr))
            XA = (c(inertia.H0[:, ned:] @ MinvA), c(np.array([inertia.Hc[a][:, ned:] @ MinvA for a in range(na)])),
                  c(np.array([inertia.Hs[a][:, ned:] @ MinvA for a in range(na)])))
        else:
            inertia = _Inertia(np.zeros((0, 0)), np.zeros((na, 0, 0)), np.zeros((na, 0, 0)), np.zeros((na, 0)),
                               np.zeros((na, 0)), np.zeros(na), np.zeros(0, np.int64), np.zeros(0, np.int64))
            HZ0, HZc, HZs = np.zeros((ns, 0, ns * nr)), np.zeros((ns, na, 0, ns * nr)), np.zeros((ns, na, 0, ns * nr))
            XA = (np.zeros((0, nr)), np.zeros((na, 0, nr)), np.zeros((na, 0, nr)))
        lm = self.lm
        self._step = _GaussStep(
            self.R.real.copy(), self.R.imag.copy(), c(self.R1), self.r, _real(self.Ox), c(self.Sd.real),
            c(self.Sd.imag), c(self.S1), c(self.Qd.real), c(self.Qd.imag), c(self.Q1), c(self.Ed.real), c(self.Ed.imag),
            c(self.E1), c(np.vstack([self.BR.real, self.BR.imag])), c(self.Z),
            c(self.Z.reshape(-1, ns * nr)), c(HP0), c(HZ0), c(HZc), c(HZs), c(KC0), c(_real(self.O)),
            c(_real(lm.MA[tt.dofs][self.ac])), self.yidx, c(self.c), self.h, self.refactor, TINY, self.refined,
            *XA, *_sparse_parts(tt.J0v, inertia, self.yidx))
        self._inertia = inertia
        return self._step, inertia

    def _stage_maps(self) -> np.ndarray:
        """(stages, stage rows, 2 nw) the stage rows of the stage state S_i w without g or loads, of the real state
        [Re w, Im w]: Re(Ox S_i w) with S_i's rigid block (real) and its roots (diagonal) folded into one matrix, so that
        a step takes one product per stage."""
        r, nw = self.r, len(self.R) + self.r
        Ox = _real(self.Ox)
        out = np.zeros((self.stages, Ox.shape[0], 2 * nw))
        for i in range(self.stages):
            S = np.zeros((2 * nw, 2 * nw))  # [Re S_i w, Im S_i w] of [Re w, Im w]
            S[:r, :r] = self.S1[i]
            d, sr, si = np.arange(r, nw), self.Sd[i].real, self.Sd[i].imag
            S[d, d], S[d, nw + d], S[nw + d, d], S[nw + d, nw + d] = sr, -si, si, sr
            out[i] = Ox @ S
        return out

    def _end_map(self) -> np.ndarray:
        """(2 nw, stages nr) the end state's response [Re, Im] to the stage forces (g_1 .. g_s): E_j B g_j with E_j's
        rigid block (real) and roots (diagonal) folded in, one product a step."""
        r, nr, nw = self.r, self.nr, len(self.R) + self.r
        out = np.zeros((2 * nw, self.stages * nr))
        Br, Bi = self.BR.real, self.BR.imag
        for j in range(self.stages):
            blk = slice(j * nr, (j + 1) * nr)
            er, ei = self.Ed[j].real[:, None], self.Ed[j].imag[:, None]
            out[:r, blk] = self.E1[j] @ Br[:r]
            out[r:nw, blk] = er * Br[r:] - ei * Bi[r:]
            out[nw + r:, blk] = er * Bi[r:] + ei * Br[r:]
        return out

    def _const_drive(self):
        """(XD0 (stages, nx), De0 (nw,) complex, AD0) the drive of F0 alone at every stage, end and kept acceleration
        (``run``), built once (again when ``lm.F0`` has changed)."""
        F0, ns, nr = self.lm.F0, self.stages, self.nr
        if getattr(self, "_drive0", None) is None or not np.array_equal(self._F0, F0):
            self._F0 = np.array(F0, float)
            XD0 = np.array([sum(self.OxQB[i][j] @ F0 for j in range(ns)) for i in range(ns)])
            AD0 = self.MinvAc @ F0
            XD0[:, 2 * nr:] += AD0
            self._drive0 = (XD0, sum(self.EB[j] @ F0 for j in range(ns)), AD0)
        return self._drive0

    def run(self, w0: np.ndarray, F: np.ndarray, keep: np.ndarray, t: np.ndarray, Fs: np.ndarray, spin: bool = True):
        """(W, G) at the step indices ``keep`` (ascending, 0 = the start w0) of len(t) - 1 steps, the generalised forces
        F (steps + 1, nv) at the step times t (the kept states' accelerations) and Fs (steps, stages, nv) at the stage
        times (``stage_times``); G (len(keep), nv) the force g at the kept states (to be added to the loads for the
        outputs, as ``FollowingMap.run``), with the spin speed terms' there unless ``spin`` is False (``first``)."""
        lm, tt, ns, nr = self.lm, self.tt, self.stages, self.nr
        nw = len(w0)
        steps = len(t) - 1
        Fs = np.asarray(Fs, float)
        # the steady spin's force F0 (on every DOF) drives every step alike: its drive once (``_const_drive``), the
        # per-step products only over the loads' own columns (a few: generator and rotor)
        cols = np.flatnonzero(np.any(Fs.reshape(-1, F.shape[1]) != 0, axis=0))
        U = Fs[:, :, cols]  # (steps, stages, cols) the stage forces without g and F0
        XD0, De0, AD0 = self._const_drive()
        XD = np.empty((steps, ns, len(XD0[0])))
        XD[:] = XD0
        De = np.empty((steps, nw), complex)
        De[:] = De0
        for j in range(ns):
            De += U[:, j] @ self.EB[j][:, cols].T
            for i in range(ns):
                XD[:, i] += U[:, j] @ self.OxQB[i][j][:, cols].T
        Mac = self.MinvAc[:, cols]
        for i in range(ns):
            XD[:, i, 2 * nr:] += U[:, i] @ Mac.T
        keep = np.asarray(keep, np.int64)
        Fk = F[keep]
        kc = np.flatnonzero(np.any(Fk != 0, axis=0))
        ADk = Fk[:, kc] @ self.MinvAc[:, kc].T + AD0
        step, inertia = self._arrays()
        tendons = (tt.rows, tt.cols, tt.c0, tt.cc, tt.cs, tt.which, tt.k, tt.b, tt.L0, tt.q0R, tt.f0, tt.Kv0, tt.Cv0,
                   tt.q0a, tt.v0a)
        self.stats = np.zeros(2, np.int64)  # refinements, factorisations
        out_re, out_im, G = np.zeros((len(keep), nw)), np.zeros((len(keep), nw)), np.zeros((len(keep), nr))
        Gs = np.zeros((len(keep), self.spin.GbR.shape[1]))
        w = np.array(w0, complex)
        c = np.ascontiguousarray
        drive = _GaussDrive(c(XD), c(De.real), c(De.imag), c(ADk), np.asarray(t, float))
        _gauss_steps(step, tendons, inertia, w.real.copy(), w.imag.copy(), drive, keep, _Kept(out_re, out_im, G, Gs),
                     self.stats, self.laws, self.spin,
                     self.spin_drive if spin else self.spin_drive._replace(Mk=np.zeros_like(self.spin_drive.Mk)))
        Gf = np.zeros((len(keep), F.shape[1]))
        Gf[:, tt.dofs] = G
        if spin and self.spin_terms is not None:  # the speed terms' force at the kept states (their accelerations)
            Gf[:, self.spin_terms.rows] += Gs
        return out_re + 1j * out_im, Gf


def _spin_arrays(gm):
    """The Gauss map ``gm``'s velocity terms' change with the spin speeds (``angle_follow.SpinSpeedTerms``,
    ``lm.spin_terms``), taken as the trapezoidal map takes them: explicitly, their force -c_spin at the step's start
    (f_now) and the last step's (f_prev) extrapolated linearly to each stage's time, u_j = (1 + c_j) f_now - c_j f_prev.
    (terms or None, their entries ``angle_follow._Spin`` (its trapezoidal drive fields empty), ``_SpinDrive``: the
    stage rows' and the end's response to f_now and f_prev)."""
    lm, ns, nr, nw, c = gm.lm, gm.stages, gm.nr, len(gm.R) + gm.r, np.ascontiguousarray
    sp = spin_terms_of(lm, gm.tt.angles)
    if sp is None:
        z = np.zeros
        return None, no_spin(nw, gm.na), _SpinDrive(z((2 * nw, 0)), 1.0 + gm.c, -gm.c, z((len(gm.ac), 0)),
                                                      z((len(gm.ac), 0)))
    rows = sp.rows
    Ma = c(gm.MinvAc[:, rows])
    drive = _SpinDrive(c(np.vstack([gm.lm.B_w[:, rows].real, gm.lm.B_w[:, rows].imag])), 1.0 + gm.c, -gm.c, Ma, Ma)
    return sp, spin_entries(sp, lm, np.zeros((0, 0)), np.zeros((nw, len(rows))), gm.h), drive


class _GaussStep(NamedTuple):
    """``GaussFollowingMap``'s arrays for ``_gauss_steps``: the end's map of the roots (Rr + i Ri) and of the rigid
    block (R1, r rows); the stage rows (e, e' on the DOFs and the accelerations H acts on) of a real stage state [Re;
    Im] (Ox: one pass for all stages, ``_stage_rows``); the rule's closed forms in the block
    coordinates, the roots' diagonal (real, imaginary parts) and the rigid block's: the stage state's map of w (Sr, Si,
    S1) and of B u_j (Qr, Qi, Q1), the end's of B u_j (Er, Ei, E1); g's B ([Re; Im], Bg); the stage
    rows' response to (g_1 .. g_s) per stage (Z), all stages stacked (ZS: one product a refinement); the start pose's
    H Z (HP0), the turning inertia's H Z by harmonic
    (HZ0, HZc, HZs: H(phi) Z without products per step), [Kv0 Cv0]; the outputs (Oe) and accelerations (AE) of a kept
    state; H's columns among the stage rows (yidx); the nodes c, the step, the refactorisation angle, the flush floor,
    the refinement's tolerance; a kept state's H Minv by harmonic (XA0, XAc, XAs); the sparse [Kv0 Cv0] and turning
    inertia, the tendons' start coefficients (``_sparse_parts``)."""

    Rr: np.ndarray
    Ri: np.ndarray
    R1: np.ndarray
    r: int
    Ox: np.ndarray
    Sr: np.ndarray
    Si: np.ndarray
    S1: np.ndarray
    Qr: np.ndarray
    Qi: np.ndarray
    Q1: np.ndarray
    Er: np.ndarray
    Ei: np.ndarray
    E1: np.ndarray
    Bg: np.ndarray
    Z: np.ndarray
    ZS: np.ndarray
    HP0: np.ndarray
    HZ0: np.ndarray
    HZc: np.ndarray
    HZs: np.ndarray
    KC0: np.ndarray
    Oe: np.ndarray
    AE: np.ndarray
    yidx: np.ndarray
    c: np.ndarray
    h: float
    refactor: float
    tiny: float
    refined: float
    XA0: np.ndarray
    XAc: np.ndarray
    XAs: np.ndarray
    J0v: np.ndarray
    hpr: np.ndarray
    hpc: np.ndarray
    hpx: np.ndarray
    hv0: np.ndarray
    hvc: np.ndarray
    hvs: np.ndarray


@numba.njit(cache=True)
def _entries(Jv, phi, c0, cc, cs, which):
    """Jv = the tendons' coefficients' entries (``angle_follow._coefficients``' c0 + cc cos + cs sin of their angle, at
    the rows ``rows`` and columns ``cols`` of J) at the angles phi, each angle's cosine and sine taken once."""
    co, si = np.cos(phi), np.sin(phi)
    for e in range(len(Jv)):
        if cc[e] == 0.0 and cs[e] == 0.0:
            Jv[e] = c0[e]
        else:
            Jv[e] = c0[e] + cc[e] * co[which[e]] + cs[e] * si[which[e]]


@numba.njit(cache=True)
def _tendon_force(out, Jv, x, tendons, step, tw):
    """out = the turning tendons' force at coefficients' entries Jv (``_entries``) minus the start pose's linearised one
    (``Turning.force``: f0 + Kv0 e + Cv0 e' - J^T (k (J (q0R + e) - L0) + b J e'), Kv0 e + Cv0 e' by J0's entries), x
    the stage rows (e, e' first); tw (2 rows or more, tendons) a buffer."""
    rows, cols, k, b, L0, q0R, f0 = tendons[0], tendons[1], tendons[6], tendons[7], tendons[8], tendons[9], tendons[10]
    nr = len(out)
    _tendon_product(tw, Jv, x, rows, cols, k, b, nr, q0R, L0, True)
    out[:] = f0
    _scatter(out, Jv, tw[0], rows, cols, -1.0)
    _tendon_product(tw, step.J0v, x, rows, cols, k, b, nr, q0R, L0, False)
    _scatter(out, step.J0v, tw[0], rows, cols, 1.0)


@numba.njit(cache=True)
def _tendon_product(tw, Jv, x, rows, cols, k, b, nr, q0R, L0, shifted):
    """tw[0] = k J e + b J e' of J's entries Jv (``_entries``; e = x[:nr], e' = x[nr:2 nr]), or, ``shifted``, the
    tendons' forces at the deflection, k (J (q0R + e) - L0) + b J e'."""
    tw[:] = 0.0
    for e in range(len(Jv)):
        j = cols[e]
        tw[0, rows[e]] += Jv[e] * (q0R[j] + x[j] if shifted else x[j])
        tw[1, rows[e]] += Jv[e] * x[nr + j]
    for t in range(tw.shape[1]):
        tw[0, t] = k[t] * (tw[0, t] - L0[t] if shifted else tw[0, t]) + b[t] * tw[1, t]


@numba.njit(cache=True)
def _tendon_difference(o, Jv, J0v, z, rows, cols, k, b, tw):
    """o += J^T (k J z_e + b J z_e') - J0^T (k J0 z_e + b J0 z_e') of the entries Jv, J0v (one pass each way; z_e =
    z[:nr], z_e' = z[nr:2 nr]); tw (4, tendons) a buffer."""
    nr = len(o)
    tw[:] = 0.0
    for e in range(len(Jv)):
        j, t = cols[e], rows[e]
        ze, zd = z[j], z[nr + j]
        tw[0, t] += Jv[e] * ze
        tw[1, t] += Jv[e] * zd
        tw[2, t] += J0v[e] * ze
        tw[3, t] += J0v[e] * zd
    for t in range(tw.shape[1]):
        tw[0, t] = k[t] * tw[0, t] + b[t] * tw[1, t]
        tw[2, t] = k[t] * tw[2, t] + b[t] * tw[3, t]
    for e in range(len(Jv)):
        t = rows[e]
        o[cols[e]] += Jv[e] * tw[0, t] - J0v[e] * tw[2, t]


@numba.njit(cache=True)
def _scatter(out, Jv, u, rows, cols, sign):
    """out += sign J^T u of J's entries Jv."""
    for e in range(len(Jv)):
        out[cols[e]] += sign * Jv[e] * u[rows[e]]


@numba.njit(cache=True)
def _inertia_values(Hv, dc, delta, step, inertia):
    """Hv (``_sparse_parts``' entries) and dc (rows,) of ``_Inertia`` at the angles turned by delta from the start (its
    sums in ``_inertia_at``'s order)."""
    na = len(delta)
    c, s = np.cos(delta) - 1.0, np.sin(delta)
    for i in range(len(dc)):
        d = 0.0
        for a in range(na):
            d += c[a] * inertia.cc[a, i] + s[a] * inertia.cs[a, i]
        dc[i] = d
    for p in range(len(Hv)):
        v = step.hv0[p]
        for a in range(na):
            v += c[a] * step.hvc[a, p] + s[a] * step.hvs[a, p]
        Hv[p] = v


@numba.njit(cache=True)
def _state_force(x, wv, acc_load, phi, bufs, tendons, inertia, step, nr, laws):
    """g at a state (outputs x, real state wv) at its own angle phi: the tendons' difference, the rolling bearings'
    laws beyond the bulk and, with the turning inertia, its part with the accelerations solved for ((I + H Minv) g =
    g*, ``FollowingMap.first``; H Minv by harmonic, ``_GaussStep.XA0``; a solve on H's rows only). bufs: (J, H, dc, tw)
    buffers of the coefficients' entries (``_entries``), H's (``_sparse_parts``), dc and
    the step loop's tendon buffer."""
    J, H, dc, tw = bufs
    _entries(J, phi, tendons[2], tendons[3], tendons[4], tendons[5])
    g = np.empty(nr)
    _tendon_force(g, J, x, tendons, step, tw)
    if len(laws.d0):
        bl = np.empty(nr)
        law_force(laws, np.ascontiguousarray(x[:nr]), bl)
        g += bl
    hr, hc = inertia.rows, inertia.cols
    if len(hr) == 0:
        return g
    delta = phi - inertia.p0
    _inertia_values(H, dc, delta, step, inertia)
    ned = int(np.sum(hc < 2 * nr))
    y = np.empty(len(hc))
    y[:ned] = x[hc[:ned]]
    y[ned:] = step.AE @ wv + acc_load
    for p in range(len(H)):
        g[step.hpr[p]] -= H[p] * y[step.hpc[p]]
    for i in range(len(hr)):
        g[hr[i]] -= dc[i]
    X = step.XA0.copy()
    for a in range(len(delta)):
        ca, sa, Xc, Xs = np.cos(delta[a]) - 1.0, np.sin(delta[a]), step.XAc[a], step.XAs[a]
        for m in range(X.shape[0]):
            for d in range(nr):
                X[m, d] += ca * Xc[m, d] + sa * Xs[m, d]
    # (I + rows hr of X) g_new = g: the other rows keep g, the rows hr solve (I + X[:, hr]) g_h = g_h - X_other g_other
    go = g.copy()
    go[hr] = 0.0
    A = X[:, hr] + np.eye(len(hr))
    g[hr] = np.linalg.solve(A, g[hr] - X @ go)
    return g


@numba.njit(cache=True)
def _stage_forces(step, tendons, inertia, XS, XD, phis, Js, Hv, dcs, gs, xs, tw):
    """gs = g* of each stage: the tendons' difference and the turning inertia's at the stage angles phis (their
    coefficients' entries into Js, ``_entries``; Hv, dcs) of the stage rows without g (XS plus the loads' XD); xs, tw
    buffers."""
    ns, nr, hr = phis.shape[0], len(gs) // phis.shape[0], inertia.rows
    for i in range(ns):
        _entries(Js[i], phis[i], tendons[2], tendons[3], tendons[4], tendons[5])
        for m in range(len(xs)):
            xs[m] = XS[i, m] + XD[i, m]
        gi = gs[i * nr:(i + 1) * nr]
        _tendon_force(gi, Js[i], xs, tendons, step, tw)
        if len(hr):
            _inertia_values(Hv[i], dcs[i], phis[i] - inertia.p0, step, inertia)
            for p in range(Hv.shape[1]):
                gi[step.hpr[p]] -= Hv[i, p] * xs[step.hpx[p]]
            for m in range(len(hr)):
                gi[hr[m]] -= dcs[i, m]


@numba.njit(cache=True)
def _stage_residual(g, step, Js, Hv, sy, out, zz, tw):
    """out = (H P) g of the stage forces g with each stage's own coefficients' entries Js (``_entries``) and inertia
    entries Hv (``_gauss_steps``): every stage's rows Z_i g in one product (``_GaussStep.ZS``, into zz), then per stage
    the tendons' J^T (k J e + b J e') less the start pose's J0^T (k J0 e + b J0 e') (Kv0 e + Cv0 e') and the inertia's H
    y, all by their entries; tw a buffer; ``sy``: (rows, cols, k, b, hr, turning)."""
    rows, cols, k, b, hr, turning = sy
    nx, ns, nr = step.Z.shape[1], Js.shape[0], len(out) // Js.shape[0]
    _matvec(step.ZS, g, zz)
    for i in range(ns):
        zi = zz[i * nx:(i + 1) * nx]
        o = out[i * nr:(i + 1) * nr]
        o[:] = 0.0
        _tendon_difference(o, Js[i], step.J0v, zi, rows, cols, k, b, tw)
        if turning:
            for p in range(Hv.shape[1]):
                o[step.hpr[p]] += Hv[i, p] * zi[step.hpx[p]]


@numba.njit(cache=True)
def _factor(step, Js, cosd, sind, k, b, hr, turning, ns, nr, Dks):
    """(I + H P)^-1 (``_stage_matrix``)."""
    return np.ascontiguousarray(np.linalg.inv(_stage_matrix(step, Js, cosd, sind, k, b, hr, turning, ns, nr, Dks)))


@numba.njit(cache=True)
def _stage_matrix(step, Js, cosd, sind, k, b, hr, turning, ns, nr, Dks):
    """I + H P of the stage system at the stages' coefficients Js and the inertia's harmonics cosd - 1, sind of each
    stage's angles (H Z by harmonic, no product with Z per factorisation), and the rolling bearings' laws' stiffness
    beyond the bulk's at each stage, Dks (``bearing_forces.law_tangent``; (0, 0, 0): none)."""
    n2 = ns * nr
    M = np.eye(n2)
    Z, W = step.Z, np.empty((Js.shape[1], n2))
    for i in range(ns):
        J = Js[i]
        M[i * nr:(i + 1) * nr] -= step.HP0[i]
        W[:] = 0.0  # k J Z_e + b J Z_e' then J^T of it, by J's nonzero entries along Z's rows
        for t in range(J.shape[0]):
            for j in range(nr):
                if J[t, j] != 0.0:
                    jk, jb, Ze, Zd, Wt = J[t, j] * k[t], J[t, j] * b[t], Z[i, j], Z[i, nr + j], W[t]
                    for c in range(n2):
                        Wt[c] += jk * Ze[c] + jb * Zd[c]
        for t in range(J.shape[0]):
            for j in range(nr):
                if J[t, j] != 0.0:
                    jt, Wt, Mj = J[t, j], W[t], M[i * nr + j]
                    for c in range(n2):
                        Mj[c] += jt * Wt[c]
        for r in range(len(hr) if turning else 0):  # H Z by harmonic, in place
            Mr = M[i * nr + hr[r]]
            Mr += step.HZ0[i, r]
            for a in range(cosd.shape[1]):
                ca, sa, Hc, Hs = cosd[i, a], sind[i, a], step.HZc[i, a, r], step.HZs[i, a, r]
                for c in range(n2):
                    Mr[c] += ca * Hc[c] + sa * Hs[c]
        if Dks.shape[0]:
            M[i * nr:(i + 1) * nr] += Dks[i] @ Z[i, :nr]
    return M


@numba.njit(cache=True)
def _factor_ahead(step, tendons, inertia, phis, rate, Jf, cosd, sind, Dks):
    """(inverse, angles) of the stage system (``_stage_matrix``) factorised half a refactorisation ahead: at the stage
    angles phis advanced at their rates until the fastest has turned ``refactor`` / 2, so that the steps it serves,
    until the angles have moved that far past it, are at most ``refactor`` / 2 from it (the carriers turn steadily;
    from the step's own angles the stale inverse's error grew to ``refactor``). The inverse in single precision: a
    preconditioner only (the refinements' residual is double's), its rounding (1e-7 of the correction on the NREL 5 MW
    gearbox, I + H P's condition 1.3) far below the stale angle's (1e-2 a refinement), at 0.74 of double's inverse
    and half its memory a refinement."""
    rows, cols, c0, cc, cs, which, k, b = tendons[:8]
    ns, nr, hr = phis.shape[0], Jf.shape[2], inertia.rows
    top = np.abs(rate).max() if len(rate) else 0.0
    # at most AHEAD_STEPS steps ahead: an angle that barely turns (a start from rest, a vibration about a parked
    # carrier, whose rate's sign flips) is factorised about where it is, not refactor / 2 off it, which would refactor
    # it whenever the rate turned; the min also keeps a subnormal top from making 0 * inf
    ahead = (rate * min(0.5 * step.refactor / top, AHEAD_STEPS * step.h) if top > 0.0 and step.refactor > 0.0
             else 0.0 * rate)
    for i in range(ns):
        phi = phis[i] + ahead
        _coefficients(Jf[i], phi, rows, cols, c0, cc, cs, which)
        if len(hr):
            cosd[i] = np.cos(phi - inertia.p0) - 1.0
            sind[i] = np.sin(phi - inertia.p0)
    M = _stage_matrix(step, Jf, cosd, sind, k, b, hr, len(hr) > 0, ns, nr, Dks)
    return np.ascontiguousarray(np.linalg.inv(M.astype(np.float32))), phis[0] + ahead


@numba.njit(cache=True)
def _guess_weights(c):
    """(s, s + 1) the weights of the stage forces' start guess (``_guess``): the polynomial through the last step's
    stages (times c_j - 1) and the one before's last stage (c_s - 2), at this step's stages c_i."""
    ns = len(c)
    ts = np.empty(ns + 1)
    ts[:ns], ts[ns] = c - 1.0, c[ns - 1] - 2.0
    W = np.ones((ns, ns + 1))
    for i in range(ns):
        for j in range(ns + 1):
            for m in range(ns + 1):
                if m != j:
                    W[i, j] *= (c[i] - ts[m]) / (ts[j] - ts[m])
    return W


@numba.njit(cache=True)
def _guess(g, g_last, W, nr):
    """The stage forces' start guess: the last step's stage forces g and the one before's last stage (of g_last)
    extrapolated to this step's stages (``_guess_weights``; on the NREL 5 MW fatigue case 6.9e-6 of g's largest against
    the last two steps' linear extrapolation's 5.4e-5, median)."""
    ns = W.shape[0]
    out = np.zeros(ns * nr)
    last = g_last[(ns - 1) * nr:]
    for i in range(ns):
        o = out[i * nr:(i + 1) * nr]
        for j in range(ns):
            o += W[i, j] * g[j * nr:(j + 1) * nr]
        o += W[i, ns] * last
    return out


@numba.njit(cache=True)
def _law_refine(step, inv, gs, sy, laws, XE, g0):
    """(g, iterations) of the stage forces with the rolling bearings' laws beyond the bulk at each stage's displacement
    XE[i] + Z_i g (``bearing_forces.law_force``): Newton's iteration with the last factorisation's inverse (the laws'
    tangent of its Dks) from g0, until the correction is below ``angle_follow.LAW_TOL`` of g (at most
    ``LAW_ITERATIONS``; LAW_ITERATIONS + 1: not converged). ``sy``: (Js, Hs, (rows, cols, k, b, hr, turning), hg, zz,
    tw) as ``_refine``'s (Js, Hs the coefficients' and the inertia's entries, ``_stage_residual``; hg, zz, tw
    buffers)."""
    Js, Hs, rsy, hg, zz, tw = sy
    ns, Z, nr = len(step.c), step.Z, len(g0) // len(step.c)
    bl, bi = np.empty(ns * nr), np.empty(nr)
    g = g0.copy()
    for it in range(LAW_ITERATIONS):
        _stage_residual(g, step, Js, Hs, rsy, hg, zz, tw)
        for i in range(ns):
            law_force(laws, XE[i] + Z[i, :nr] @ g, bi)
            bl[i * nr:(i + 1) * nr] = bi
        dg = np.empty(len(g))
        _matvec(inv, gs + bl - g - hg, dg)
        g = g + dg
        if np.abs(dg).max() <= LAW_TOL * np.abs(g).max():
            return g, it + 1
    return g, LAW_ITERATIONS + 1


class _SpinDrive(NamedTuple):
    """The spin speed terms' drive for ``_gauss_steps`` (``GaussFollowingMap._spin_arrays``): their B (Bs, [Re; Im]:
    the block coordinates of their force), stage j's force u_j = now_j f_now + prev_j f_prev from the step's start
    and the last step's; Minv's rows of the accelerations the turning inertia takes (Ma: the stage rows' own, and a kept
    state's by its force there; a kept state's is zero in ``first``, whose loads already hold it: Mk)."""

    Bs: np.ndarray
    now: np.ndarray
    prev: np.ndarray
    Ma: np.ndarray
    Mk: np.ndarray


class _GaussDrive(NamedTuple):
    """The loads' drive of a run for ``_gauss_steps``: of the stage rows per step and stage (XD), of the end (Der + i
    Dei) per step, of the kept states' accelerations (ADk); the step times t."""

    XD: np.ndarray
    Der: np.ndarray
    Dei: np.ndarray
    ADk: np.ndarray
    t: np.ndarray


@numba.njit(cache=True, fastmath={"reassoc", "contract"})
def _products(A, X, Y):
    """Y[k] = A X[k] for each row of X: the few vectors of a step through one matrix, read once (sums reassociated:
    rounding only; BLAS's dgemm of 2 columns measured 2.5x slower than two dgemv, this 1.5x faster)."""
    for i in range(A.shape[0]):
        if X.shape[0] == 2:
            a0, a1 = 0.0, 0.0
            for j in range(A.shape[1]):
                a0 += A[i, j] * X[0, j]
                a1 += A[i, j] * X[1, j]
            Y[0, i], Y[1, i] = a0, a1
        else:
            for k in range(X.shape[0]):
                a = 0.0
                for j in range(A.shape[1]):
                    a += A[i, j] * X[k, j]
                Y[k, i] = a


@numba.njit(cache=True)
def _stage_states(step, wr, wi, VR, VI, SG):
    """SG[i] = [Re; Im] of the stage state S_i w + sum_j Q_ij V_j (no g, no load) of the state w = wr + i wi, V_j = VR[j]
    + i VI[j] the block coordinates of stage j's explicit forces (the spin speed terms'; zeros: none): the roots
    elementwise, the rigid block (real) by its (r, r) maps; the stage rows are then one pass over Ox (``_stage_rows``)."""
    r, nw, ns = step.r, len(wr), SG.shape[0]
    for i in range(ns):
        _small(SG[i, :r], step.S1[i], wr, False)
        SG[i, nw:nw + r] = 0.0
        sr, si = step.Sr[i], step.Si[i]
        for d in range(nw - r):
            SG[i, r + d] = sr[d] * wr[r + d] - si[d] * wi[r + d]
            SG[i, nw + r + d] = sr[d] * wi[r + d] + si[d] * wr[r + d]
        for j in range(ns):
            _small(SG[i, :r], step.Q1[i, j], VR[j], True)
            qr, qi = step.Qr[i, j], step.Qi[i, j]
            for d in range(nw - r):
                SG[i, r + d] += qr[d] * VR[j, r + d] - qi[d] * VI[j, r + d]
                SG[i, nw + r + d] += qr[d] * VI[j, r + d] + qi[d] * VR[j, r + d]


@numba.njit(cache=True)
def _stage_rows(step, sdrive, wr, wi, VR, VI, U, SG, XS):
    """XS[i] = the stage rows of stage i without g or loads: of the stage state (``_stage_states``), all stages in one
    product, and the explicit forces' own accelerations (Minv u_i on the accelerations' rows, U empty: none)."""
    _stage_states(step, wr, wi, VR, VI, SG)
    _products(step.Ox, SG, XS)
    n = XS.shape[1] - sdrive.Ma.shape[0]
    for i in range(U.shape[0] if U.shape[1] else 0):
        XS[i, n:] += sdrive.Ma @ U[i]


@numba.njit(cache=True)
def _refine(step, inv, gs, sy, stats, g0):
    """g of (I + H P) g = g* with the last factorisation's inverse, refined with each stage's own coefficients from the
    guess g0 (``_guess``) until the correction, or the next one its rate predicts, is below ``refined`` of g (at most
    ``REFINEMENTS``). ``sy``: as ``_law_refine``'s."""
    Js, Hs, rsy, hg, zz, tw = sy
    n = len(g0)
    g, f, r = g0.copy(), np.empty(n), np.empty(n)
    prev = 0.0  # the last correction (none yet)
    for _ in range(REFINEMENTS):
        _stage_residual(g, step, Js, Hs, rsy, hg, zz, tw)
        for i in range(n):
            r[i] = gs[i] - g[i] - hg[i]
        _matvec(inv, r, f)
        stats[0] += 1
        d, top = 0.0, 0.0
        for i in range(n):
            g[i] += f[i]
            d, top = max(d, abs(f[i])), max(top, abs(g[i]))
        top *= step.refined
        if d <= top or d * d <= top * prev:
            break
        prev = d
    return g


@numba.njit(cache=True)
def _solved(inv, x):
    """inv x (inv single, ``_factor_ahead``)."""
    y = np.empty(len(x))
    _matvec(inv, x, y)
    return y


@numba.njit(cache=True, fastmath={"reassoc", "contract"})
def _matvec(A, x, y):
    """y = A x (no temporaries; A single or double, the sums double's)."""
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        y[i] = s


@numba.njit(cache=True)
def _small(y, A, x, add):
    """y = A x[:len(y)], or y += it (``add``), of a small square A (the rigid block's; loops, no temporaries)."""
    for i in range(len(y)):
        v = y[i] if add else 0.0
        for j in range(len(y)):
            v += A[i, j] * x[j]
        y[i] = v


@numba.njit(cache=True)
def _end(step, wr, wi, g, VR, VI, der, dei):
    """The step's end: R w + the loads' drive (der + i dei) + sum_j E_j (V_j + B g_j), V_j = VR[j] + i VI[j] the
    explicit forces' block coordinates (``_stage_states``), E_j's roots elementwise and its rigid block (real)."""
    r, nw, ns = step.r, len(wr), VR.shape[0]
    UB = np.empty((ns, 2 * nw))  # [Re; Im] B g_j of each stage, plus V_j
    _products(step.Bg, g.reshape(ns, -1), UB)
    UR, UI = UB[:, :nw], UB[:, nw:]
    UR += VR
    UI += VI
    nwr, nwi = np.empty(nw), np.zeros(nw)
    if r:
        nwr[:r] = der[:r]
        _small(nwr[:r], step.R1, wr, True)
        for j in range(ns):
            _small(nwr[:r], step.E1[j], UR[j], True)
    Rr, Ri = step.Rr, step.Ri
    for d in range(nw - r):
        x, y = Rr[d] * wr[r + d] - Ri[d] * wi[r + d] + der[r + d], Rr[d] * wi[r + d] + Ri[d] * wr[r + d] + dei[r + d]
        for j in range(ns):
            er, ei = step.Er[j, d], step.Ei[j, d]
            x += er * UR[j, r + d] - ei * UI[j, r + d]
            y += er * UI[j, r + d] + ei * UR[j, r + d]
        nwr[r + d], nwi[r + d] = x, y
    return nwr, nwi


@numba.njit(cache=True)
def _spin_step(spin, sdrive, wr, wi, delta, first, fresh, fs_now, fs_prev, work, U, t):
    """The spin speed terms' part of a step (``_SpinDrive``): -c_spin at the step's start state (wr, wi), its turning
    angles turned by delta (fs_now, unless not ``fresh``: already there from the kept state; the last step's fs_prev,
    held on the ``first`` step), extrapolated to the stages (U[j] = u_j); their block coordinates into (VR, VI) of
    ``work`` (dvs, svals, V, VR, VI, B2: the step loop's buffers) from those of f_now and f_prev (B2[0], B2[1]: one
    product a step, f_prev's the last step's f_now's); fs_prev and B2[1] move on."""
    if fresh:
        _spin_at(fs_now, spin, wr, wi, delta, work[0], work[1], t)
    V, VR, VI, B2 = work[2], work[3], work[4], work[5]
    _products(sdrive.Bs, fs_now.reshape(1, -1), B2[:1])
    if first:
        fs_prev[:] = fs_now
        B2[1] = B2[0]
    for j in range(U.shape[0]):
        U[j] = sdrive.now[j] * fs_now + sdrive.prev[j] * fs_prev
        V[j] = sdrive.now[j] * B2[0] + sdrive.prev[j] * B2[1]
    fs_prev[:] = fs_now
    B2[1] = B2[0]
    VR[:], VI[:] = V[:, :len(wr)], V[:, len(wr):]


@numba.njit(cache=True)
def _gauss_steps(step, tendons, inertia, wr, wi, drive, keep, out, stats, laws, spin, sdrive):  # pragma: no cover
    """``GaussFollowingMap.run``'s steps, compiled: per step the stage angles predicted, each stage's coefficients and
    inertia there, the stage rows without g (``_stage_rows`` plus the loads' drive), the s nl solve for the stage
    forces (factorised when the angles moved ``refactor``, ``_refine``), the end state (``_end``); at the kept steps
    (``keep``, into ``out``: ``angle_follow._Kept``) the state and its own g (``_state_force``). ``stats``: the
    refinements and factorisations counted; ``laws``: the rolling bearings' laws at the stages (``_law_refine``; empty:
    none), their tangent taken afresh once a step needed more than ``LAW_REFACTOR`` iterations; ``spin``, ``sdrive``:
    the spin speed terms (``angle_follow._Spin``, ``_SpinDrive``; empty: none), explicit, at each step's start and
    extrapolated to its stages, their force at the kept states into ``out``'s last field."""
    rows, cols, c0, cc, cs, which, k, b, L0, q0R, f0, Kv0, Cv0, q0a, v0a = tendons
    XD, Der, Dei, ADk, t = drive
    out_re, out_im, G, Gsp = out
    nsp, nsr = len(spin.value), sdrive.Bs.shape[1]
    fs_now, fs_prev, U, V = np.zeros(nsr), np.zeros(nsr), np.zeros((len(step.c), nsr)), np.empty((len(step.c), sdrive.Bs.shape[0]))
    dvs, svals, B2 = np.empty(spin.Or.shape[0] + len(spin.ai)), np.empty(nsp), np.empty((2, sdrive.Bs.shape[0]))
    cn, h, Oe = step.c, step.h, step.Oe
    ns, nr, na, nw = len(cn), len(q0R), len(q0a), len(wr)
    hr = inertia.rows
    turning = len(hr) > 0
    nt = int(rows.max()) + 1 if len(rows) else 0
    Js = np.zeros((ns, len(rows)))  # each stage's coefficients' entries (``_entries``)
    Hs = np.zeros((ns, len(step.hv0)))  # the turning inertia's entries at each stage (``_sparse_parts``)
    dcs = np.zeros((ns, len(hr)))
    H1, dc1 = np.empty(len(step.hv0)), np.empty(len(hr))
    xs, tw, zz = np.empty(step.Ox.shape[0]), np.empty((4, nt)), np.empty(step.ZS.shape[0])
    rsy = (rows, cols, k, b, hr, turning)
    cosd, sind, Jf, wx = np.zeros((ns, na)), np.zeros((ns, na)), np.zeros((ns, nt, nr)), _guess_weights(cn)
    Jk, wv = np.zeros(len(rows)), np.empty(2 * nw)
    inv, at = np.eye(ns * nr).astype(np.float32), np.full(na, np.inf)
    gs, hg = np.empty(ns * nr), np.empty(ns * nr)
    XS, SG, VR, VI = np.empty((ns, step.Ox.shape[0])), np.empty((ns, 2 * nw)), np.zeros((ns, nw)), np.zeros((ns, nw))
    phis = np.empty((ns, na))
    nb = len(laws.d0)
    Dks, XE = np.zeros((ns, nr, nr) if nb else (0, 0, 0)), np.zeros((ns, nr))
    law_iters, g, g_last = LAW_ITERATIONS + 1, np.zeros(ns * nr), np.zeros(ns * nr)
    Oang = np.ascontiguousarray(Oe[2 * nr:])
    wv[:nw], wv[nw:] = wr, wi
    xa = Oang @ wv  # the angles and their rates (displacements from the start spin)
    rate_prev = xa[na:].copy()
    j = 0
    if len(keep) and keep[0] == 0:
        x = Oe @ wv
        if nsp:  # the spin force first: the accelerations the turning inertia takes there feel it as the step's did
            _spin_at(Gsp[0], spin, wr, wi, q0a + v0a * t[0] + x[2 * nr:2 * nr + na] - spin.p0, dvs, svals, t[0])
            fs_now[:] = Gsp[0]  # the first step's start
        G[0] = _state_force(x, wv, ADk[0] + sdrive.Mk @ Gsp[0], q0a + v0a * t[0] + x[2 * nr:2 * nr + na],
                            (Jk, H1, dc1, tw), tendons, inertia, step, nr, laws)
        out_re[0], out_im[0] = wr, wi
        j = 1
    for s in range(len(t) - 1):
        acc = (xa[na:] - rate_prev) / h if s > 0 else np.zeros(na)
        if nsp:  # -c_spin at the step's start (a kept state's: already there), extrapolated to the stages from the
            _spin_step(spin, sdrive, wr, wi, q0a + v0a * t[s] + xa[:na] - spin.p0, s == 0,  # last step's
                       j == 0 or keep[j - 1] != s, fs_now, fs_prev, (dvs, svals, V, VR, VI, B2), U, t[s])
        _stage_rows(step, sdrive, wr, wi, VR, VI, U, SG, XS)
        for i in range(ns):
            ch = cn[i] * h
            for a in range(na):
                phis[i, a] = q0a[a] + v0a[a] * (t[s] + ch) + xa[a] + ch * xa[na + a] + 0.5 * ch * ch * acc[a]
        _stage_forces(step, tendons, inertia, XS, XD[s], phis, Js, Hs, dcs, gs, xs, tw)
        guess = _guess(g, g_last, wx, nr) if s > 1 else g
        fresh = nb > 0 and law_iters > LAW_REFACTOR
        for i in range(ns if nb else 0):  # the stages' displacements without g; the laws' tangent there when due
            XE[i] = XS[i, :nr] + XD[s, i, :nr]
            if fresh:
                law_tangent(laws, XE[i] + step.Z[i, :nr] @ guess, Dks[i])
        if s == 0 or fresh or (na > 0 and np.abs(phis[0] - at).max() > 0.5 * step.refactor):
            inv, at = _factor_ahead(step, tendons, inertia, phis, v0a + xa[na:], Jf, cosd, sind, Dks)
            stats[1] += 1
        g_last = g
        if nb:
            g, law_iters = _law_refine(step, inv, gs, (Js, Hs, rsy, hg, zz, tw), laws, XE,
                                       guess if s else _solved(inv, gs))
            if law_iters > LAW_ITERATIONS:
                laws.stats[2] += 1
        else:
            g = _refine(step, inv, gs, (Js, Hs, rsy, hg, zz, tw), stats, guess if s > 1 else _solved(inv, gs))
        wr, wi = _end(step, wr, wi, g, VR, VI, Der[s], Dei[s])
        if s % 256 == 0:
            _flush(wr, wi, step.tiny)
        wv[:nw], wv[nw:] = wr, wi
        rate_prev = xa[na:].copy()
        xa = Oang @ wv
        if j < len(keep) and keep[j] == s + 1:
            x = Oe @ wv
            if nsp:
                _spin_at(Gsp[j], spin, wr, wi, q0a + v0a * t[s + 1] + x[2 * nr:2 * nr + na] - spin.p0, dvs, svals, t[s + 1])
                fs_now[:] = Gsp[j]  # the next step's start
            G[j] = _state_force(x, wv, ADk[j] + sdrive.Mk @ Gsp[j], q0a + v0a * t[s + 1] + x[2 * nr:2 * nr + na],
                                (Jk, H1, dc1, tw), tendons, inertia, step, nr, laws)
            out_re[j], out_im[j] = wr, wi
            j += 1


__all__ = ["EXP_STIFF", "GaussFollowingMap", "STAGES", "exp_collocation", "gauss_errors", "gauss_mode_errors", "gauss_root",
           "gauss_tableau", "held_map", "held_root_errors", "held_rule_errors", "lagrange_coefficients", "pade_roots",
           "phi_moments"]
