"""Recording from a state buffer: the recorder's channels, the tendon lengths and the energies evaluated on a
block of states at once (arrays (n, nv) of positions, velocities, accelerations), not sample by sample.

The fixed tendons are exact linear maps of the positions, ten_length = C(phi) q, whose carrier-dependent
entries are c0 + cc cos(phi) + cs sin(phi) of one turning angle (``mjdrive.mjcf.compiled``); ``TendonMap``
identifies that form from the compiled model's own ``refresh`` (three angles per turning angle, exact for
this form) and evaluates C(phi_k) q_k for every sample k of a block with the angle of that sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import scipy.sparse

from ..analysis.energies import joint_stiffness, sparse_of, spring_energies
from ..mjcf.builder import CompiledDriveTrain
from ..mjcf.elements.base import FORCES6
from .excitation import contact_state
from .recorder import Recorder


@dataclass(frozen=True)
class TendonMap:
    """ten_length = Q @ C0.T + sum_j (c0_j + cc_j cos phi + cs_j sin phi) Q[:, dof_j] into column tendon_j.

    ``C0`` (ntendon, nv): the entries that do not turn; the turning ones (J,) each: ``tendon``, ``dof``,
    ``angle`` (qpos address of its turning angle) and ``c0``, ``cc``, ``cs``."""

    C0: np.ndarray
    tendon: np.ndarray
    dof: np.ndarray
    angle: np.ndarray
    c0: np.ndarray
    cc: np.ndarray
    cs: np.ndarray

    def coefficients(self, Q: np.ndarray) -> np.ndarray:
        """(n, J) the turning entries at the angles of the samples ``Q`` (n, nq)."""
        phi = Q[:, self.angle]
        return self.c0 + self.cc * np.cos(phi) + self.cs * np.sin(phi)

    def apply(self, Q: np.ndarray, X: np.ndarray) -> np.ndarray:
        """(n, ntendon) C(phi(Q_k)) X_k: tendon lengths (X = Q) or velocities (X = V, MuJoCo's ten_J qvel).
        Sparse products: no BLAS threads for these small, sparse maps (on a busy machine OpenBLAS's thread
        hand-off cost a hundred times the arithmetic)."""
        out = sparse_of(self.C0) @ X.T
        if len(self.tendon):
            P = scipy.sparse.csr_matrix((np.ones(len(self.tendon)), (self.tendon, np.arange(len(self.tendon)))),
                                        shape=(self.C0.shape[0], len(self.tendon)))  # turning entry -> its tendon
            out += P @ (self.coefficients(Q) * X[:, self.dof]).T
        return np.ascontiguousarray(out.T)


def tendon_map(cdt: CompiledDriveTrain) -> TendonMap:
    """The tendon map of ``cdt`` (its wrap coefficients identified through ``refresh``; the model's current
    coefficients are restored)."""
    m = cdt.model
    saved = m.wrap_prm.copy()
    wrap_tendon = np.repeat(np.arange(m.ntendon), m.tendon_num)
    wrap_dof = m.jnt_dofadr[m.wrap_objid[:len(wrap_tendon)]]
    nw = len(wrap_tendon)
    turning = np.zeros(nw, bool)
    angle = np.full(nw, -1)
    c0, cc, cs = np.zeros(nw), np.zeros(nw), np.zeros(nw)
    for a in (cdt.turning_angles() if cdt.has_rotating_coefficients() else []):
        w = []
        for phi in (0.0, 0.5 * np.pi, np.pi):
            q = np.zeros(m.nq)
            q[a] = phi
            cdt.refresh(SimpleNamespace(qpos=q))
            w.append(m.wrap_prm[:nw].copy())
        q = np.zeros(m.nq)
        q[a] = 0.7  # any other angle: entries that move with this angle change with it
        cdt.refresh(SimpleNamespace(qpos=q))
        moved = (np.abs(w[0] - w[2]) + np.abs(w[0] - w[1]) + np.abs(w[0] - m.wrap_prm[:nw])) > 0
        moved &= ~turning
        turning |= moved
        angle[moved] = a
        c0[moved] = 0.5 * (w[0] + w[2])[moved]
        cc[moved] = 0.5 * (w[0] - w[2])[moved]
        cs[moved] = w[1][moved] - c0[moved]
    m.wrap_prm[:] = saved
    C0 = np.zeros((m.ntendon, m.nv))
    np.add.at(C0, (wrap_tendon[~turning], wrap_dof[~turning]), m.wrap_prm[:nw][~turning])
    return TendonMap(C0, wrap_tendon[turning], wrap_dof[turning], angle[turning], c0[turning], cc[turning],
                     cs[turning])


class BlockRecorder:
    """The recorder's channels on blocks of samples: ``values(Q, V, A, gen_torque, constraint)`` -> (n, channels).

    ``constraint`` (n, nv): qfrc_constraint per sample, for models with rigid ties (None: their torques are NaN).
    Springs with a dead band (the compiled ``tendon_lengthspring``, backlash and clearance) give k times the
    deflection beyond the band; ``ex`` (a ``MeshExcitation``): its meshes' forces are its k(theta) (delta - e)
    with the band and the gated damping (``MeshExcitation.block``), their contact states its own."""

    def __init__(self, cdt: CompiledDriveTrain, rec: Recorder, ex=None):
        m = cdt.model
        self.rec, self.tmap = rec, tendon_map(cdt)
        self.names = rec.names
        self.S, self.D, self.A = (scipy.sparse.csr_matrix(x) for x in (rec.S, rec.D, rec.A))
        self.k_ten, self.k_jnt = m.tendon_stiffness.copy(), joint_stiffness(m)
        self.rows_i = np.array([r[0] for r in rec.tendon_rows], int)
        self.rows_t = np.array([r[1] for r in rec.tendon_rows], int)
        self.rows_k = np.array([r[2] for r in rec.tendon_rows], float)
        self.rows_c = np.array([r[3] for r in rec.tendon_rows], float)
        self.defl_i = np.array([r[0] for r in rec.tendon_defl], int)
        self.defl_t = np.array([r[1] for r in rec.tendon_defl], int)
        self.band = m.tendon_lengthspring.copy()
        self.ex = ex if ex is not None and len(ex) else None
        term = {int(t): j for j, t in enumerate(self.ex.tendon)} if self.ex is not None else {}
        banded = self.band[:, 1] > self.band[:, 0]
        self.b_pos = np.array([j for j, t in enumerate(self.rows_t) if banded[t] and t not in term], int)
        self.x_pos = np.array([j for j, t in enumerate(self.rows_t) if t in term], int)
        self.x_term = np.array([term[t] for t in self.rows_t[self.x_pos]], int)
        self.cont_i = np.array([i for i, _ in rec.contact_rows], int)
        self.cont_t = np.array([t for _, t in rec.contact_rows], int)
        self.cont_term = np.array([term.get(t, -1) for t in self.cont_t], int)
        self.e_banded = np.flatnonzero(banded & (self.k_ten != 0) & ~np.isin(np.arange(m.ntendon), list(term)))
        # the rolling bearings' force channels from their own laws (``cdt.nonlinear_bearings``): the law's load in place
        # of the compiled tangent's K_t r (the damping stays the compiled one); name -> [(channel, component)]
        self.laws = getattr(cdt, "nonlinear_bearings", None)
        col = {n: i for i, n in enumerate(rec.names)}
        self.law_cols = {} if self.laws is None else {
            b: [(col[f"bearing/{b}/{f}"], k) for k, f in enumerate(FORCES6) if f"bearing/{b}/{f}" in col]
            for b in self.laws.laws}

    def values(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray, gen_torque: np.ndarray | None = None,
               constraint: np.ndarray | None = None, pose: np.ndarray | None = None) -> np.ndarray:
        """``pose``: the positions at which the carrier-dependent entries are taken (default Q; the linear map's
        states: its frozen pose, ``linear_map.LinearEquations.frozen``)."""
        rec = self.rec
        P = Q if pose is None else pose
        Y = np.ascontiguousarray((self.S @ Q.T + self.D @ V.T + self.A @ A.T).T)
        if len(self.rows_i) or len(self.defl_i) or len(self.cont_i):
            L = self.tmap.apply(P, Q)
            if len(self.rows_i):
                Ld = self.tmap.apply(P, V)
                Y[:, self.rows_i] = self.rows_k * L[:, self.rows_t] + self.rows_c * Ld[:, self.rows_t]
                if len(self.b_pos):  # a constant spring with a dead band
                    j = self.b_pos
                    Y[:, self.rows_i[j]] = self.rows_k[j] * _beyond(L[:, self.rows_t[j]], self.band[self.rows_t[j]]) + \
                        self.rows_c[j] * Ld[:, self.rows_t[j]]
                if self.ex is not None:
                    F, state = self.ex.block(Q, L, Ld)
                    Y[:, self.rows_i[self.x_pos]] = F[:, self.x_term]
            Y[:, self.defl_i] = L[:, self.defl_t]
            if len(self.cont_i):
                state = self.ex.strain(Q, L)[2] if self.ex is not None else None
                for i, t, j in zip(self.cont_i, self.cont_t, self.cont_term):
                    Y[:, i] = state[:, j] if j >= 0 else contact_state(L[:, t], self.band[t])
        if self.law_cols:
            self._bearing_laws(Y, Q)
        for i, dof in rec.tie_rows:  # without the constraint forces (a probe): not evaluated
            Y[:, i] = constraint[:, dof] if constraint is not None else np.nan
        if rec.gen_row is not None:
            Y[:, rec.gen_row] = gen_torque if gen_torque is not None else 0.0
        return Y

    def _bearing_laws(self, Y: np.ndarray, Q: np.ndarray) -> None:
        """The rolling bearings' force channels of ``Y`` (in place): F(r) - K_t r added to the compiled K_t r + C r'."""
        nl = self.laws
        F = nl.block_loads(Q)
        dQ = Q - nl.qpos0
        for b, cols in self.law_cols.items():
            tangent = dQ @ (nl.tangents[b] @ nl.rows[b]).T
            for i, k in cols:
                Y[:, i] += F[b][:, k] - tangent[:, k]

    def elastic_energy(self, Q: np.ndarray, pose: np.ndarray | None = None) -> np.ndarray:
        """(n,) spring energy of the tendons and joint springs (MuJoCo's own springs) per sample (``pose``: as in
        ``values``)."""
        E = self._elastic_energy(Q, pose)
        if self.laws is not None:  # the rolling bearings' laws in place of their compiled tangents
            E = E + self.laws.energy_correction(Q)
        return E

    def _elastic_energy(self, Q: np.ndarray, pose: np.ndarray | None) -> np.ndarray:
        L = self.tmap.apply(Q if pose is None else pose, Q)
        if not len(self.e_banded) and self.ex is None:
            return spring_energies(L, Q, self.k_ten, self.k_jnt)
        k = self.k_ten.copy()
        X = L.copy()
        X[:, self.e_banded] = _beyond(L[:, self.e_banded], self.band[self.e_banded])
        E = spring_energies(X, Q, k, self.k_jnt)
        if self.ex is not None:  # the excited meshes: 1/2 k(theta) (beyond the band)^2 in place of 1/2 k L^2
            kx, over, _ = self.ex.strain(Q, L)
            t = self.ex.tendon
            E += 0.5 * (kx * over * over).sum(1) - 0.5 * (X[:, t] * X[:, t]) @ k[t]
        return E


def _beyond(L: np.ndarray, band: np.ndarray) -> np.ndarray:
    """The deflection beyond a dead band (n, m) for bands (m, 2): L - high above it, L - low below, 0 inside."""
    return np.where(L > band[:, 1], L - band[:, 1], np.where(L < band[:, 0], L - band[:, 0], 0.0))
