"""The ``linear-local`` scheme: the run's linearised equations with the carrier angles followed (the bulk, as
``linear-followed``) and its excited meshes and dead bands as local piecewise-linear forces on the DOFs their tendons
touch, taken implicitly each step, their contact losses and regains located inside the step
(``local_forces.py``, ``angle_follow._steps``).

It applies where the run's only nonlinearity is its gear excitation (a varying mesh stiffness, a transmission error,
backlash, bearing clearance: the response window carries ``gears``); the frozen map's failure there brings it in
(``LinearScheme.follow_ups``). Its probes: the bulk's trapezoidal errors in band (as the followed map's) and the
response window of the map with the local forces against MuJoCo's RK4 of the excited model (the same
``MeshExcitation`` hook as the time loop's MuJoCo schemes and the shadow windows, its dead bands installed).
"""

from __future__ import annotations

import numpy as np

from ..angle_follow import FollowingMap
from ..block import BlockRecorder
from ..core import MujocoStepper
from ..linear_map import LinearEquations, LinearMap, LinearStepper
from ..local_forces import LocalForces
from ..probes import element_error, model_state, set_method
from ..recorder import make_recorder
from .base import Failure, ProbeResult, RunContext, Stepper
from .linear import FollowedScheme, LinearBlocks, LinearScheme

# per step relative to implicitfast: the followed map's step plus the local tendons' solves; measured side by side
# on the NREL 5 MW grid fault, 125 us a step against the followed map's 130 us on the constant model (both ~0.75)
LOCAL_COST = 0.8


class LocalScheme(FollowedScheme):
    """The followed map with the gear excitation as local forces (module docstring)."""

    name, cost_per_step, retries, linear = "linear-local", LOCAL_COST, 5, False
    follows_carriers = False  # it steps its local tendons on a standing pair as well (tests/test_local_forces.py)
    # a redo whose smaller step did not halve its window's error moves to MuJoCo's own RK4 of the excited model
    # (run.run_case): on the excited NREL grid fault its windows over the whole run read 0.103 and 0.058 at 2.63e-5
    # and 5.68e-6 s while the bulk's velocity terms were the start speed's; with the spin speed terms
    # (angle_follow.SpinSpeedTerms) 0.0864 and 0.00778 at 2.63e-5 and 6.17e-6 s (halved: no escalation;
    # docs/transient.md); the guard stays for the hs mesh's bounces, which amplify any difference sevenfold
    stalls, excited_gears, escalation = True, True, "rk4"

    def probes(self, prover) -> tuple:
        return _LocalProbes.of(prover).eigen, _LocalProbes.of(prover).response

    def response_window(self, prover, h: float):
        return _LocalProbes.of(prover).window(h)

    def chosen_how(self, c, h: float, band) -> str:
        return ("the linearised equations with the carrier angles followed and the excited meshes and dead bands as "
                f"local piecewise-linear forces taken implicitly (contact events located inside the step): the "
                f"trapezoidal rule, omega*h = {2 * np.pi * band.bandwidth_hz * h:.3g} at the band edge "
                f"{band.bandwidth_hz:g} Hz")

    def equations(self, prover) -> LinearEquations:
        return _LocalProbes.of(prover).equations()

    def stepper(self, run: RunContext) -> Stepper:
        return LocalBlocks(run)


def _gears(prover):
    ex = prover.ex
    return getattr(ex, "gears", None) if ex is not None else None


class _LocalProbes:
    """The scheme's probes on one run, cached on the prover (the bulk equations once, each step's window once)."""

    @staticmethod
    def of(prover) -> "_LocalProbes":
        if getattr(prover, "_local_probes", None) is None:
            prover._local_probes = _LocalProbes(prover)
        return prover._local_probes

    def __init__(self, prover):
        self.p, self._lm, self._windows = prover, None, {}

    def equations(self) -> LinearEquations:
        """The bulk about the run's start (the compiled model: mean stiffness, no dead band), followed."""
        if self._lm is None:
            p = self.p
            lm = LinearEquations(p.cdt, *p.ex.state(0.0))
            self._lm = lm.following() if len(lm.turning) else lm  # the turning inertia built once
        return self._lm

    def eigen(self, scheme, h: float, n_run: int) -> ProbeResult:
        if _gears(self.p) is None:
            return ProbeResult.fail(Failure.NOT_LINEAR, "not linear: no excited mesh or dead band as the run's only "
                                    "nonlinearity (linear-local applies to those)")
        lin = self.p.linear
        self.equations()
        saved = (lin._lm, lin._followed)
        lin._lm, lin._followed = self._lm, self._lm  # the bulk's roots and the trapezoidal rule's errors on them
        nonlinear, lin.nonlinear = lin.nonlinear, None
        try:
            return lin.followed_eigen(scheme, h, n_run)
        finally:
            lin._lm, lin._followed = saved
            lin.nonlinear = nonlinear

    def window(self, h: float):
        """(t, channels) of the response window, the map with the local forces at h, and RK4's reference at its
        step, both from the window's start with the dead bands installed."""
        if h not in self._windows:
            self._windows[h] = self._compute(h)
        return self._windows[h][:2]

    def _compute(self, h: float):
        p, cdt = self.p, self.p.cdt
        ex = p.ex
        lm = self.equations()  # before the dead bands are installed: the bulk as compiled
        gears = _gears(p)()  # installs the dead bands (restored below)
        try:
            q, v = ex.state(ex.t0)
            local = LocalForces(gears)
            n = int(round(ex.duration / h))
            t = h * np.arange(n + 1)
            gears.restore()  # the local tendons' bulk as compiled while the map is built
            mapped = lm.with_local(local)
            fm = FollowingMap(mapped, h, LinearMap(mapped, h))
            gears.install()
            W, G = fm.run(mapped.to_w(q, v, 0.0), ex.loads(ex.t0 + t), np.arange(n + 1), t)
            Q, V = mapped.physical(W, t)
            rec = make_recorder(cdt, None)
            brec = BlockRecorder(cdt, rec, gears)
            cols = [i for i, nm in enumerate(rec.names) if nm.startswith(("mesh/", "bearing/")) and nm.endswith("_N")]
            Y = brec.values(Q, V, np.zeros_like(V))[:, cols]
            k = int(np.ceil(h / min(h / 4, 2.0 / p.wmax) - 1e-9))  # RK4's step of the response probe (``Prover``)
            Qr, Vr = _rk4(cdt, gears, q, v, ex.loads, ex.t0, h / k, n * k)
            Y_ref = brec.values(Qr[::k], Vr[::k], np.zeros_like(Vr[::k]))[:, cols]
        finally:
            gears.restore()
        return ex.t0 + t, Y, Y_ref, h / k, [rec.names[i] for i in cols]

    def response(self, scheme, h: float, n_run: int = 0) -> ProbeResult:
        self.window(h)
        t, Y, Y_ref, h_ref, names = self._windows[h]
        if not np.all(np.isfinite(Y)):
            return ProbeResult.fail(Failure.BLOWUP, f"the response blows up at {h:.3g} s", {"response_error": float("inf")})
        err, worst = element_error(t, Y, t, Y_ref, names, self.p.band)
        bound = self.p.bounds.response_error
        r = {"response_error": err, "response_window_s": [float(t[0]), float(t[-1])],
             "response_reference": f"rk4 at {h_ref:.4g} s with the gear excitation", "response_worst_channel": worst,
             "response_bound_enforced": True}
        if not err <= bound:
            return ProbeResult.fail(Failure.RESPONSE, f"in-band response error {err:.3g} > {bound:g} (linear-local)", r,
                                    ratio=err / bound)
        return ProbeResult(r)


def _rk4(cdt, gears, q, v, loads, t0: float, h: float, n: int):
    """(Q, V) (n + 1, nv) of MuJoCo's RK4 at h from (q, v) under ``loads`` with the gear excitation's per-step hook."""
    import mujoco

    from . import reference

    m = cdt.model
    d = mujoco.MjData(m)
    refresh = cdt.refresh if cdt.has_rotating_coefficients() else None
    with model_state(m):
        set_method(m, h, reference())
        d.qpos[:], d.qvel[:] = q, v
        if refresh is not None:
            refresh(d)
        st = MujocoStepper(m, d, h, refresh=refresh, before_step=gears.hook(0.5 * h, h))
        Q, V = np.empty((n + 1, m.nv)), np.empty((n + 1, m.nv))
        st.run(Q, V, loads(t0 + (np.arange(n) + 0.5) * h))
    return Q, V


class LocalBlocks(LinearBlocks):
    """The scheme in the time loop: the followed map's blocks with the local forces of the run's ``MeshExcitation``
    (``RunContext.gears``)."""

    def __init__(self, run: RunContext):  # noqa: super().__init__ would build the map without the local forces
        self.cdt, self.h, self.follow, self.gears = run.cdt, run.h, True, run.gears
        self.ties, self._equations, self.stepper = bool(run.cdt.model.neq), run.equations, None
        if self.gears is None:
            raise ValueError("linear-local needs the run's gear excitation (excited meshes or dead bands)")

    def start(self, d, t: float = 0.0):
        ex, lm = self.gears, None
        ex.restore()  # the bulk as compiled: mean stiffness, no dead band (the equations and the local tendons' bulk)
        try:
            eq = self._equations
            self._equations = lm = (eq if eq is not None else LinearEquations(self.cdt, d.qpos.copy(), d.qvel.copy()))
            lm = lm.with_local(LocalForces(ex))
        finally:
            ex.install()
        self.stepper = LinearStepper(lm, self.h, ties=self.ties)
        return self.stepper.start(d.qpos.copy(), d.qvel.copy(), d.qfrc_applied.copy(), t)

    @property
    def equations(self):
        return self._equations  # the bulk's (a replay adds the local forces again)


LinearScheme.gear_scheme = LocalScheme  # the frozen map's follow-up for a run with gear excitation (no import cycle)
