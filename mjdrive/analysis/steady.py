"""Steady rigid spinning under balanced torques: the start state of a transient without a start-up shock.

The drive train turns along its rigid-body (zero-strain) rotation at a given carrier or shaft speed,
deflected by the applied torques and by the centrifugal loads of the spinning planets (MuJoCo's
``qfrc_bias`` at that speed), so that ``mj_step`` from this state stays in equilibrium.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np
import scipy.linalg

from ..mjcf.builder import CompiledDriveTrain
from .linear import ZERO_EIGEN_RTOL, analytic_matrices, mass_matrix, rigid_body_modes, tie_basis


@dataclass(frozen=True)
class SteadyState:
    """Arrays (nv,) to put in MjData: ``qpos``, ``qvel`` and ``qfrc_applied`` (the torques)."""

    qpos: np.ndarray
    qvel: np.ndarray
    qfrc_applied: np.ndarray

    def apply(self, data: mujoco.MjData) -> None:
        data.qpos[:] = self.qpos
        data.qvel[:] = self.qvel
        data.qfrc_applied[:] = self.qfrc_applied


def rigid_rotation(cdt: CompiledDriveTrain, component: str) -> np.ndarray:
    """The zero-strain motion with unit spin of ``component`` (nv,), or ValueError if it has none."""
    zero = rigid_body_modes(cdt)
    if zero.shape[1] == 0:
        raise ValueError("the drive train has no rigid-body rotation (every member is held)")
    dof = cdt.components[component].dofs.get("spin")
    if dof is None:
        raise ValueError(f"'{component}' has no spin DOF")
    row = zero[dof]
    if np.abs(row).max() < 1e-12:
        raise ValueError(f"'{component}' does not turn in any rigid-body motion of the drive train")
    coef = np.linalg.lstsq(row[None, :], [1.0], rcond=None)[0]
    return zero @ coef


def steady_spin_state(
    cdt: CompiledDriveTrain,
    *,
    component: str,
    speed: float,
    torques: dict[str, float],
    iterations: int = 3,
) -> SteadyState:
    """qpos, qvel and the applied generalised force for spinning at ``speed`` (rad/s of ``component``) under ``torques`` (N m on named spins).

    The torques must do no net work on the rigid-body rotation (a balanced load case), otherwise the
    drive train would accelerate; ValueError says by how much they are out of balance.
    """
    m = cdt.model
    mode = rigid_rotation(cdt, component)
    f = np.zeros(m.nv)
    for name, tq in torques.items():
        if name not in cdt.components or "spin" not in cdt.components[name].dofs:
            raise ValueError(f"torques: '{name}' is not a component with a spin DOF")
        f[cdt.components[name].dofs["spin"]] += tq
    scale = max(np.abs(f).max() * np.abs(mode).max(), 1e-300)
    if abs(mode @ f) > 1e-9 * scale:
        raise ValueError(f"torques are not balanced: net power {mode @ f * speed:.6g} W at this speed")
    qvel = mode * speed
    with at_pose(cdt):  # the deflection about the zero pose, whatever pose the model's coefficients were at
        K, _ = analytic_matrices(cdt)
        T = tie_basis(cdt)
        q = _deflection(cdt, f, T, T.T @ K @ T, qvel=qvel, iterations=iterations)
    return SteadyState(qpos=q, qvel=qvel, qfrc_applied=f)


def quasi_static_state(cdt: CompiledDriveTrain, f: np.ndarray, *, qvel: np.ndarray | None = None,
                       M: np.ndarray | None = None, K: np.ndarray | None = None,
                       rigid: list | None = None) -> np.ndarray:
    """Elastic deflection under the generalised force ``f`` (nv,) with inertia relief.

    The part of ``f`` that accelerates the free rigid-body motions is balanced by their d'Alembert
    inertia (f_eff = f - M Z (Z^T M Z)^-1 Z^T f), and the deflection is the minimum-norm solution
    of K u = f_eff - qfrc_bias (centrifugal loads at ``qvel``): the state a slow load would leave.
    The factorisation is kept for the next call with the same matrices (a run's summary solves one per
    channel peak). ``rigid``: a one-item list holding the rigid-body basis (nv, k) of an earlier call on the same
    model (or empty: filled here), tried first (``_StaticSolver``): a run's summary solves at each channel peak's pose,
    whose zero-strain motions are the same (NREL: spans within 1.2e-9 over turned poses), and their eigenproblem was
    most of each solve.

    The model's carrier-dependent tendon coefficients are used as the caller set them (refresh them at the pose
    wanted first: ``at_pose``) and are as they were on return (the bias iterations refresh them at the deflected
    pose inside).
    """
    with _keeping_coefficients(cdt):
        M = mass_matrix(cdt) if M is None else M
        K = analytic_matrices(cdt)[0] if K is None else K
        solver = _static_solver(cdt, M, K, rigid[0] if rigid else None)
        if rigid is not None and not rigid:
            rigid.append(solver.T @ solver.Z)
        return _deflection(cdt, f, solver.T, solver, qvel=qvel, iterations=3, relieve=solver.relieve)


@contextmanager
def _keeping_coefficients(cdt: CompiledDriveTrain):
    """The model's carrier-dependent tendon coefficients as they were on entry, restored on leaving."""
    saved = cdt.model.wrap_prm.copy()
    try:
        yield
    finally:
        cdt.model.wrap_prm[:] = saved


@contextmanager
def at_pose(cdt: CompiledDriveTrain):
    """The carrier-dependent tendon coefficients at the zero pose (where the static deflections of a run's start
    are taken) while inside; the caller's (whatever pose a probe or a run left them at) restored
    on leaving, so that what is computed inside depends on the pose only, not on what ran before."""
    with _keeping_coefficients(cdt):
        if cdt.has_rotating_coefficients():
            cdt.refresh(mujoco.MjData(cdt.model))  # qpos = 0
        yield


# a rigid-body basis of another pose is reused where |K Z| stays below this of |K| |Z|. NREL 5 MW's turned poses
# read about 1.2e-9 (the 600 s fatigue case cut to 40 s: at 1e-10, 36 of its summary's 47 static solves fell back to the
# eigenproblems, 1.92 CPU-s; at 1e-8 none, 0.52 CPU-s, every static reference within 8.6e-7 of its channel's largest
# |x|, 1.2e-7 relative where the reference is above 1e-3 of it)
RIGID_REUSE_RTOL = 1e-8


class _StaticSolver:
    """The tie-reduced static problem of (M, K): the minimum-norm solution of Kr r = fr (eigen-decomposition
    of Kr, directions below ZERO_EIGEN_RTOL of the largest stiffness dropped, as ``lstsq`` with ``cond``)
    and the inertia relief of the free rigid-body motions."""

    def __init__(self, cdt: CompiledDriveTrain, M: np.ndarray, K: np.ndarray, rigid: np.ndarray | None = None):
        T = self.T = tie_basis(cdt)
        Kr, Mr = T.T @ K @ T, T.T @ M @ T
        Kr = 0.5 * (Kr + Kr.T)
        # ``rigid`` (nv, k) of another pose of the same model: taken where it is still this K's null space (the
        # relief needs only its span); else the eigenproblem of (M, K)
        Z = None if rigid is None or rigid.shape[0] != K.shape[0] else T.T @ rigid
        if Z is not None and (np.abs(Kr @ Z).max(initial=0.0) > RIGID_REUSE_RTOL * np.abs(Kr).max()
                              * max(np.abs(Z).max(initial=0.0), 1e-300)):
            Z = None
        self.chol = self._shifted_cholesky(Kr, Z) if Z is not None else None
        if self.chol is None:
            lam, V = scipy.linalg.eigh(Kr)
            keep = np.abs(lam) > ZERO_EIGEN_RTOL * max(np.abs(lam).max(initial=0.0), 1e-300)
            self.V, self.inv = V[:, keep], 1.0 / lam[keep]
            if Z is not None and Z.shape[1] != int(np.sum(~keep)):  # the cut drops other directions than Z's
                Z = None
        if Z is None:
            Z = T.T @ rigid_body_modes(cdt, M, K)  # in the tie coordinates (T has orthonormal columns)
        self.MZ = Mr @ Z
        self.ZMZ = scipy.linalg.cho_factor(Z.T @ Mr @ Z) if Z.shape[1] else None
        self.Z = Z

    def _shifted_cholesky(self, Kr: np.ndarray, Z: np.ndarray):
        """Cholesky of Kr + s Q Q^T (Q an orthonormal basis of the null space ``Z``, s the largest stiffness):
        positive definite with the same solution as the eigen-decomposition's minimum-norm one for a load
        orthogonal to Z, at a fraction of its cost, where no other direction would fall below the eigen path's
        cut (LAPACK's condition estimate, with a margin of the matrix size for its 1-norm): else None."""
        Q = scipy.linalg.orth(Z) if Z.shape[1] else Z
        s = float(np.abs(np.diag(Kr)).max(initial=0.0))
        A = Kr + s * (Q @ Q.T)
        try:
            c = scipy.linalg.cho_factor(A)
        except np.linalg.LinAlgError:
            return None
        rcond, info = scipy.linalg.lapack.dpocon(c[0], float(np.abs(A).sum(axis=0).max()), uplo="L" if c[1] else "U")
        if info != 0 or not rcond > 10 * A.shape[0] * ZERO_EIGEN_RTOL:
            return None
        self.Q = Q
        return c

    def relieve(self, fr: np.ndarray) -> np.ndarray:
        if self.ZMZ is None:
            return fr
        return fr - self.MZ @ scipy.linalg.cho_solve(self.ZMZ, self.Z.T @ fr)

    def solve(self, fr: np.ndarray) -> np.ndarray:
        if self.chol is not None:  # the minimum-norm solution: no part along the null space
            r = scipy.linalg.cho_solve(self.chol, fr - self.Q @ (self.Q.T @ fr))
            return r - self.Q @ (self.Q.T @ r)
        return self.V @ (self.inv * (self.V.T @ fr))


_SOLVERS: dict[tuple, _StaticSolver] = {}  # the last few (model, matrices) -> solver


def _static_solver(cdt: CompiledDriveTrain, M: np.ndarray, K: np.ndarray,
                   rigid: np.ndarray | None = None) -> _StaticSolver:
    key = (id(cdt.model), hash(M.tobytes()), hash(K.tobytes()), len(cdt.ties))
    solver = _SOLVERS.get(key)
    if solver is None:
        if len(_SOLVERS) >= 4:
            _SOLVERS.pop(next(iter(_SOLVERS)))
        solver = _SOLVERS[key] = _StaticSolver(cdt, M, K, rigid)
    return solver


def _deflection(cdt: CompiledDriveTrain, f: np.ndarray, T: np.ndarray, Kr, *,
                qvel: np.ndarray | None, iterations: int, relieve=None) -> np.ndarray:
    """Minimum-norm deflection q = T r (nv,) of Kr r = T^T (f - qfrc_bias) under the generalised force
    ``f`` (nv,), with MuJoCo's bias (centrifugal) forces at (q, ``qvel``) re-evaluated ``iterations``
    times as the deflection moves them; ``qvel`` None: no bias, a single solve. ``Kr``: the reduced
    stiffness (n, n) or a ``_StaticSolver``; ``relieve`` maps the reduced load to the part of it that strains
    the drive train (inertia relief)."""
    m = cdt.model
    d = mujoco.MjData(m)
    q = np.zeros(m.nv)
    for _ in range(iterations if qvel is not None else 1):
        bias = np.zeros(m.nv)
        if qvel is not None:
            d.qpos[:] = q
            d.qvel[:] = qvel
            cdt.refresh(d)
            mujoco.mj_forward(m, d)
            bias = d.qfrc_bias
        fr = T.T @ (f - bias)
        if relieve is not None:
            fr = relieve(fr)
        # zero-strain directions carry no load; solve in the complement (minimum-norm solution)
        q = T @ (Kr.solve(fr) if isinstance(Kr, _StaticSolver) else scipy.linalg.lstsq(Kr, fr, cond=ZERO_EIGEN_RTOL)[0])
    return q
