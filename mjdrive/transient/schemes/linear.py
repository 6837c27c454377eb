"""The linear schemes: the exact map of the run's linearised equations (``linear``: ``linear_map.py``, frozen at the
start pose) and the same equations with the carrier angles followed (``linear-followed``: ``angle_follow.py``, the
trapezoidal rule, the turning tendons' forces implicit). They apply where the run is linear (no speed-dependent
generator, no excited mesh, no dead band); the frozen map where its response does not depend on the angle its
carriers turn through (the angle probe), else the search follows the angles.
"""

from __future__ import annotations

import numpy as np

from ..bearing_forces import GAUSS_LAWS_STEP_COST, LAWS_STEP_COST
from ..gauss_follow import EXP_STIFF, STAGES, gauss_mode_errors
from ..linear_map import LinearEquations, LinearStepper, loaded_equations
from .base import Band, Candidate, Failure, ProbeResult, RunContext, Scheme, Stepper
from .linear_probes import _trapezoid_mode_errors

# cost per step relative to implicitfast: the linear map's recursion and the block's projections, 0.05 (Lin & Parker)
# to 0.2 (NREL) of an implicitfast step; with the carrier angles followed 52 us a step on NREL 5 MW (implicitfast ~70)
LINEAR_COST, FOLLOWED_COST = 0.2, 0.75
# the 2-stage Gauss followed map: 300-370 us a step on NREL 5 MW against the trapezoidal map's 100-130 in the same
# processes, 96 against 30 us on Lin & Parker (its solve 2 x 36 of 43 block coordinates): about 3x the trapezoidal's
# (since cut: the fatigue case's kernel at 1e-3 s 206-210 -> 156-160 us a step, the stage solve's refinements and
# factorisations, gauss_follow.REFACTOR_RAD; re-measured 2026-12-23 on the fatigue case cut to 20 s, whole loops: 175
# against the trapezoidal map's 154 us a step and implicitfast's 42.7, i.e. 4.1 and 3.6 here against 2.2 and 0.75,
# left as they are: docs/transient.md, Limits)
GAUSS_COST = 2.2


class LinearScheme(Scheme):
    """The exact map of the linearised equations: no frequency or amplitude error at any step, its step the output
    interval (the loads linear between steps); its step error is the loads' hold (second order), so one smaller step
    meets the bound or what is left is the linearisation's error, which no step removes."""

    name, cost_per_step, retries, load_fraction, linear = "linear", LINEAR_COST, 1, 0.0, True
    linear_bulk = True  # a rolling bearing's law only where ``bearing_forces.TAKES_LAWS`` names it (``refusal``)
    # a redo: the maps that follow the carrier angles, the cheaper that passes its probes (a long run at 1.5 kHz on
    # NREL, whose end window found the frozen map's angle dependence: the trapezoidal rule needs 8x the Gauss rule's
    # steps there)
    step_error, escalation = False, ("linear-followed", "linear-gauss")
    gear_scheme = None  # the scheme a run whose only nonlinearity is its gear excitation moves to (linear_local.py sets it)
    # its equations take the spins' speed and acceleration change after a load change (angle_follow.SpinSpeedTerms):
    # the followed maps do; the frozen map's velocity terms are the start speed's, so its largest change's window lasts
    # the in-band modes' memory (verify.change_memory)
    speed_terms = False

    def first_step(self, band: Band) -> tuple[float, str]:
        if band.time_step:
            return band.time_step, "given"
        return band.output_interval, ("exact map of the linearised equations (no frequency or amplitude error at "
                                      "any step), the loads linear over the output interval")

    def probes(self, prover) -> tuple:
        return prover.linear.eigen, prover.response, prover.linear.speed

    def response_window(self, prover, h: float):
        return prover.linear.window(self.equations(prover), h)

    def follow_ups(self, c: Candidate, result: ProbeResult, band: Band, *, switch: bool) -> list[Candidate]:
        """A frozen map that depends on the carrier angles: the map that follows them, at the same step; a run whose
        only nonlinearity is its gear excitation: the map with it as local forces (``linear_local.py``)."""
        if (result.failure is Failure.NOT_LINEAR and result.measured.get("local_forces_apply") and switch
                and self.gear_scheme is not None):
            f = self.gear_scheme()
            return [Candidate(f.cost_per_step * c.n, f.name, c.n, c.how, 0, None, f)]
        if result.failure is Failure.NOT_LINEAR and result.measured.get("bearing_laws_apply") and switch:
            # the rolling bearings' laws as local forces (``bearing_forces.py``), at their cost per step
            return [Candidate(cost * c.n, f.name, c.n, c.how, 0, None, f)
                    for f, cost in ((FollowedScheme(), LAWS_STEP_COST), (GaussScheme(), GAUSS_LAWS_STEP_COST))]
        if result.failure is not Failure.ANGLES:
            return []
        return [Candidate(f.cost_per_step * c.n, f.name, c.n, c.how, 0, None, f) for f in (FollowedScheme(), GaussScheme())]

    def equations(self, prover) -> LinearEquations:
        return prover.linear.frozen()

    def configure(self, m, h: float) -> None:
        m.opt.timestep = h  # MuJoCo does not step: the map is the step
        return None

    def stepper(self, run: RunContext) -> Stepper:
        return LinearBlocks(run, follow=False)


class FollowedScheme(LinearScheme):
    """The linearised equations with the carrier angles followed: the trapezoidal rule, its in-band errors bounded
    like the core's, its step made smaller up to three times."""

    name, cost_per_step, retries = "linear-followed", FOLLOWED_COST, 3
    speed_terms = True
    # the angles it follows are the turning carriers' (cdt.has_rotating_coefficients): a model without any and without
    # rolling bearings' laws has nothing for its kernels to step (they failed with numpy's reshape/zero-size errors),
    # so the step choice refuses it by name
    follows_carriers = True
    step_error, escalation = True, "generalized-alpha"  # a redo whose smaller step did not help: the core
    rule = "the trapezoidal rule"
    stages = None  # the Gauss-Legendre stages (None: the trapezoidal rule, ``angle_follow.FollowingMap``)
    exponential = 0.0  # > 0: the exponential collocation at the Gauss nodes (``GaussFollowingMap``), its errors measured

    @staticmethod
    def mode_errors(f: np.ndarray, z: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        """(frequency error, amplitude change per 100 periods) of the rule's map at h on the modes (f [Hz], zeta): the
        followed eigen probe's per-mode errors, which the accuracy and accumulated-phase bounds take."""
        return _trapezoid_mode_errors(f, z, h)

    def probes(self, prover) -> tuple:
        return prover.linear.followed_eigen, prover.response, prover.linear.speed

    def response_window(self, prover, h: float):
        return prover.linear.window(self.equations(prover), h, stages=self.stages, exponential=self.exponential)

    def follow_ups(self, c, result, band, *, switch):
        return []

    def chosen_how(self, c: Candidate, h: float, band: Band) -> str:
        return ("the linearised equations with the carrier angles followed (the frozen map depends on them): "
                f"{self.rule}, omega*h = {2 * np.pi * band.bandwidth_hz * h:.3g} at the band edge "
                f"{band.bandwidth_hz:g} Hz, the turning tendons' forces implicit")

    def equations(self, prover) -> LinearEquations:
        return prover.linear.followed()

    def stepper(self, run: RunContext) -> Stepper:
        return LinearBlocks(run, follow=True, stages=self.stages, exponential=self.exponential)


class GaussScheme(FollowedScheme):
    """The followed equations stepped by the 2-stage Gauss-Legendre rule (``gauss_follow.py``: order 4, A-stable,
    frequency error -(omega h)^4 / 720): a larger step than the trapezoidal rule's where the whole-run phase bound asks
    for a tiny frequency error (lightly damped in-band modes), at about twice its cost per step."""

    name, cost_per_step, order = "linear-gauss", GAUSS_COST, 2 * STAGES
    # a redo whose smaller step did not help: the core, as the trapezoidal map's (the same equations would not help).
    # It once went to the trapezoidal map first for the 600 s fatigue case's start window (0.0373 at 8e-4 s, 0.0200 at
    # 4e-4 s, first order in h): that was the output's sampling folding a 710 Hz ring into the band, which the windows
    # now low-pass away at the steps' rate (``verify.replay``; 2.1e-5 there at 8e-4 s, docs/transient.md)
    rule, stages = f"the {STAGES}-stage Gauss-Legendre rule (order {2 * STAGES})", STAGES

    @staticmethod
    def mode_errors(f: np.ndarray, z: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        return gauss_mode_errors(f, z, h, STAGES)


class GaussExpScheme(GaussScheme):
    """The followed equations by the exponential collocation at the 2 Gauss nodes (``gauss_follow.exp_collocation``):
    the rigid block and the roots with |s h| <= ``EXP_STIFF`` exact in their homogeneous part, the stiffer roots by the
    Gauss rule (quasi-static at its stages), only the turning differences g interpolated over the step. No formula
    holds its errors (they come from how g couples the modes): the eigen probe measures them at the run's turns
    (``linear_probes.held_errors``). On NREL 5 MW's 100 Hz band at 1e-3 s they are 1.7e-5 to 3.0e-5 where the Gauss
    rule's are 1.6e-4, but the map grows there (|mu| 1 + 0.024 to 0.054 per step with the carrier turned: the Gauss
    rule's stability is that of a Runge-Kutta method of the whole system, this map's is not), so its probes refuse
    that step (benchmarks/exp_collocation.py, docs/transient.md). Not in the default search: only when named."""

    name, exponential = "linear-gauss-exp", EXP_STIFF
    rule = (f"the exponential collocation at the {STAGES} Gauss nodes (roots with |s h| <= {EXP_STIFF:g}; the stiffer "
            "ones by the Gauss rule; its errors measured at the run's turns)")


class LinearBlocks(Stepper):
    """The linear schemes in the time loop: blocks of output samples at once (``linear_map.LinearStepper``), their
    exact accelerations; the equations are the step choice's, or built at the start state (an unchecked run)."""

    exact_accelerations = True
    stages = None  # the Gauss-Legendre stages of the followed map (None: the trapezoidal rule)

    def __init__(self, run: RunContext, follow: bool, stages: int | None = None, exponential: float = 0.0):
        self.cdt, self.h, self.follow, self.stages, self.exponential = run.cdt, run.h, follow, stages, exponential
        self.ties = bool(run.cdt.model.neq)
        self.stepper = (LinearStepper(run.equations, run.h, ties=self.ties, stages=stages, exponential=exponential)
                        if run.equations is not None else None)

    def start(self, d, t: float = 0.0) -> tuple[np.ndarray, np.ndarray | None]:
        if self.stepper is None:
            q, v = d.qpos.copy(), d.qvel.copy()
            if self.cdt.nonlinear_bearings is not None:  # the laws as local forces (``bearing_forces.py``)
                lm = loaded_equations(self.cdt, q, v)
                lm = lm.with_laws() if self.follow else lm
            else:
                lm = LinearEquations(self.cdt, q, v)
                lm = lm.following() if self.follow else lm
            self.stepper = LinearStepper(lm, self.h, ties=self.ties, stages=self.stages, exponential=self.exponential)
        return self.stepper.start(d.qpos.copy(), d.qvel.copy(), d.qfrc_applied.copy(), t)

    def block(self, buf: dict, t0: float, nb: int, sub: int, loads, *, refresh_every: int, stop: int | None) -> bool:
        Q, V, A, C = self.stepper.block(t0, nb, sub, loads)
        n = nb if stop is None else stop
        bad = np.flatnonzero(~np.isfinite(V[:n]).all(axis=1))
        n = int(bad[0]) + 1 if len(bad) else n
        for key, X in (("Q", Q), ("V", V), ("Vpre", V), ("Vfirst", V), ("A", A), ("C", C)):
            if X is not None:
                buf[key][1:n + 1] = X[:n]
        buf["n"] = n
        return bool(len(bad))

    def pose(self, Q: np.ndarray) -> np.ndarray:
        return self.stepper.lm.frozen(Q)

    @property
    def equations(self):
        return self.stepper.lm if self.stepper is not None else None
