"""The rolling bearings' own laws as local forces in the followed linear-bulk schemes (issue 27, item 3).

On MuJoCo's side a run takes each rolling bearing's law in the passive callback (`mjcf.nonlinear_bearings`: the
compiled tangent spring K_t plus the correction c(q) = -sum_b R_b^T (F_b(R_b dq) - K_t,b R_b dq), dq = q - qpos0).
The linear-bulk scheme takes them the way it takes the mesh dead bands (``local_forces.py``): the bulk is linearised
about the run's loaded start state q0 with the laws' own tangents there (``loaded``: K + sum R^T (K_b(r0) - K_t,b) R
and F0 + c(q0), so its modes are the loaded state's), and what the laws add beyond that bulk,

    g_b(e) = c(q0 + e) - c(q0) - c'(q0) e = -G^T [q(d0 + G e) - q(d0) - q'(d0) G e],

is a local force on the few DOFs the rollers' laminae touch (G the laminae's map from the DOFs, d0 their
compressions at q0, q(d) = k <d>^(10/9) each lamina's load: the linear torsional and axial springs of the laws cancel
out of it). The followed maps take g_b implicitly: the trapezoidal rule (``angle_follow.FollowingMap``,
``linear-followed``) at the end of each step, the 2-stage Gauss-Legendre rule (``gauss_follow.GaussFollowingMap``,
``linear-gauss``) at each stage, by Newton's iteration on the step's (stage) forces with the laminae's tangent
G^T diag(q'(d) - q'(d0)) G (``law_tangent``) in their factorisation. Damping stays the compiled (linear) one, as in
the callback.

One concept here: the laminae's map, compressions and law are the callback's (``_Laminae``, ``lamina_law``), not a
copy. Ball bearings (contact angles that move with the load, ``load6`` bearing by bearing) are not taken: a model
with rolling ball bearings runs on MuJoCo's side (``refusal``).
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import NamedTuple

import numba
import numpy as np

from ..analysis.linear import StateLinearisation
from ..mjcf.nonlinear_bearings import NonlinearBearings, lamina_law

# the linear-bulk schemes that take the laws as local forces (the others keep the refusal, ``refusal``)
TAKES_LAWS = ("linear-followed", "linear-gauss")
# the followed map's cost per step with the laws, relative to implicitfast (``schemes.base.Scheme.cost_per_step``): the
# laws' evaluations dominate it (2.3 to 2.9 per step over the 11 613 laminae of the NREL 5 MW rolling model), as they
# dominate MuJoCo's RK4 with the callback (4 per step). Measured on the NREL rated case cut to 1 s: the loop 72.0 CPU-s
# for 102 000 steps of 9.80e-6 s (0.71 ms) against RK4's 82.4 CPU-s for 58 000 of 1.724e-5 s (1.42 ms, cost 2.6)
LAWS_STEP_COST = 1.3
# ... and the 2-stage Gauss map's, the laws at both stages: 1751 against the trapezoidal map's 753 us a step in one
# process (5.56 against 2.32 evaluations a step; python -m benchmarks.bearing_laws_local), 2.33 x 1.3
GAUSS_LAWS_STEP_COST = 3.0


def refusal(cdt, scheme: str | None = None) -> str | None:
    """Why the linear-bulk scheme ``scheme`` (None: any) cannot run the rolling bearings' laws of ``cdt`` (None: it
    can, or the model has none)."""
    nl = getattr(cdt, "nonlinear_bearings", None)
    if nl is None:
        return None
    names = ", ".join(nl.laws)
    if nl._balls:
        return (f"the model's rolling bearings ({names}) run as their nonlinear laws (load-dependent stiffness, "
                f"clearance, preload) and its ball bearings ({', '.join(nl._balls)}) are not taken as local forces by "
                "the linear-bulk schemes (only roller laminae are): they run in MuJoCo's passive forces")
    if scheme is not None and scheme not in TAKES_LAWS:
        return (f"the model's rolling bearings ({names}) run as their nonlinear laws (load-dependent stiffness, "
                f"clearance, preload); {scheme} does not take them (only {', '.join(TAKES_LAWS)} take them, as local "
                "forces): it would run their tangent springs at the model file's operating load")
    return None


class _Laws(NamedTuple):
    """The laminae for the compiled steps: their map from the followed map's DOFs (CSR: indptr, indices, data), their
    compressions d0 at the start, the law's constant k per lamina and exponent n, q(d0) and q'(d0); ``stats`` counts
    the laws' evaluations, their tangents and the steps whose iteration did not converge."""

    indptr: np.ndarray
    indices: np.ndarray
    data: np.ndarray
    d0: np.ndarray
    k: np.ndarray
    n: float
    q0: np.ndarray
    s0: np.ndarray
    stats: np.ndarray


def no_laws() -> _Laws:
    """The empty ``_Laws`` (no rolling bearing)."""
    z = np.zeros(0)
    return _Laws(np.zeros(1, np.int64), np.zeros(0, np.int64), z, z, z, 1.0, z, z, np.zeros(3, np.int64))


class BearingForces:
    """The rolling bearings' laws of ``nl`` (``NonlinearBearings``, all of them rollers) as a local force beyond the
    bulk linearised with their tangents at the start state (module docstring)."""

    def __init__(self, nl: NonlinearBearings):
        if nl._balls:
            raise ValueError(refusal(nl.cdt))
        self.nl, self.lam = nl, nl._laminae
        self.dofs = np.unique(self.lam.G.indices).astype(np.int64)  # the DOFs the laminae touch
        self.q0 = None

    def loaded(self, lin: StateLinearisation) -> StateLinearisation:
        """The linearisation ``lin`` of the compiled model (the tangent springs K_t) with the laws' own tangents and
        force at its state: K + sum R^T (K_b(r0) - K_t,b) R, F0 + c(q0)."""
        nl = self.nl
        return replace(lin, K=lin.K + nl.tangent(lin.qpos) - nl.compiled_tangent(), F0=lin.F0 + nl.correction(lin.qpos))

    def about(self, q0: np.ndarray, v0: np.ndarray) -> "BearingForces":
        """These laws about the start state of the equations the force joins (a copy: the laminae's compressions there,
        d0 = G (q0 - qpos0) - c/2); the start spin must not compress a lamina (G v0 = 0: the bearings' rows are
        translations and tilts)."""
        G = self.lam.G
        v = np.abs(G @ np.asarray(v0, float))
        if v.max(initial=0.0) > 1e-9 * max(np.abs(G).max() * np.abs(v0).max(), 1e-300):
            raise ValueError("bearing laws: the start spin moves a rolling bearing's laminae (its rows see the spin)")
        out = copy.copy(self)
        out.q0 = np.asarray(q0, float)
        return out

    def arrays(self, tt) -> _Laws:
        """The compiled steps' arrays over the DOFs of ``tt`` (``angle_follow.Turning``, built with these DOFs in
        ``extra``)."""
        missing = np.setdiff1d(self.dofs, tt.dofs)
        if len(missing):
            raise ValueError(f"the followed map's DOFs lack the rolling bearings' DOFs {missing}")
        lam = self.lam
        G = lam.G[:, tt.dofs].tocsr()
        G.sort_indices()
        d0 = lam.G @ (self.q0 - self.nl.qpos0) - lam.half
        q0, s0 = np.empty(len(d0)), np.empty(len(d0))
        lamina_law(d0, lam.k, lam.n, q0, s0)
        return _Laws(G.indptr.astype(np.int64), G.indices.astype(np.int64), G.data.astype(float), d0, lam.k.astype(float),
                     float(lam.n), q0, s0, np.zeros(3, np.int64))


@numba.njit(cache=True)
def _compressions(laws, e):
    """(laminae,) G e: the laminae's compression change at the displacements e (dofs,) (G sparse by rows)."""
    n = len(laws.d0)
    ge = np.empty(n)
    for i in range(n):
        s = 0.0
        for p in range(laws.indptr[i], laws.indptr[i + 1]):
            s += laws.data[p] * e[laws.indices[p]]
        ge[i] = s
    return ge


@numba.njit(cache=True)
def law_force(laws, e, out):
    """out (dofs,) = g_b(e) = -G^T [q(d0 + G e) - q(d0) - q'(d0) G e] at the displacements e (dofs,) from the start."""
    out[:] = 0.0
    n = len(laws.d0)
    if n == 0:
        return
    laws.stats[0] += 1
    ge = _compressions(laws, e)
    q, sl = np.empty(n), np.empty(n)
    lamina_law(laws.d0 + ge, laws.k, laws.n, q, sl)
    for i in range(n):
        w = q[i] - laws.q0[i] - laws.s0[i] * ge[i]
        if w != 0.0:
            for p in range(laws.indptr[i], laws.indptr[i + 1]):
                out[laws.indices[p]] -= laws.data[p] * w


@numba.njit(cache=True)
def law_tangent(laws, e, K):
    """K (dofs, dofs) = -d g_b / d e = G^T diag(q'(d0 + G e) - q'(d0)) G at the displacements e (dofs,)."""
    K[:] = 0.0
    n = len(laws.d0)
    if n == 0:
        return
    laws.stats[1] += 1
    d = laws.d0 + _compressions(laws, e)
    q, sl = np.empty(n), np.empty(n)
    lamina_law(d, laws.k, laws.n, q, sl)
    for i in range(n):
        w = sl[i] - laws.s0[i]
        if w != 0.0:
            for a in range(laws.indptr[i], laws.indptr[i + 1]):
                wa = w * laws.data[a]
                for b in range(laws.indptr[i], laws.indptr[i + 1]):
                    K[laws.indices[a], laws.indices[b]] += wa * laws.data[b]


__all__ = ["TAKES_LAWS", "BearingForces", "law_force", "law_tangent", "no_laws", "refusal"]
