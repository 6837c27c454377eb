"""The rolling bearings' own nonlinear laws in MuJoCo's time stepping (on MuJoCo's side: its integrators).

The compiled model carries each rolling bearing as its tangent K_t at the model file's operating load: a linear
spring whose generalised force is -R^T K_t r, r = R (qpos - qpos0) the bearing's relative motion (R its (6, nv)
rows, `ElementInfo.rows`; exact for the translations and small tilts of the shaft and carrier bearings, whose
rows are constant). `NonlinearBearings` adds, in MuJoCo's passive-force callback (``mjcb_passive``, called at
every force evaluation: each stage of RK4, each step of Euler or implicitfast),

    qfrc_passive += -R^T (F(r) - K_t r)

with F the bearing's law (`mechanics.rolling_bearing`: 5-DOF element by element, the spin its linear torsional
spring), so the total force on the DOFs is the nonlinear -R^T F(r): clearance, preload, load-dependent stiffness
and the load zone as the bearing turns through it. Damping stays the compiled (linear) one. The correction is
explicit in every integrator (MuJoCo does not differentiate a callback's force): its stable step is set by the
bearing's largest tangent, as for any spring under RK4 or Euler.

MuJoCo's callbacks are global: the correction acts only on ``cdt.model`` (another model stepped while it is
installed keeps its own forces), one set of laws is installed per process at a time (a lock: runs in threads take
turns), and ``with NonlinearBearings(cdt, laws):`` is re-entrant. A transient run sets it as
``cdt.nonlinear_bearings`` (`mjdrive.transient.run.prepare`) and every MuJoCo step of the run enters it
(``bearing_laws``); its recorded bearing channels are the laws' loads (``block_loads``, `transient.block`).
Verified against the static loaded equilibrium (`mjdrive.analysis.loaded`): a slow gravity ramp settles to it
(tests/test_nonlinear_bearings.py); runs in tests/test_bearing_transients.py.
"""

from __future__ import annotations

import contextlib
import threading

import mujoco
import numba
import numpy as np
import scipy.sparse

from ..mechanics.rolling_bearing import LINE_EXPONENT, RollingBearing, load6
from .compiled import CompiledDriveTrain


class NonlinearBearings:
    """The correction of the rolling bearings ``laws`` (name -> (element, torsional stiffness[, axial spring]), as
    `DriveTrain.rolling_bearings` gives them) on the compiled model ``cdt`` (module docstring).

    The rollers' laminae of every bearing are evaluated at once (``_Laminae``: one sparse map from the DOFs to every
    lamina's compression, one power, one sparse map back; 16 bearings of the NREL rolling model in about 0.3 ms
    where bearing by bearing took 4 ms); balls bearing by bearing (`load6`). ``__enter__`` is re-entrant for the
    same object (a run's probes, loop and shadow windows each enter it); the callback acts only on ``cdt.model``."""

    def __init__(self, cdt: CompiledDriveTrain, laws: dict[str, tuple[RollingBearing, float]]):
        self.cdt, self.laws, self.rows, self.tangents = cdt, {}, {}, {}
        for name, law in laws.items():
            e = cdt.elements.get(name)
            if e is None or e.rows is None or e.stiffness6 is None:
                raise ValueError(f"bearings: '{name}' is not a bearing with relative-motion rows in model '{cdt.name}'")
            self.laws[name] = (law[0], float(law[1]), float(law[2]) if len(law) > 2 else 0.0)
            self.rows[name], self.tangents[name] = np.asarray(e.rows), np.asarray(e.stiffness6)
        self.qpos0 = np.array(cdt.model.qpos0)
        self._depth = 0
        names = list(self.laws)
        self._rollers = [n for n in names if self.laws[n][0].is_roller]
        self._balls = [n for n in names if not self.laws[n][0].is_roller]
        nv = cdt.nv
        # the linear part on the DOFs: the tangent springs the correction takes out, the torsional and axial springs
        # of the laws it puts back (sum_b R_b^T (L_b - K_t,b) R_b)
        lin = np.zeros((nv, nv))
        for n in names:
            R, (_, torsional, axial) = self.rows[n], self.laws[n]
            L6 = np.zeros((6, 6))
            L6[5, 5], L6[2, 2] = torsional, axial
            lin += R.T @ (L6 - (self.tangents[n] if n in self._rollers else 0.0)) @ R
        self._linear = scipy.sparse.csr_matrix(lin)
        self._laminae = _Laminae([(self.laws[n][0], self.rows[n]) for n in self._rollers], nv)
        self._owner = cdt.model

    def relative_motion(self, qpos) -> dict[str, np.ndarray]:
        dq = np.asarray(qpos) - self.qpos0
        return {n: R @ dq for n, R in self.rows.items()}

    def loads(self, qpos) -> dict[str, np.ndarray]:
        """Each bearing's nonlinear load [Fx, Fy, Fz, Mx, My, Mz] (its law; the spin torsional) at ``qpos``."""
        return {n: self._law(n, r)[0] for n, r in self.relative_motion(qpos).items()}

    def block_loads(self, Q: np.ndarray) -> dict[str, np.ndarray]:
        """Each bearing's nonlinear load (n, 6) at the positions ``Q`` (n, nq) (``loads``, a block of samples at once:
        the recorded channels)."""
        dQ = np.asarray(Q, float) - self.qpos0
        out = {}
        if self._rollers:
            F5 = self._laminae.loads(dQ)  # (n, 5 per roller bearing)
            for j, n in enumerate(self._rollers):
                r = dQ @ self.rows[n].T
                _, torsional, axial = self.laws[n]
                F = np.zeros((len(dQ), 6))
                F[:, :5] = F5[:, 5 * j:5 * j + 5]
                F[:, 5] = torsional * r[:, 5]
                F[:, 2] += axial * r[:, 2]
                out[n] = F
        for n in self._balls:
            out[n] = np.array([self._law(n, self.rows[n] @ dq)[0] for dq in dQ])
        return {n: out[n] for n in self.laws}

    def _law(self, name: str, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        bearing, torsional, axial = self.laws[name]
        return load6(bearing, r, torsional=torsional, axial=axial)

    def correction(self, qpos) -> np.ndarray:
        """-sum_b R_b^T (F_b(r_b) - K_t,b r_b) (nv,): what the passive forces lack of the bearings' laws."""
        dq = np.asarray(qpos) - self.qpos0
        f = -(self._linear @ dq)
        if self._rollers:
            f -= self._laminae.force(dq)
        for n in self._balls:  # the elements' law (its torsional and axial springs are in ``_linear``)
            R = self.rows[n]
            r = R @ dq
            f -= R.T @ (load6(self.laws[n][0], r)[0] - self.tangents[n] @ r)
        return f

    def tangent(self, qpos) -> np.ndarray:
        """The bearings' tangent stiffness on the DOFs at ``qpos``, sum_b R_b^T K_b(r_b) R_b (nv, nv)."""
        K = np.zeros((self.cdt.nv,) * 2)
        for n, r in self.relative_motion(qpos).items():
            K += self.rows[n].T @ self._law(n, r)[1] @ self.rows[n]
        return K

    def energy_correction(self, Q: np.ndarray) -> np.ndarray:
        """(n,) the laws' strain energy less the compiled tangents' 1/2 r^T K_t r at the positions ``Q`` (n, nq): what
        the tendons' spring energy lacks (a rolling element's k <d>^(n+1) / (n + 1), the linear springs' 1/2 k x^2)."""
        dQ = np.asarray(Q, float) - self.qpos0
        E = 0.5 * np.einsum("ni,ni->n", (self._linear @ dQ.T).T, dQ)  # the linear springs, less the rollers' K_t
        if self._rollers:
            E += self._laminae.energy(dQ)
        for n in self._balls:
            b, R = self.laws[n][0], self.rows[n]
            K = self.tangents[n]
            for i, dq in enumerate(dQ):
                r = R @ dq
                E[i] += (b.element_constant * b._ball_compression(r[:5])[2] ** (b.exponent + 1)).sum() / (b.exponent + 1)
                E[i] -= 0.5 * r @ K @ r
        return E

    def compiled_tangent(self) -> np.ndarray:
        """The compiled tangent springs of the bearings on the DOFs, sum_b R_b^T K_t,b R_b (nv, nv)."""
        return sum((R.T @ self.tangents[n] @ R for n, R in self.rows.items()), np.zeros((self.cdt.nv,) * 2))

    def describe(self) -> dict:
        """What run.json says of the bearing model of a run."""
        return {"model": "nonlinear rolling-bearing laws (mjdrive.mechanics.rolling_bearing) in MuJoCo's passive "
                         "forces (mjcb_passive); damping linear",
                "bearings": {n: self.laws[n][0].kind for n in self.laws}}

    def _passive(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if m is self._owner:  # MuJoCo's callback is global: another model stepped meanwhile keeps its own forces
            d.qfrc_passive[:] += self.correction(d.qpos)

    def __enter__(self) -> "NonlinearBearings":
        if self._depth == 0:
            # one model with laws per process at a time: a second run's thread (a Dask worker with several threads)
            # waits here for the first to leave; a model without laws stepped meanwhile is untouched (``_passive``)
            _ONE_AT_A_TIME.acquire()
            if mujoco.get_mjcb_passive() is not None:
                _ONE_AT_A_TIME.release()
                raise RuntimeError("mjcb_passive: another passive-force callback is installed (MuJoCo has one per "
                                   "process)")
            mujoco.set_mjcb_passive(self._passive)
        self._depth += 1
        return self

    @contextlib.contextmanager
    def suspended(self):
        """The compiled model alone (its tangent springs) inside, the callback put back after when it was installed
        (a linearisation of the compiled model taken inside a run's ``with``: `transient.bearing_forces`)."""
        if self._depth == 0:
            yield
            return
        mujoco.set_mjcb_passive(None)
        try:
            yield
        finally:
            mujoco.set_mjcb_passive(self._passive)

    def __exit__(self, *exc) -> None:
        self._depth -= 1
        if self._depth == 0:
            mujoco.set_mjcb_passive(None)
            _ONE_AT_A_TIME.release()


_ONE_AT_A_TIME = threading.Lock()  # MuJoCo's passive callback is global: one set of laws installed per process


class _Runs:
    """Runs in threads of one process (a Dask worker with several threads): a run of a model with rolling-bearing laws
    runs alone, runs without laws run together but never beside one with laws. MuJoCo has one passive callback per
    process and calls it for every model it steps: a thread inside mj_step of a model without laws when a run with
    laws removes its callback fails ('py_mjcb_passive is null': once, in a fresh clone's CI run of
    tests/test_bearing_transients.py::test_two_runs_in_threads_of_one_process)."""

    def __init__(self):
        self._cond = threading.Condition()
        self._shared, self._alone = 0, False

    @contextlib.contextmanager
    def run(self, with_laws: bool):
        with self._cond:
            if with_laws:
                self._cond.wait_for(lambda: not self._alone and self._shared == 0)
                self._alone = True
            else:
                self._cond.wait_for(lambda: not self._alone)
                self._shared += 1
        try:
            yield
        finally:
            with self._cond:
                if with_laws:
                    self._alone = False
                else:
                    self._shared -= 1
                self._cond.notify_all()


_RUNS = _Runs()


def run_guard(with_laws: bool):
    """The context of one run in this process (``transient.run.run_case``): alone when ``with_laws`` (its model has
    rolling-bearing laws), beside other runs without laws otherwise (``_Runs``)."""
    return _RUNS.run(with_laws)


class _Laminae:
    """Every lamina of the roller bearings ``bearings`` ((RollingBearing, its (6, nv) rows) each) as one sparse map:
    its compression d = G dq - c/2 (G = blockdiag(B_b) R5_b), its load q = k <d>^(10/9), the generalised force G^T q
    and each bearing's five loads B_b^T q_b (``F5``: (5 per bearing, laminae))."""

    def __init__(self, bearings: list[tuple[RollingBearing, np.ndarray]], nv: int):
        if not bearings:
            return
        B = scipy.sparse.block_diag([b.roller_rows for b, _ in bearings], format="csr")
        R5 = np.vstack([R[:5] for _, R in bearings])
        self.G = scipy.sparse.csr_matrix(B @ scipy.sparse.csr_matrix(R5))
        self.GT = scipy.sparse.csr_matrix(self.G.T)
        self.F5 = scipy.sparse.csr_matrix(B.T)
        self.half = np.concatenate([np.full(len(b.roller_rows), 0.5 * b.clearance) for b, _ in bearings])
        self.k = np.concatenate([np.full(len(b.roller_rows), b.element_constant / b.laminae) for b, _ in bearings])
        self.n = LINE_EXPONENT

    def _q(self, d: np.ndarray) -> np.ndarray:
        d = np.ascontiguousarray(d, float)
        q, slope = np.empty(d.size), np.empty(d.size)
        lamina_law(d.ravel(), np.ascontiguousarray(np.broadcast_to(self.k, d.shape)).ravel(), self.n, q, slope)
        return q.reshape(d.shape)

    def force(self, dq: np.ndarray) -> np.ndarray:
        """sum_b R_b^T [F5_b; 0] (nv,) of the laminae at the displacement dq (nv,)."""
        return self.GT @ self._q(self.G @ dq - self.half)

    def energy(self, dQ: np.ndarray) -> np.ndarray:
        """(n,) the laminae's strain energy, sum k <d>^(n+1) / (n + 1), at the displacements dQ (n, nv)."""
        d = np.maximum((self.G @ dQ.T).T - self.half, 0.0)
        return (self.k / (self.n + 1) * d ** (self.n + 1)).sum(axis=1)

    def loads(self, dQ: np.ndarray) -> np.ndarray:
        """(n, 5 per bearing) each bearing's five loads at the displacements dQ (n, nv)."""
        q = self._q((self.G @ dQ.T).T - self.half)
        return np.asarray((self.F5 @ q.T).T)


@numba.njit(cache=True)
def lamina_law(d, k, n, q, slope):
    """The laminae's law at the compressions d (1-D): their loads q = k <d>^n and slopes dq/dd = n k <d>^(n-1), in
    place (the one evaluation: ``_Laminae`` in MuJoCo's callback, `transient.bearing_forces` in the linear-bulk
    schemes' steps)."""
    for i in range(len(d)):
        if d[i] > 0.0:
            p = d[i] ** (n - 1.0)
            q[i], slope[i] = k[i] * p * d[i], n * k[i] * p
        else:
            q[i], slope[i] = 0.0, 0.0


def bearing_laws(cdt: CompiledDriveTrain):
    """The context in which ``cdt.model`` is stepped: its rolling bearings' laws installed (``cdt.nonlinear_bearings``),
    or nothing when it has none."""
    nl = getattr(cdt, "nonlinear_bearings", None)
    return nl if nl is not None else contextlib.nullcontext()
