"""The equations of motion linearised about a steadily turning trajectory, exact, term by term from MuJoCo.

The reference is the rigid spin q*(t) = q0 + v0 t (every carrier and shaft at its constant speed, v0 a
zero-strain motion: J(phi) v0 = 0 for every tendon); the state is q = q* + e, v = v0 + e'. MuJoCo's equations
(the turning tendon coefficients refreshed at the current carrier angles, as every transient run does) are

    M(q) qacc = F(q, v) = qfrc_passive(q, v) - qfrc_bias(q, v) + f,

and their linearisation about the reference at any instant (exact to first order in e, e') is

    M* e'' + (C_s + G) e' + (K_s + K_phi + K_b + K_a) e = M* a* + df,      a* = M*^-1 F(q*, v0),

every matrix taken at the reference pose q*(t), so periodic in the carrier angles:

- ``M``: ``mj_fullM`` at q*: the carrier's ground-frame translation couples to the carrier-frame motion of its
  planets by m R(phi) (and to the carrier's spin by m R'(phi) (r + u));
- ``C_s``: the dampers, ``tendon_damping`` J(phi)^T b J(phi) + ``dof_damping`` (analytic);
- ``G`` = d qfrc_bias / dv at (q*, v0): Coriolis and gyroscopic terms at the reference speed (the bias is
  quadratic in v, so the central difference is exact at any step);
- ``K_s``: the springs, J(phi)^T k J(phi) + ``jnt_stiffness`` (analytic, the tendon coefficients at q*);
- ``K_phi``: the springs' dependence on the angle through their coefficients (the column of each turning angle:
  J'(phi)^T [k (J q - L0) + b J v] + J^T [k J' q + b J' v]); nonzero only where the reference deflects a turning
  spring or a translation: a side load;
- ``K_b`` = d qfrc_bias / dq at (q*, v0): the centripetal terms of the reference speed (central differences);
- ``K_a`` = d(M(q) a*) / dq at q*: the mass matrix's dependence on the pose times the reference's acceleration
  a* (zero only where q* itself is a solution);
- ``M* a*`` = F(q*, v0): the force the reference motion leaves unbalanced (the springs' deflection at q0 seen at
  the turned coefficients, the centrifugal loads, the applied ones); ``df`` a change of the applied loads.

The start-pose linearisation (``transient.linear_map.LinearEquations``, the angles followed in the tendons by
``transient.angle_follow``) holds M, G, K_b, K_a and the bias part of F at the start pose: what it leaves out is
the difference of those terms between the turned pose and the start (``docs/turning_linearisation.md`` has the
numbers). ``turning_terms`` evaluates every term at one state; ``PeriodicTerms`` tabulates them by their harmonics
in one turning angle (a single carrier: Lin & Parker's stage) for a time-domain model. The terms are the shared
linearisation (``analysis.linear.linearise_state``) split: its K is K_s + K_b, its C is C_s + G, its M and F0 are
M and F (tests/test_shared_linearisation.py, to 3e-13); they are taken apart here, because the bias part is ~1e-7
of the mesh stiffness and a difference of the total would lose it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..mjcf.builder import CompiledDriveTrain

H_Q = 1e-5  # central-difference step in position (m, rad): truncation ~ (h / r)^2 / 6 ~ 1e-9 on 0.05 m radii
H_V = 1.0  # in velocity (m/s, rad/s): the bias is quadratic in v, the difference exact at any step


@dataclass(frozen=True)
class TurningTerms:
    """Every term of the equations linearised at one state (q, v) under the applied force f (all (nv,) or (nv, nv),
    MuJoCo's DOF order; module docstring for what each is and where it comes from)."""

    q: np.ndarray
    v: np.ndarray
    f: np.ndarray
    M: np.ndarray
    F: np.ndarray  # qfrc_passive - qfrc_bias + f at (q, v)
    bias: np.ndarray  # qfrc_bias at (q, v): the centrifugal (and gravity) part of -F
    a: np.ndarray  # qacc at (q, v): M^-1 F
    K_s: np.ndarray
    K_phi: np.ndarray
    C_s: np.ndarray
    K_b: np.ndarray
    G: np.ndarray
    K_a: np.ndarray

    @property
    def K(self) -> np.ndarray:
        """(nv, nv) the whole stiffness: minus d(F - M a)/dq."""
        return self.K_s + self.K_phi + self.K_b + self.K_a

    @property
    def C(self) -> np.ndarray:
        """(nv, nv) the whole damping: minus dF/dv."""
        return self.C_s + self.G

    def acceleration(self, dq: np.ndarray, dv: np.ndarray, df: np.ndarray | None = None, *,
                     drop: tuple[str, ...] = ()) -> np.ndarray:
        """(k, nv) the linear change of qacc for the changes dq, dv (k, nv) of the state (and df (k, nv) of the
        applied force): M^-1 (df - K dq - C dv). ``drop`` leaves out the named terms (``K_phi``, ``K_b``, ``K_a``,
        ``G``; what a model without them predicts)."""
        K = sum(getattr(self, n) for n in ("K_s", "K_phi", "K_b", "K_a") if n not in drop)
        C = sum(getattr(self, n) for n in ("C_s", "G") if n not in drop)
        rhs = -(np.atleast_2d(dq) @ K.T) - np.atleast_2d(dv) @ C.T
        if df is not None:
            rhs = rhs + np.atleast_2d(df)
        return np.linalg.solve(self.M, rhs.T).T


class _State:
    """MuJoCo at a state of ``cdt`` with the turning tendon coefficients refreshed at its angles; the model's own
    coefficients are restored by ``close``."""

    def __init__(self, cdt: CompiledDriveTrain):
        self.cdt, self.m = cdt, cdt.model
        self.d = mujoco.MjData(self.m)
        self.saved = self.m.wrap_prm.copy()

    def forward(self, q: np.ndarray, v: np.ndarray, f: np.ndarray) -> mujoco.MjData:
        d = self.d
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q, v, f
        self.cdt.refresh(d)
        mujoco.mj_forward(self.m, d)
        return d

    def close(self) -> None:
        self.m.wrap_prm[:] = self.saved


def qacc(cdt: CompiledDriveTrain, q: np.ndarray, v: np.ndarray, f: np.ndarray | None = None) -> np.ndarray:
    """(k, nv) MuJoCo's qacc at the states q, v (k, nv) (or (nv,)) under the applied generalised force f, the
    turning coefficients refreshed at each state's angles (what a run's integration sees)."""
    q, v = np.atleast_2d(q), np.atleast_2d(v)
    f = np.zeros(cdt.nv) if f is None else f
    s = _State(cdt)
    try:
        return np.array([s.forward(qi, vi, f).qacc.copy() for qi, vi in zip(q, v)])
    finally:
        s.close()


def tendon_jacobians(cdt: CompiledDriveTrain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(J, dJ) (ntendon, nv) and (nangles, ntendon, nv): the tendon coefficients at the angles of q and their
    derivatives with respect to each turning angle (``cdt.turning_angles()`` order), exact (c0 + cc cos + cs sin)."""
    m = cdt.model
    J = np.zeros((m.ntendon, m.nv))
    of_wrap = np.searchsorted(m.tendon_adr, np.arange(m.nwrap), side="right") - 1
    col = m.jnt_dofadr[m.wrap_objid]
    prm = m.wrap_prm.copy()
    angles = cdt.turning_angles()
    dJ = np.zeros((len(angles), m.ntendon, m.nv))
    rot = cdt.rotating_coefficients()
    if rot is not None:
        phi = q[rot.qpos_index]
        prm[rot.wrap_index] = rot.c0 + rot.cc * np.cos(phi) + rot.cs * np.sin(phi)
        which = np.searchsorted(angles, rot.qpos_index)
        np.add.at(dJ, (which, of_wrap[rot.wrap_index], col[rot.wrap_index]),
                  -rot.cc * np.sin(phi) + rot.cs * np.cos(phi))
    np.add.at(J, (of_wrap, col), prm)
    return J, dJ


def spring_terms(cdt: CompiledDriveTrain, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    """(K_s, K_phi, C_s) (nv, nv) at (q, v), analytic from the tendon coefficients and joint springs (module
    docstring); linear springs only (a dead band is refused)."""
    m = cdt.model
    if m.ntendon and np.any(m.tendon_lengthspring[:, 1] > m.tendon_lengthspring[:, 0]):
        raise ValueError("a tendon spring has a dead band: not linear")
    J, dJ = tendon_jacobians(cdt, q)
    k, b, L0 = m.tendon_stiffness, m.tendon_damping, m.tendon_lengthspring[:, 0]
    K_s = J.T @ (k[:, None] * J)
    C_s = J.T @ (b[:, None] * J)
    K_s[m.jnt_dofadr, m.jnt_dofadr] += m.jnt_stiffness
    C_s[np.diag_indices(m.nv)] += m.dof_damping
    K_phi = np.zeros((m.nv, m.nv))
    tension = k * (J @ q - L0) + b * (J @ v)  # (ntendon,) minus the tendons' forces
    for i, a in enumerate(cdt.turning_angles()):
        K_phi[:, a] = dJ[i].T @ tension + J.T @ (k * (dJ[i] @ q) + b * (dJ[i] @ v))
    return K_s, K_phi, C_s


def turning_terms(cdt: CompiledDriveTrain, q: np.ndarray, v: np.ndarray, f: np.ndarray | None = None, *,
                  h_q: float = H_Q, h_v: float = H_V) -> TurningTerms:
    """Every term of the linearised equations at the state (q, v) (nv,) under the applied force f (nv,), from
    MuJoCo (mass matrix, bias forces and their derivatives) and the analytic spring assembly (module docstring).
    Cost: 4 nv + 1 ``mj_forward`` calls. Scalar joints only (nq = nv)."""
    m = cdt.model
    if m.nq != m.nv:
        raise ValueError("scalar joints only (nq = nv)")
    nv = m.nv
    q, v = np.asarray(q, float), np.asarray(v, float)
    f = np.zeros(nv) if f is None else np.asarray(f, float)
    s = _State(cdt)
    try:
        d = s.forward(q, v, f)
        M = np.zeros((nv, nv))
        mujoco.mj_fullM(m, d, M)
        F = d.qfrc_passive - d.qfrc_bias + f
        a, bias = d.qacc.copy(), d.qfrc_bias.copy()
        K_b, G, K_a = np.zeros((nv, nv)), np.zeros((nv, nv)), np.zeros((nv, nv))
        Ma = np.zeros(nv)
        for i in range(nv):
            cols = []
            for sign in (1.0, -1.0):
                qi = q.copy()
                qi[i] += sign * h_q
                di = s.forward(qi, v, f)
                mujoco.mj_mulM(m, di, Ma, a)
                cols.append((di.qfrc_bias.copy(), Ma.copy()))
            K_b[:, i] = (cols[0][0] - cols[1][0]) / (2 * h_q)
            K_a[:, i] = (cols[0][1] - cols[1][1]) / (2 * h_q)
            vi = v.copy()
            vi[i] += h_v
            cp = s.forward(q, vi, f).qfrc_bias.copy()
            vi[i] -= 2 * h_v
            G[:, i] = (cp - s.forward(q, vi, f).qfrc_bias) / (2 * h_v)
    finally:
        s.close()
    K_s, K_phi, C_s = spring_terms(cdt, q, v)
    return TurningTerms(q, v, f, 0.5 * (M + M.T), F, bias, a, K_s, K_phi, C_s, K_b, G, K_a)


SPIN_STEP = 10.0  # rad/s (m/s) of the second differences of the bias in velocity (exact: the bias is quadratic in v)


def bias_velocity_hessian(cdt: CompiledDriveTrain, q: np.ndarray, v: np.ndarray, dofs) -> np.ndarray:
    """(len(dofs), nv, nv) G_s = dG / dv_s = d^2 qfrc_bias / dv_s dv at the pose q for each DOF s of ``dofs``: how the
    Coriolis and gyroscopic matrix G changes with the speed of s (G is linear in v, the bias quadratic, so the
    second differences are exact at any step; ``v`` only fixes where they are taken). The linearisation about the
    start speed v0 holds G(v0); with the spins' speeds moved by a (a grid fault: the high-speed shaft's by 10 %) the
    bias differs from it by a^T Gamma a + 2 a^T Gamma b (b the other DOFs' speed deviation, Gamma = G_s / 2 per s),
    which ``transient.angle_follow.SpinSpeedTerms`` adds. Only the columns j on a common path to the root with s
    (``tree_related``) are differenced: a body's bias force is quadratic in the speeds of the DOFs on its own path, so the
    others are zero (on NREL 5 MW 7.6 of 247 a spin; at a random pose and speed of five shipped models their differences
    read at most 1.4e-14 of the largest entry, round-off that ``SpinSpeedTerms`` drops below 1e-12). Cost: the related
    pairs + their columns + len(dofs) + 1 ``mj_rne`` calls (nv (len(dofs) + 1) + len(dofs) + 1 before: about 0.2 CPU-s
    a pose on NREL, five poses a run)."""
    m = cdt.model
    d = mujoco.MjData(m)
    d.qpos[:] = np.asarray(q, float)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    out = np.zeros(m.nv)

    def bias(u):
        d.qvel[:] = u
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, out)
        return out.copy()

    h, nv = SPIN_STEP, m.nv
    v = np.asarray(v, float)
    b0 = bias(v)
    eye = np.eye(nv)
    related = tree_related(m)[np.asarray(dofs, int)]  # (len(dofs), nv)
    bj = {j: bias(v + h * eye[j]) for j in np.flatnonzero(related.any(axis=0))}
    H = np.zeros((len(dofs), nv, nv))
    for i, s in enumerate(dofs):
        vs = v + h * eye[s]
        bs = bias(vs)
        for j in np.flatnonzero(related[i]):
            H[i, :, j] = (bias(vs + h * eye[j]) - bs - bj[j] + b0) / (h * h)
    return H


def tree_related(m: mujoco.MjModel) -> np.ndarray:
    """(nv, nv) bool: DOFs s and j lie on one path to the root of MuJoCo's kinematic tree (one is the other or among its
    ancestors, ``dof_parentid``)."""
    out = np.eye(m.nv, dtype=bool)
    for j in range(m.nv):
        k = m.dof_parentid[j]
        while k >= 0:
            out[j, k] = out[k, j] = True
            k = m.dof_parentid[k]
    return out


MASS_STEP = 1e-6  # m (rad) of the central differences of the mass matrix in the pose (M is smooth: trig in the angles)


def mass_pose_derivative(cdt: CompiledDriveTrain, q: np.ndarray, dofs, skip=()) -> np.ndarray:
    """(len(dofs), nv, nv) T_s[r, c] = d M[r, s] / d q_c at the pose q for each DOF s of ``dofs`` (central differences
    of ``mj_fullM``, every DOF c but those in ``skip``, left zero): how the mass matrix's columns of s change with the
    displacements. After a load change the spins accelerate (the NREL 5 MW grid fault: the high-speed shaft by up to
    530 rad/s^2) while the carriers tilt and the planets sit off their start pose: the inertial force of that
    acceleration through the displaced masses, -sum_s a_s T_s e (the Euler force m a x e of a planet), which the
    start-pose equations (M at the start pose, turned) have not; ``transient.angle_follow.SpinSpeedTerms`` adds it.
    Cost: 2 (nv - len(skip)) ``mj_fullM`` calls."""
    m = cdt.model
    d = mujoco.MjData(m)
    nv, dofs = m.nv, np.asarray(dofs, np.int64)
    q = np.asarray(q, float)
    M = np.zeros((nv, nv))

    def columns(x):
        d.qpos[:] = x
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fullM(m, d, M)
        return M[:, dofs].T.copy()

    out = np.zeros((len(dofs), nv, nv))
    for c in np.setdiff1d(np.arange(nv), np.asarray(skip, np.int64)):
        dq = np.zeros(nv)
        dq[c] = MASS_STEP
        out[:, :, c] = (columns(q + dq) - columns(q - dq)) / (2 * MASS_STEP)
    return out


def mujoco_rk4(cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray, f: np.ndarray, h: float, duration: float,
               every: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, Q, V) of MuJoCo's RK4 at step h from (q0, v0) under the constant applied force f, the turning
    coefficients at each step's middle angle, every ``every``-th step kept (the model's options are changed; its
    coefficients are restored)."""
    m = cdt.model
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q0, v0, f
    saved = (m.opt.integrator, m.opt.timestep, m.wrap_prm.copy())
    m.opt.integrator, m.opt.timestep = mujoco.mjtIntegrator.mjINT_RK4, h
    rot = cdt.rotating_coefficients()
    Q, V = [np.array(q0, float)], [np.array(v0, float)]
    try:
        for s in range(int(round(duration / h))):
            phi = d.qpos[rot.qpos_index] + 0.5 * h * d.qvel[rot.qpos_index]
            m.wrap_prm[rot.wrap_index] = rot.c0 + rot.cc * np.cos(phi) + rot.cs * np.sin(phi)
            mujoco.mj_step(m, d)
            if (s + 1) % every == 0:
                Q.append(d.qpos.copy())
                V.append(d.qvel.copy())
    finally:
        m.opt.integrator, m.opt.timestep, m.wrap_prm[:] = saved
    return np.arange(len(Q)) * h * every, np.array(Q), np.array(V)


def reference(q0: np.ndarray, v0: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(q*, v*) (nv,) of the rigid spin at time t."""
    return q0 + v0 * t, np.array(v0, float)


FIELDS = ("M", "F", "bias", "K_s", "K_phi", "C_s", "K_b", "G", "K_a")


@dataclass(frozen=True)
class PeriodicTerms:
    """The terms of ``turning_terms`` along the reference q*(t) = q0 + v0 t of a drive train with one turning angle
    (its rate w = v0[angle] != 0), by their Fourier series in that angle: X(phi) = sum_n X_n exp(i n (phi - phi0)),
    |n| <= ``harmonics``. ``coef[name]`` (2 harmonics + 1, ...) complex; ``residual``: the largest difference,
    relative to the term's largest entry, between the series and MuJoCo at an angle off the sampling grid."""

    q0: np.ndarray
    v0: np.ndarray
    f: np.ndarray
    angle: int
    harmonics: int
    coef: dict
    residual: dict

    def at(self, name: str, phi: float) -> np.ndarray:
        """The term ``name`` at the carrier angle phi (rad)."""
        n = np.arange(-self.harmonics, self.harmonics + 1)
        w = np.exp(1j * n * (phi - self.q0[self.angle]))
        return np.tensordot(w, self.coef[name], axes=1).real

    def time(self, phi: float) -> float:
        """The time at which the reference reaches the angle phi."""
        return (phi - self.q0[self.angle]) / self.v0[self.angle]


def periodic_terms(cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray, f: np.ndarray | None = None, *,
                   harmonics: int = 4, check_at: float = 0.3) -> PeriodicTerms:
    """``PeriodicTerms`` sampled at 2 harmonics + 2 angles over one turn (one more, ``check_at`` rad off the grid,
    measures the truncation). The terms are trigonometric polynomials of low order in the carrier angle (m R(phi):
    first; J(phi)^T k J(phi): second; the reference force J^T k J q0: third), so 4 harmonics are exact."""
    angles = cdt.turning_angles()
    if len(angles) != 1:
        raise ValueError(f"periodic_terms takes one turning angle (this model has {len(angles)})")
    a = int(angles[0])
    w = float(v0[a])
    if w == 0.0:
        raise ValueError("the turning angle does not turn (v0 = 0 there)")
    N = 2 * harmonics + 1
    n = np.arange(-harmonics, harmonics + 1)
    samples = [turning_terms(cdt, *reference(q0, v0, 2 * np.pi * j / N / w), f) for j in range(N)]
    E = np.exp(-1j * np.outer(n, 2 * np.pi * np.arange(N) / N)) / N  # (harmonics, samples)
    coef = {k: np.tensordot(E, np.array([getattr(s, k) for s in samples]), axes=1) for k in FIELDS}
    out = PeriodicTerms(np.asarray(q0, float), np.asarray(v0, float), np.zeros(cdt.nv) if f is None else f, a,
                        harmonics, coef, {})
    check = turning_terms(cdt, *reference(q0, v0, check_at / w), f)
    for k in FIELDS:
        X = getattr(check, k)
        out.residual[k] = float(np.abs(out.at(k, q0[a] + check_at) - X).max() / max(np.abs(X).max(), 1e-300))
    return out


__all__ = ["FIELDS", "PeriodicTerms", "TurningTerms", "bias_velocity_hessian", "mass_pose_derivative", "mujoco_rk4", "periodic_terms", "qacc",
           "reference", "spring_terms", "tendon_jacobians", "tree_related", "turning_terms"]
