"""Excited meshes and dead bands as local piecewise-linear forces on the linear bulk (issue 24, item 5).

The linearised equations of a run (``linear_map.LinearEquations``) hold every mesh at its mean stiffness, without
dead band, as the model is compiled. What an excited mesh or a dead band adds is a force on the few DOFs its tendon
touches: the tendon's actual force

    s = k(theta) (d - hi) beyond the band's high edge, k(theta) (d - lo) beyond its low edge, 0 inside it, + c d'

(d the tendon's deflection, (lo, hi) the backlash or clearance band shifted by the transmission error e(theta),
c gated by contact on a backlash mesh, as ``excitation.MeshExcitation`` sets MuJoCo's tendon) minus the bulk's
k_mean d + c d'. It is piecewise linear in the state, so the followed map (``angle_follow.FollowingMap``) takes it
like the turning tendons' force: implicitly each step, the tendons' coefficients (kk, off, bb) of the contact state
the step ends in, the step's solve repeated while that state settles (``angle_follow._local_coefficients``). Where a
tendon's state changes inside a step, the root of its gap is located there (the deflection linear over the step)
and the step's quadrature of the force is split at it: the start's force counts for the share of the step before
the root, the end's for the share after (the force is zero at the band's edge), so the impulse lands where the
contact is lost or regained. The rectangular stiffness wave's jumps are taken the same way: the step's stiffness is
k's time average over the angles the step sweeps.

This module holds the local tendons' laws (from the run's ``MeshExcitation``: one source for the time loop's
recording, MuJoCo's shadow and this force); ``angle_follow`` steps them.
"""

from __future__ import annotations

import numpy as np

from .angle_follow import _Local
from .excitation import MeshExcitation


class LocalForces:
    """The local tendons of a run's ``MeshExcitation`` ``ex``: its excited meshes and its clearance bearings' x, y
    tendons, with the bulk's stiffness and damping as compiled (``ex``'s saved arrays: what the linearised equations
    hold), their dead bands, stiffness law, transmission error and mesh angle."""

    def __init__(self, ex: MeshExcitation):
        k, c, _ = ex._saved  # the model as compiled: the bulk's mean stiffness and damping, no dead band
        clear = [(int(t), lo, hi) for _, t, lo, hi in ex.clearances]
        n, nc = len(ex), len(clear)
        self.tendons = np.concatenate([ex.tendon, np.array([t for t, _, _ in clear], np.int64)]).astype(np.int64)
        if len(np.unique(self.tendons)) != len(self.tendons):
            raise ValueError("a tendon is both an excited mesh and a bearing clearance")
        self.kmean, self.bmean = k[self.tendons].astype(float), c[self.tendons].astype(float)
        self.lo0 = np.concatenate([ex.lo, [lo for _, lo, _ in clear]])
        self.hi0 = np.concatenate([ex.hi, [hi for _, _, hi in clear]])
        self.gated = np.concatenate([ex._gmask.astype(float), np.zeros(nc)])  # clearances: MuJoCo's damping acts inside
        self.kind = np.zeros(n + nc, np.int64)
        self.wave = np.zeros((n + nc, 3))
        self.wave[:, 1:] = 1.0
        self.kind[ex.w_rows] = 1
        self.wave[ex.w_rows] = ex.w_tab
        self.kind[ex.h_rows] = 2
        self.hA, self.hB = np.zeros((n + nc, ex.hA.shape[1])), np.zeros((n + nc, ex.hA.shape[1]))
        self.hA[ex.h_rows], self.hB[ex.h_rows], self.hl = ex.hA, ex.hB, ex.h_l.astype(float)
        self.eA, self.eB = np.zeros((n + nc, ex.eA.shape[1])), np.zeros((n + nc, ex.eA.shape[1]))
        self.eA[ex.e_rows], self.eB[ex.e_rows], self.el = ex.eA, ex.eB, ex.e_l.astype(float)
        self.Wq = np.vstack([ex.Wq, np.zeros((nc, ex.Wq.shape[1]))])  # theta = Wq q - lag (cycles); 0 for clearances
        self.lag = np.concatenate([ex.lag, np.zeros(nc)])
        self.dofs = np.flatnonzero(np.any(self.Wq != 0, axis=0))  # the angles theta reads (the tendons carry theirs)
        self.q0, self.v0 = None, None

    def __len__(self) -> int:
        return len(self.tendons)

    def about(self, q0: np.ndarray, v0: np.ndarray) -> "LocalForces":
        """The start state of the equations the force joins (theta = Wq (q0 + v0 t + e) - lag)."""
        self.q0, self.v0 = np.asarray(q0, float), np.asarray(v0, float)
        return self

    def arrays(self, tt) -> _Local:
        """The compiled steps' arrays over the tendon set and DOFs of ``tt`` (``angle_follow.Turning``, built with
        these tendons in ``local`` and these DOFs in ``extra``)."""
        idx = np.searchsorted(tt.tendons, self.tendons)
        if not np.array_equal(tt.tendons[idx], self.tendons):
            raise ValueError("the followed map's tendon set lacks a local tendon")
        missing = np.setdiff1d(self.dofs, tt.dofs)
        if len(missing):
            raise ValueError(f"the followed map's DOFs lack the mesh angles {missing}")
        Wth = self.Wq[:, tt.dofs]
        c = np.ascontiguousarray
        return _Local(idx.astype(np.int64), self.kmean, self.bmean, self.lo0.astype(float), self.hi0.astype(float),
                      self.gated, self.kind, c(self.wave[:, 0]), c(self.wave[:, 1]), c(self.wave[:, 2]), c(self.hA),
                      c(self.hB), self.hl, c(self.eA), c(self.eB), self.el, c(Wth), self.Wq @ self.q0 - self.lag,
                      self.Wq @ self.v0, np.zeros(5, np.int64))


__all__ = ["LocalForces"]
