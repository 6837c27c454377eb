"""Step choice: the scheme and time step of a run, chosen from the accuracy asked for inside the band and
proved by probes on the run's own model. The one module that chooses.

Schemes: first the linear map (``linear_map.py``: the exact discrete map of the run's linearised equations, no
frequency or amplitude error at any step, its step the output interval), where the run is linear (no
speed-dependent generator, no excited mesh, no dead band) and its speed stays where the linearised centrifugal and
gyroscopic forces hold (the speed probe); where its response depends on the angle its carriers turn through (the
angle probe, ``schemes/linear_probes.py``), the map that follows the angles (``angle_follow.py``: the trapezoidal
rule, its in-band errors bounded like the core's, its step made smaller up to three times); proved like the
others by the response probe (which also measures its linearisation), a failing step retried once smaller.
Then the core (``core.py``: generalized-alpha on one MuJoCo ``discrete`` substep; ``rho_inf`` = 1, the default,
is the implicit midpoint rule) is A-stable, so its step follows from the band alone: the
largest step at which an undamped mode at the band edge keeps the frequency bound and a damped one the
amplitude bound (midpoint: omega h = 0.2 at the band edge, where the damping rate is (omega h)^2 / 4 low
and the frequency (omega h)^2 / 12). MuJoCo's own integrators remain candidates with their rules
(implicitfast or Euler at omega h = 1.9 for the stiffest mode and <= 0.3 inside the band, RK4 at 2.5 and
<= 0.25): they are bound by the stiffest mode, far outside any band of interest.

Each scheme is one module of ``schemes/`` (its name, cost per step, first step, probes and stepper); this module
holds the search and the probes every MuJoCo-stepped scheme shares (``Prover``). Candidates (``schemes.Candidate``)
are tried cheapest first (steps per output sample x cost per step); a candidate passes when

1. the eigenvalue probe (``Prover.eigen``, ``probes.eigen_probe``: the one-step map of the run's model with its
   dampers, at rest) shows every in-band mode within ``AccuracyBounds.frequency_error`` and
   ``amplitude_per_100_periods`` (over 100 periods or the mode's decay time, whichever is shorter) and no
   eigenvalue outside the unit circle by more than 1 % over the whole run;
2. the response probe (a window of the case's own loads, where they change fastest) keeps the element-scaled
   in-band error (``probes.element_error``: mesh and bearing forces low-passed at the band edge, each element's
   error over its own force swing, vs RK4 at a quarter step or its stability
   step, whichever is smaller) within ``AccuracyBounds.response_error`` (a model without any damper: reported
   only, since an undamped mode's response error grows with time at any step);
3. while spinning: a perturbed rigid spin gains less than 1 % energy over the run. The core's Coriolis and
   gyroscopic forces are explicit inside its substep; when it grows, generalized-alpha with numerical damping
   of the out-of-band modes (``schemes.alpha.SPIN_RHO_LADDER``) is tried at its own accuracy step.

Each probe returns a ``schemes.ProbeResult``. A candidate that fails on accuracy comes back at the step its
(second-order) error says meets the bound, one that is unstable at half its step (up to ``Scheme.retries`` times);
a failure another scheme may cure brings that one in (``Scheme.follow_ups``). ``StepChoice`` records what was
chosen, why, the measured errors and what was tried; run.json carries it.
"""

from __future__ import annotations

import dataclasses
import heapq
from dataclasses import dataclass, field

import numpy as np

from ..analysis.linear import LinearModel, StateLinearisation, linearise_state
from ..description.case import Accuracy
from ..mjcf.builder import CompiledDriveTrain
from . import schemes
from .bearing_forces import GAUSS_LAWS_STEP_COST, LAWS_STEP_COST, refusal
from .probes import (ZERO_SWING, eigen_probe, element_error, force_elements, forward_eigenvalues, modal_probe,
                     rigid_roots, simulate, spin_growth, swing)
from .schemes import RETRIED, Band, Candidate, Failure, ProbeResult, RunError, Scheme, bound_ratio
from .schemes.alpha import SPIN_RHO_LADDER
from .schemes.linear_probes import LinearProver
from .verify import change_memory, check_step, mandatory_windows, onset_lead, reference_step, window_length

_DEFAULT = Accuracy()  # the case's defaults (description.case.Accuracy): one place for the numbers
PHASE_SHARE = 0.8  # a step cut for the accumulated phase aims at this share of the response bound (``Prover._drift``)
REFERENCE_RESOLUTION = 0.1  # a turning model's response reference: converged to this fraction of the bound ...
REFERENCE_HALVINGS = 5  # ... halving its step at most this many times (``Prover._converged``)
WHOLE_PROCESS = True  # the choice weighs MuJoCo's converged stepping over the whole run (``WholeProcess``); tests of the
# scheme search alone on short cases turn it off


@dataclass(frozen=True)
class AccuracyBounds:
    """What the user reads: in-band frequency error, amplitude change per 100 periods, in-band response error
    (a case's ``accuracy``; the defaults are the case file's)."""

    frequency_error: float = _DEFAULT.frequency_error
    amplitude_per_100_periods: float = _DEFAULT.amplitude_per_100_periods
    response_error: float = _DEFAULT.response_error


@dataclass(frozen=True)
class Excitation:
    """The response probe's window of the case: ``loads(t)`` (n,) -> (n, nv) applied generalised forces,
    ``state(t)`` -> (qpos, qvel) the run's starting state at t (quasi-static), ``channels(Q, V, pose=None)`` ->
    (n, k) the mesh and bearing forces (``pose``: ``BlockRecorder.values``), the window [t0, t0 + duration]."""

    loads: object
    state: object
    channels: object
    t0: float
    duration: float
    names: tuple = ()  # the names of the ``channels`` columns (``probes.element_error`` groups them by element)
    # the run's only nonlinearity is its gear excitation: () -> a ``MeshExcitation`` of the model (dead bands installed;
    # ``restore`` takes them out), for the linear-local scheme's probes (``schemes/linear_local.py``); else None
    gears: object = None


@dataclass(frozen=True)
class StepChoice:
    dt: float
    integrator: str  # the name of the scheme that runs (``schemes.REGISTRY``)
    how: str
    bandwidth_hz: float
    probe: list[dict]  # per in-band mode: frequency_hz, omega_h, frequency_error, amplitude_change_per_100_periods
    rho_inf: float | None = None
    bounds: dict = field(default_factory=dict)
    measured: dict = field(default_factory=dict)
    tried: list[dict] = field(default_factory=list)
    linear_model: object = field(default=None, compare=False, repr=False)  # a linear scheme's LinearEquations
    # the predicted whole-process cost of the choice against MuJoCo's converged stepping (``whole_process``; {}: none
    # made: a scheme or step given, no loads known)
    whole_process: dict = field(default_factory=dict)
    # the run is MuJoCo's converged stepping itself, the shadow windows' reference (RK4 at their step, the turning
    # coefficients refreshed at every step): its windows measure its own step error (``run._verify``,
    # ``verify.ShadowVerifier.self_check``: RK4 at half its step)
    reference_run: bool = False

    @property
    def scheme(self) -> Scheme:
        """The scheme that runs (from the registry, at the chosen spectral radius for the core)."""
        return schemes.get(self.integrator, 1.0 if self.rho_inf is None else self.rho_inf)

    def record(self) -> dict:
        """What run.json says about the step."""
        return {"scheme": self.integrator, "rho_inf": self.rho_inf, "time_step_s": self.dt, "why": self.how,
                "bounds": self.bounds, "measured": self.measured, "tried": self.tried,
                "reference_run": self.reference_run, "whole_process": self.whole_process}


def rest_linearisation(cdt: CompiledDriveTrain) -> StateLinearisation:
    """The run's linearisation at rest in the reference pose (``analysis.linear.linearise_state``): the eigenvalue
    probe's continuous system and the damping report's modes, taken once per run (``transient.run.prepare``)."""
    return linearise_state(cdt, np.zeros(cdt.model.nq), np.zeros(cdt.model.nv))


def rest_eigenvalues(cdt: CompiledDriveTrain, rest: StateLinearisation | None = None) -> np.ndarray:
    """The continuous eigenvalues of the run's model at rest in the reference pose (the step choice's stiffest mode
    and band): those of ``rest`` (``rest_linearisation``; taken when None). Rigid ties are MuJoCo's soft constraints,
    whose force is the constraint solver's, not a spring of K: with ties the eigenvalues are mj_forward's
    (``probes.forward_eigenvalues``, the ties as the model holds them)."""
    m = cdt.model
    if m.neq:
        return forward_eigenvalues(m, np.zeros(m.nq), np.zeros(m.nv))
    return (rest_linearisation(cdt) if rest is None else rest).eigenvalues()


def band_edge_mode(s: np.ndarray, bandwidth_hz: float) -> float:
    """The highest oscillating mode inside the band (rad/s) of the continuous eigenvalues ``s``, else the band edge.
    The rigid-body roots are left out: their Jordan block splits by roundoff into a tiny real pair or a tiny
    imaginary one (~1e-12 rad/s, depending on how the eigenvalues were computed), which is not an in-band mode
    (``probes.rigid_roots``, the eigen probe's count)."""
    wb = 2 * np.pi * bandwidth_hz
    inside = s.imag[(s.imag > 0) & (s.imag <= wb) & ~rigid_roots(s)]
    return float(inside.max()) if len(inside) else wb


class Prover:
    """The probes of one choice, sharing the continuous eigenvalues (of ``rest``, the run's linearisation at rest:
    ``rest_linearisation``, taken here when not given) and the response reference; ``linear``: the linear schemes'
    probes (``schemes/linear_probes.py``) on the same run."""

    def __init__(self, cdt, *, bandwidth_hz, bounds, qvel0, duration, excitation, nonlinear=None, rest=None):
        m = cdt.model
        self.cdt, self.band, self.bounds, self.duration, self.ex = cdt, bandwidth_hz, bounds, duration, excitation
        self.rest = rest_linearisation(cdt) if rest is None else rest
        self.linear = LinearProver(cdt, bandwidth_hz=bandwidth_hz, bounds=bounds, duration=duration,
                                   excitation=excitation, nonlinear=nonlinear, rest=self.rest)
        self.qvel0 = qvel0 if qvel0 is not None else np.zeros(m.nv)
        self.spinning = qvel0 is not None and bool(np.any(qvel0))
        # an undamped model's response error grows with time at any step (a phase error per period): there the
        # response probe is reported, not enforced, and the per-mode bounds carry the proof
        self.damped = bool(np.any(m.tendon_damping) or np.any(m.dof_damping))
        self.q0 = np.zeros(m.nq)
        # the eigenvalue probe at rest: along a spinning trajectory the one-step map is not that of a fixed point
        # (the carrier angle moves the coefficients), so spinning is proved in the time domain (``spin``)
        self.s = rest_eigenvalues(cdt, self.rest)
        self.wmax = float(np.abs(self.s).max())
        self.w_band = band_edge_mode(self.s, bandwidth_hz)
        self._ref, self._participation = {}, None

    def participation(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(f_hz (k,), weight (k,)) of the elastic modes at rest: how much of an element's force swing the case's
        loads can put into each mode (``modal_participation``), for the accumulated phase; None: no loads known
        (every mode weighs 1)."""
        if self._participation is None and self.ex is not None:
            self._participation = modal_participation(self.rest, self.ex, self.duration)
        return self._participation

    def prove(self, scheme: Scheme, h: float, n_run: int) -> tuple[ProbeResult, dict, list]:
        """Run the scheme's probes at ``h`` until one fails: (the failing result or ``PASSED``, what was measured,
        the in-band modes). Once a probe has given the in-band modes, their phase error over their memory
        (``accumulated_phase``) must stay within the response bound, and at the end, with the response probe's error
        (what the linearisation and the window's transient leave), too: the drift of a lightly damped mode over the
        run, which no window of 0.1 s sees."""
        measured, modes = {}, []
        for probe in scheme.probes(self):
            r = probe(scheme, h, n_run)
            modes = list(r.modes) or modes
            measured.update(r.measured)
            if r.failure is not None:
                return r, measured, modes
            if modes and "phase_error_over_memory" not in measured:
                measured.update(accumulated_phase(modes, self.duration, self.participation()))
                if (failed := self._drift(measured, 0.0)) is not None:
                    return failed, measured, modes
        measured.setdefault("phase_error_over_memory", 0.0)
        measured["a_priori_error"] = measured["phase_error_over_memory"] + measured.get("response_error", 0.0)
        if (failed := self._drift(measured, measured.get("response_error", 0.0))) is not None:
            return failed, measured, modes
        return schemes.PASSED, measured, modes

    def _drift(self, measured: dict, response: float) -> ProbeResult | None:
        """The failure when the in-band modes' phase error over their memory plus ``response`` exceeds the response
        bound (on a damped model; an undamped one's drift is reported, as its response error)."""
        phase = measured["phase_error_over_memory"]
        if not phase > 0:  # no accumulation (an exact map, no in-band mode): the response probe's bound stands alone
            return None
        bound = self.bounds.response_error
        if not self.damped or phase + response <= bound:
            return None
        return ProbeResult.fail(Failure.ACCURACY, f"the {measured['phase_worst_mode_hz']:.4g} Hz mode (damping ratio "
                                f"{measured['phase_worst_damping_ratio']:.3g}, the loads' share "
                                f"{measured.get('phase_worst_weight', 1.0):.3g}) accumulates a phase error {phase:.3g} over "
                                f"its memory {measured['phase_memory_s']:.3g} s" + (f", with the response error "
                                f"{response:.3g}" if response else "") + f" > {bound:g}", dict(measured),
                                # before the response probe: a fifth of the bound left for its error
                                ratio=(phase + response) / bound if response else phase / (PHASE_SHARE * bound))

    def eigen(self, scheme: Scheme, h: float, n_run: int) -> ProbeResult:
        m, rest = self.cdt.model, np.zeros(self.cdt.nv)
        # rigid ties are soft constraints stiffened to the step: the continuous system is that of this step
        s = forward_eigenvalues(m, self.q0, rest, ties_like=(h, scheme)) if m.neq else self.s
        r = eigen_probe(m, h, scheme, qpos=self.q0, qvel=rest, bandwidth_hz=self.band, s_cont=s)
        modes = r.pop("modes")
        fe = max((abs(x["frequency_error"]) for x in modes), default=0.0)
        ae = max((abs(x["amplitude_change_per_100_periods"]) for x in modes), default=0.0)
        tol = max(1e-8, min(1e-6, 0.01 / max(n_run, 1)))  # 1e-8: the probe's resolution
        r.update(max_frequency_error=fe, max_amplitude_change=ae, growth_tolerance_per_step=tol)
        if not r["max_abs_mu"] <= 1 + tol:
            return ProbeResult.fail(Failure.UNSTABLE, f"unstable: |mu| = {r['max_abs_mu']:.9g} per step > 1 + {tol:.2g}",
                                    r, modes=modes)
        ratio = bound_ratio(self.bounds, fe, ae)
        if ratio > 1:
            return ProbeResult.fail(Failure.ACCURACY, f"in-band frequency error {100 * fe:.3g} %, amplitude change "
                                    f"{100 * ae:.3g} % per 100 periods", r, modes=modes, ratio=ratio)
        return ProbeResult(r, tuple(modes))

    def reference(self, h, scheme: Scheme | None = None):
        """RK4 at a quarter of ``h`` or at omega h = 2 for the stiffest mode, whichever is smaller (a divisor of h);
        ``scheme``: the candidate, whose rigid ties (stiffened to its step) the reference keeps (the same model)."""
        k = int(np.ceil(h / min(h / 4, 2.0 / self.wmax) - 1e-9))
        ties = (h, scheme) if scheme is not None and self.cdt.model.neq else None
        key = (k, None if ties is None else (h, scheme.name, scheme.rho_inf))
        if key not in self._ref:
            self._ref[key] = self._converged(h / k, ties)
        out, h_ref, _ = self._ref[key]
        return out, h_ref

    def _converged(self, h_ref: float, ties) -> tuple[tuple, float, float]:
        """(the reference window, its step, its resolution). MuJoCo's RK4 holds the turning coefficients of a spinning
        model fixed over each step (refreshed between steps): first order in the turning, so on Lin & Parker turning at
        60 rpm under a side load RK4 at 1.25e-5 s is 4.4e-2 of a planet mesh's ripple off RK4 at 2e-7 s. There the
        step is halved until two successive references agree within ``REFERENCE_RESOLUTION`` of the response bound
        (at most ``REFERENCE_HALVINGS`` times); the finer one is the reference, their difference its resolution."""
        ref = schemes.reference()
        Y = self.simulated(ref, h_ref, ties_like=ties)
        if not (self.spinning and self.cdt.has_rotating_coefficients()):
            return Y, h_ref, 0.0
        res = float("inf")
        for _ in range(REFERENCE_HALVINGS):
            finer = self.simulated(ref, h_ref / 2, ties_like=ties)
            if not np.all(np.isfinite(finer[1])):
                break
            res = element_error(*Y, *finer, self.ex.names, self.band)[0]
            Y, h_ref = finer, h_ref / 2
            if res <= REFERENCE_RESOLUTION * self.bounds.response_error:
                break
        return Y, h_ref, res

    def _resolution(self, h, scheme) -> float:
        """The resolution of the response reference of ``scheme`` at ``h`` (``_converged``; 0: not a turning model)."""
        k = int(np.ceil(h / min(h / 4, 2.0 / self.wmax) - 1e-9))
        ties = scheme is not None and self.cdt.model.neq
        return self._ref[(k, (h, scheme.name, scheme.rho_inf) if ties else None)][2]

    def simulated(self, scheme, h, *, ties_like=None):
        """(t, channels) of the response window stepped by a MuJoCo-stepped ``scheme`` at ``h`` (``ties_like``: the
        rigid ties of another run, ``probes.set_method``)."""
        ex = self.ex
        q, v = ex.state(ex.t0)
        n = int(round(ex.duration / h))
        Q, V = simulate(self.cdt, scheme, h, n, q, v, ex.loads, ex.t0, bias_correction=self.spinning,
                        ties_like=ties_like)
        return ex.t0 + h * np.arange(n + 1), ex.channels(Q, V)

    def response(self, scheme: Scheme, h: float, n_run: int = 0) -> ProbeResult:
        if self.ex is None:
            return schemes.PASSED
        (t_ref, Y_ref), h_ref = self.reference(h, scheme)
        if not np.all(np.isfinite(Y_ref)):  # the case's loads blow up even the converged reference
            raise RunError(f"the case's loads drive the model to a non-finite state within "
                           f"[{self.ex.t0:.6g}, {self.ex.t0 + self.ex.duration:.6g}] s even with RK4 at {h_ref:.3g} s: "
                           "check the load magnitudes and the model's supports (a free body under a load accelerates "
                           "without bound)")
        t, Y = scheme.response_window(self, h)
        if not np.all(np.isfinite(Y)):
            return ProbeResult.fail(Failure.BLOWUP, f"the response blows up at {h:.3g} s", {"response_error": float("inf")})
        err, worst = element_error(t, Y, t_ref, Y_ref, self.ex.names, self.band)
        r = {"response_error": err, "response_window_s": [self.ex.t0, self.ex.t0 + self.ex.duration],
             "response_reference": f"rk4 at {h_ref:.4g} s", "response_worst_channel": worst,
             "response_reference_resolution": self._resolution(h, scheme),
             "response_bound_enforced": self.damped}
        if self.damped and not err <= self.bounds.response_error:
            return ProbeResult.fail(Failure.RESPONSE, f"in-band response error {err:.3g} > {self.bounds.response_error:g}",
                                    r, ratio=err / self.bounds.response_error)
        return ProbeResult(r)

    def spin(self, scheme: Scheme, h: float, n_run: int = 0) -> ProbeResult:
        if not self.spinning:
            return schemes.PASSED
        g = spin_growth(self.cdt, scheme, h, qvel0=self.qvel0, duration=self.duration)
        r = {"spinning_energy_growth_over_run": g}
        if g > 0.01:
            return ProbeResult.fail(Failure.SPINNING, f"grows {100 * g:.3g} % over the run while spinning", r)
        return ProbeResult(r)


def modal_participation(rest: StateLinearisation, ex: Excitation, duration: float,
                        n: int = 2001) -> tuple[np.ndarray, np.ndarray]:
    """(f_hz (k,), weight (k,)) per elastic mode at rest: the largest share of an element's force swing that the
    case's loads can leave ringing in that mode. A load history whose modal force phi^T f(t) ranges over r (over
    ``n`` instants of the run) leaves a free vibration of at most r / omega^2 in the mode (a step of r; a ramp or
    a smoother change leaves less; the run starts quasi-static); the mode's force in each element per unit modal
    coordinate is the channel map of its shape. Each element's swing is taken as the range of its quasi-static
    force under the same loads (the dynamic one is larger: the weight is an upper bound), elements whose swing is
    a numerical zero (``probes.ZERO_SWING`` of the largest element force) not judged, as in ``element_error``; a
    weight is at most 1 (a mode at full swing)."""
    md = rest.modes()
    el = ~md.zero
    Phi, w2 = (md.T @ md.vectors)[:, el], md.omega2[el]
    t = np.linspace(0.0, duration, n)
    F = np.asarray(ex.loads(t), float)  # (n, nv)
    P = F @ Phi  # (n, k) the modal forces
    static = (P / w2) @ Phi.T  # (n, nv) the quasi-static elastic deflection
    zero = np.zeros((1, Phi.shape[0]))
    Y0 = ex.channels(zero, zero)[0]
    Ys = ex.channels(static, np.zeros_like(static)) - Y0  # (n, channels)
    Ym = ex.channels(Phi.T.copy(), np.zeros_like(Phi.T)) - Y0  # (k, channels): per unit modal coordinate
    amp = (P.max(axis=0) - P.min(axis=0)) / w2  # (k,) the free amplitude a load change of that range leaves
    groups = force_elements(ex.names)
    level = max((float(np.abs(Ys[:, cs]).max()) for cs in groups.values()), default=0.0)
    weight = np.zeros(len(w2))
    for cs in groups.values():
        sw = float(swing(Ys[:, cs]).max())
        if not sw > ZERO_SWING * level:
            continue
        weight = np.maximum(weight, np.abs(Ym[:, cs]).max(axis=1) * amp / sw)
    return np.sqrt(np.abs(w2)) / (2 * np.pi), np.minimum(weight, 1.0)


def accumulated_phase(modes: list[dict], duration: float,
                      participation: tuple[np.ndarray, np.ndarray] | None = None) -> dict:
    """The largest error a ring of an in-band mode reaches through its phase error, as a share of its starting
    amplitude: 2 pi f |delta| max over t <= T of t exp(-t / tau) (``delta``: the scheme's relative frequency error of
    that mode, ``frequency_error`` of ``modes``, the eigen probe's; tau = 1 / (2 pi f zeta) its memory, ``zeta`` its
    damping ratio; T the run's ``duration``). A relative frequency error of a lightly damped mode turns into a phase
    error that grows with time while the ring decays (issue 24: on NREL after a grid fault, zeta 1.6e-4 at 12 Hz,
    memory 80 s): the ring A exp(-t / tau) cos(omega t) stepped at omega (1 + delta) is off by A exp(-t / tau) 2
    |sin(omega delta t / 2)| <= A omega |delta| t exp(-t / tau), whose largest is at t = tau (tau / e) or at the run's
    end (T exp(-T / tau)) when the memory outlasts the run (``envelope_s``; before, min(T, tau): e times more where the
    memory ends within the run). Times the share of an element's swing the case's loads can leave ringing in that
    mode (``modal_participation``: the nearest elastic mode's weight, 1 when none lies within 5 % or the loads are not
    known). The largest over the modes, the mode, its damping ratio, memory min(T, tau) (the windows' length after a
    load change, ``verify``), envelope time and weight. A free ring's bound, as the weight is a free ring's: a mode
    the loads keep driving at its own frequency settles at about |delta| / zeta of its forced amplitude, e times this
    (the former min(T, tau) figure); the gear-excited runs' windows last the modes' memory for that (``verify``), and a
    periodic load near an in-band mode is verified by the windows only, not bounded here."""
    out = {"phase_error_over_memory": 0.0, "phase_worst_mode_hz": 0.0, "phase_worst_damping_ratio": 0.0,
           "phase_memory_s": 0.0, "phase_envelope_s": 0.0, "phase_worst_weight": 0.0}
    for x in modes:
        f = float(x.get("frequency_hz", 0.0))
        if not f > 0:
            continue
        w, z = 2 * np.pi * f, float(x.get("damping_ratio") or 0.0)
        memory = min(duration, 1.0 / (w * z)) if z > 0 else duration
        envelope = envelope_s(w * z, duration)
        weight = 1.0
        if participation is not None and len(participation[0]):
            j = int(np.argmin(np.abs(participation[0] - f)))
            if abs(participation[0][j] - f) <= 0.05 * f:
                weight = float(participation[1][j])
        phase = w * abs(float(x.get("frequency_error", 0.0))) * envelope * weight
        if phase > out["phase_error_over_memory"]:
            out = {"phase_error_over_memory": phase, "phase_worst_mode_hz": f, "phase_worst_damping_ratio": z,
                   "phase_memory_s": memory, "phase_envelope_s": envelope, "phase_worst_weight": weight}
    return out


def gear_candidates(names: list[str], rho_inf: float = 1.0) -> list[str]:
    """The default schemes a gear run (excited meshes, dead bands: ``Excitation.gears``; no step given) chooses from:
    those whose probes see its excitation (``excited_gears``: linear-local) or bring in the one that does (the linear
    maps: the frozen map's dead band brings in linear-local), and MuJoCo's RK4, the last resort: its response probe is
    as blind to the excitation as the others', but its run and its windows step MuJoCo's excited model (a failed
    window moves it to linear-local by name, ``run.run_case``, whose redos are priced: ``WholeProcess.priced``). Left
    out: midpoint, generalized-alpha (so a case's ``rho_inf`` and the spin ladder apply to a gear run only with the
    integrator named), implicitfast and euler, whose response probe steps the model without its excitation (no
    ``MeshExcitation`` hook) and is no evidence for the run: on the excited NREL grid fault generalized-alpha at
    5e-5 s passed those probes, was chosen as the cheapest, and read 0.302 in its window; the redo then named
    linear-local, whose choice then had no whole-process prediction to price MuJoCo's converged stepping against,
    and its three redos ran out (686 CPU-s, unverified)."""
    ref = schemes.reference().name
    kept = []
    for n in names:
        s = schemes.get(n, rho_inf)
        if n == ref or s.linear or s.excited_gears:
            kept.append(n)
    return kept


def envelope_s(decay_rate: float, duration: float) -> float:
    """max over 0 <= t <= ``duration`` of t exp(-``decay_rate`` t) (``accumulated_phase``): 1 / (e rate) where the
    ring has decayed within the run, else duration exp(-rate duration); the run's length when undamped."""
    if not decay_rate > 0:
        return float(duration)
    t = min(float(duration), 1.0 / decay_rate)
    return t * float(np.exp(-decay_rate * t))


def choose_step(cdt: CompiledDriveTrain, *, bandwidth_hz: float, output_interval: float,
                time_step: float | None = None, integrator: str | None = None, unchecked: bool = False,
                qvel0: np.ndarray | None = None, duration: float = 1.0, rho_inf: float = 1.0,
                excitation: Excitation | None = None, bounds: AccuracyBounds = AccuracyBounds(),
                candidates: tuple[str, ...] | None = None, nonlinear: str | None = None,
                rest: StateLinearisation | None = None, converged: tuple[float, str] | None = None,
                priced: bool = False) -> StepChoice:
    """The cheapest scheme and whole-number-of-steps-per-sample step that pass the probes (module docstring).
    ``time_step`` given: probed, not chosen (MuJoCo's integrators also checked against their stability
    limit); ``unchecked``: taken as given. ``qvel0``: the run's initial spin; ``excitation``: the response
    probe's window (None: no response probe); ``rho_inf``: the core's numerical damping (1: none);
    ``candidates``: the names of the schemes to choose from (``schemes.REGISTRY``; default
    ``schemes.default_names``); ``nonlinear``: why the run is not linear (a speed-dependent generator, excited
    meshes; None: it may be), so that the linear schemes are not candidates; ``rest``: the run's linearisation at rest
    (``rest_linearisation``; None: taken here). ``converged``: (step, why): MuJoCo's converged stepping at that step,
    no search (the redo of a chosen run whose window failed, ``run.run_case``). ``priced``: a redo's scheme or step,
    named by ``run.run_case``: the choice is kept, its whole-process prediction against MuJoCo's converged stepping
    recorded (``WholeProcess.priced``), so that a failed window of it prices its next step (``run._converged_redo``)."""
    names = [integrator] if integrator else list(candidates or schemes.default_names(rho_inf))
    if (not integrator and candidates is None and time_step is None and excitation is not None
            and excitation.gears is not None):
        names = gear_candidates(names, rho_inf)
    chosen = [schemes.get(n, rho_inf) for n in names]
    if nonlinear and integrator and chosen[0].linear:
        raise RunError(f"integrator {integrator}: {nonlinear}")
    # an unchecked run without a scheme takes the first default, which the laws may refuse as well
    first = integrator or (names[0] if unchecked else None)
    laws_refused = refusal(cdt, first) if first and getattr(chosen[0], "linear_bulk", False) else None
    if laws_refused:
        raise RunError(f"integrator {first}: {laws_refused}" if integrator else
                       f"an unchecked step without an integrator takes {first}: {laws_refused}; name one that takes "
                       "them (--integrator)")
    # the followed maps step turning carriers' angles and the rolling bearings' laws; with neither, nothing (their
    # kernels failed on numpy's zero-size errors)
    if not cdt.has_rotating_coefficients() and getattr(cdt, "nonlinear_bearings", None) is None:
        kept = [(n, s) for n, s in zip(names, chosen) if not getattr(s, "follows_carriers", False)]
        if not kept:
            what = f"integrator {names[0]}" if integrator else f"the redo's candidates {' and '.join(names)}"
            raise RunError(f"{what}: the followed maps step what turns with a carrier angle and the rolling bearings' "
                           "laws, and this model has neither (no planetary stage above the torsional level, no "
                           "spinning flexible body, no bearing laws): take --integrator linear (the same "
                           "linearisation, frozen) or one of MuJoCo's (rk4, implicitfast, ...)")
        names, chosen = [n for n, _ in kept], [s for _, s in kept]
    if unchecked:
        if time_step is None:
            raise ValueError("an unchecked run needs an explicit time step")
        n = max(1, int(np.ceil(output_interval / time_step - 1e-9)))
        return StepChoice(output_interval / n, names[0], "given, unchecked (no stability check, no probe)",
                          bandwidth_hz, [], chosen[0].rho_inf)
    spinning_flex = qvel0 is not None and any(
        "spin" in cdt.components[n].dofs and abs(qvel0[cdt.components[n].dofs["spin"]]) > 0 for n in cdt.flexible)
    if spinning_flex and not integrator:  # a loaded flexible body at speed: not the schemes that grow there
        chosen = [s for s in chosen if s.spinning_flexible]
    prover = Prover(cdt, bandwidth_hz=bandwidth_hz, bounds=bounds, qvel0=qvel0, duration=duration,
                    excitation=excitation, nonlinear=nonlinear, rest=rest)
    if time_step is not None:
        for s in chosen:
            s.check_given_step(time_step, prover.wmax)
    band = Band(bandwidth_hz, prover.w_band, prover.wmax, output_interval, bounds, time_step)
    judge = None
    if converged is not None and excitation is not None:
        ref = WholeProcess(prover, band, duration).choice(redo=converged)
        if ref is None:
            raise ConvergedRefused(f"MuJoCo's converged stepping at {converged[0]:.4g} s: its eigen probe refused it")
        return ref
    if WHOLE_PROCESS and not integrator and time_step is None and candidates is None and excitation is not None:
        judge = WholeProcess(prover, band, duration)
        if judge.covers_run():  # no probed scheme can be cheaper: its probes and windows alone step as long
            ref = judge.choice()
            if ref is not None:
                return ref
    choice = _search([s.candidate(band) for s in chosen], prover, band, duration=duration, switch=not integrator)
    if judge is not None:
        return judge.decide(choice)
    if priced and WHOLE_PROCESS and excitation is not None:
        return WholeProcess(prover, band, duration).priced(choice)
    return choice


class ConvergedRefused(RunError):
    """A failed run's redo by MuJoCo's converged stepping (``choose_step(..., converged=...)``) that its own eigen probe
    refused (``run.run_case`` then redoes the run at a smaller step of its scheme); any other ``RunError`` of that redo
    is a failure of its own, said as such."""


# MuJoCo's converged stepping on a run with gear excitation (dead bands, a stepped stiffness): omega h at the stiffest
# mode at most this (``WholeProcess.converged_step``). On the excited NREL grid fault (``python -m
# benchmarks.excitation_cost --converged ...``, against RK4 at 1.645e-6 s) RK4 at omega h = 1.97 (1.389e-5 s) states
# 3.99e-3 by twice its whole-run difference to RK4 at half its step while its error over the run is 6.8e-3 (a
# separation of the hs mesh at 0.2515 s that the finer steps do not have): the half-step check is fooled outside RK4's
# asymptotic range; at 0.99 (6.94e-6 s) it states 0.0126 (its window fails: the redo path) against 4.83e-3, at 0.935
# (6.58e-6 s) 2.14e-3 against 9.2e-4. Two steps below the cap measured: not a proof for every gear run
GEAR_CONVERGED_WH = 1.0


class WholeProcess:
    """The choice counts the whole process: a probed scheme costs its loop plus its mandatory shadow windows
    (``verify.mandatory_windows``: the start, the large load changes, the end, each stepped by MuJoCo's RK4 at the
    windows' step), while MuJoCo's converged stepping over the whole run (RK4 at the step the windows take for the
    linear map, ``verify.reference_step``, the turning coefficients refreshed at every step) is the windows' reference
    itself and costs its loop plus the same windows measuring its own step error (RK4 at half its step,
    ``verify.check_step``, and the run replayed at its own: ``converged_check``). Costs are predicted in implicitfast steps (``Scheme.cost_per_step`` times the steps), a
    pure function of the model and the case (no timing: the choice stays the same on every machine).

    ``covers_run``: before any probe, when the RK4 steps the probes' response reference (one response window, three on
    a turning model at speed) and the
    mandatory windows take already reach those of the whole run and its own windows, no probed scheme can be cheaper;
    ``decide``: after
    the search, the chosen scheme's loop and windows against the whole run by RK4 (the probes are spent either way)."""

    def __init__(self, prover, band: Band, duration: float):
        self.prover, self.band, self.duration = prover, band, duration
        ex, dt = prover.ex, band.output_interval
        self.stiffest_hz = band.wmax / (2 * np.pi)
        self.h_ref = reference_step(dt, dt, self.stiffest_hz)
        fs = 1.0 / dt
        length = window_length(band.bandwidth_hz, fs, duration)
        n, k_last = int(round(length * fs)), int(round(duration * fs))
        self.windows = mandatory_windows(ex.loads, duration, fs, length, lead_s=onset_lead(band.bandwidth_hz, fs))
        self._n, self._k_last, self._dt, self._length = n, k_last, dt, length
        self.window_s = self._windows_s(n)  # the RK4 time the windows step
        # a gear run (the probes' excitation carries its MeshExcitation's factory): its windows last the in-band
        # modes' memory (``verify.long_window``)
        self.long = getattr(ex, "gears", None) is not None
        # the response probe's RK4 reference, at least once for the scheme that passes; a turning model's at the step and
        # at its half (``Prover._converged``): three window lengths at the coarser step
        turning = prover.spinning and prover.cdt.has_rotating_coefficients()
        self.response_s = ex.duration * (3 if turning else 1)
        self.rk4 = schemes.reference()
        self.refused = ""  # why the converged stepping's own probe refused it (then it is not tried again)

    def _windows_s(self, n: int, windows=None) -> float:
        """The time the mandatory windows (default ``self.windows``) step when each lasts at least ``n`` output samples
        (a load change's: its length), as ``ShadowVerifier`` takes them: ending by the run's end, a window inside
        another not taken again."""
        k_last = self._k_last
        taken: list[tuple[int, int]] = []
        for k, _, nk in self.windows if windows is None else windows:
            nk = max(nk, n)
            k = min(k, max(k_last - nk, 0))
            if not any(j <= k and k + min(nk, k_last - k) <= j + nj for j, nj in taken):
                taken.append((k, nk))
        return sum(min(nk, k_last - k) * self._dt for k, nk in taken)

    def window_time(self, choice: StepChoice) -> float:
        """The time the mandatory windows of ``choice`` step: a gear run's last its in-band modes' memory (the
        probe's ``phase_memory_s``, at least a window, at most the run; ``ShadowVerifier.n_long``), not the short
        windows' length; another run's largest load change's window lasts that memory after it (at most
        ``verify.MEMORY_WINDOW_MAX_S``, ``verify.mandatory_windows``) when its scheme steps the linearised equations
        (``verify.change_memory``)."""
        # as ``run._verify``: a probe without a memory (no in-band mode's phase error) gives windows over the run
        memory = float(choice.measured.get("phase_memory_s", 0.0) or self.duration)
        if not self.long:  # the largest load change's window over the memory after it (``verify.mandatory_windows``)
            return self._windows_s(self._n, mandatory_windows(self.prover.ex.loads, self.duration, 1.0 / self._dt,
                                                              self._length,
                                                              memory_s=change_memory(choice.scheme, False, memory),
                                                              lead_s=onset_lead(self.band.bandwidth_hz,
                                                                                1.0 / self._dt)))
        n_long = int(min(max(self._n, round(memory / self._dt)), self._k_last))
        return self._windows_s(n_long) if n_long > self._n else self.window_s

    def converged_step(self, choice: StepChoice | None) -> float:
        """The step of MuJoCo's converged stepping that stands in for ``choice``: RK4 at 2/omega_max (``h_ref``: the
        windows' step at the output interval), where its in-band error is (omega h)^4-small; on a gear run (dead bands,
        a stepped stiffness: RK4 converges slower through their events) the step the choice's own shadow windows take
        (``verify.reference_step`` of its step: min(h/4, 2/omega_max)), so that the run *is* their reference. The
        excited NREL grid fault's linear-local at 2.63e-5 s has windows at 6.58e-6 s, and RK4 at 2/omega_max (1.389e-5
        s) read 0.0082 over the run against RK4 at a quarter of its step (``benchmarks.excitation_cost``) with
        3.4e-6 stated. On a gear run it is at most ``GEAR_CONVERGED_WH`` / omega_max: RK4 through contact events is
        not in its asymptotic range at 2 / omega_max and its own windows' half-step difference understates its error
        there (module constant)."""
        if not self.long:
            return self.h_ref
        interval = self.band.output_interval
        cap = interval / int(np.ceil(interval * self.band.wmax / GEAR_CONVERGED_WH - 1e-9))
        h = min(self.h_ref, cap)
        return h if choice is None else min(h, reference_step(choice.dt, interval, self.stiffest_hz))

    def covers_run(self) -> bool:
        h = self.converged_step(None)
        own = self.converged_check(None) / self.rk4.cost_per_step * h  # its windows, in RK4 time at its step
        return self.window_s + self.response_s >= (self.duration + own) * (1 - 1e-9)

    def converged_check(self, choice: StepChoice | None) -> float:
        """The predicted cost (implicitfast steps) of the windows of MuJoCo's converged stepping standing in for
        ``choice`` (``run._verify``): the mandatory ones (a gear run's over the in-band modes' memory, ``window_time``;
        before the search: over the run), each stepped by RK4 at half its step (``verify.check_step``) and the run
        replayed at its own (``verify.replay``)."""
        h = self.converged_step(choice)
        if choice is not None:  # its own windows: MuJoCo's equations, no memory window after a change (``change_memory``)
            window_s = self.window_time(choice) if self.long else self.window_s
        else:
            window_s = self._windows_s(self._k_last) if self.long else self.window_s
        return self.rk4.cost_per_step * window_s * (1.0 / check_step(h) + 1.0 / h)

    def prediction(self, choice: StepChoice | None) -> dict:
        """The predicted cost (implicitfast steps) of ``choice`` (its loop and mandatory windows) and of the whole run
        by MuJoCo's converged stepping."""
        rk4 = self.rk4.cost_per_step
        h_conv = self.converged_step(choice)
        own = self.converged_check(choice)
        out = {"unit": "implicitfast steps (Scheme.cost_per_step x steps)",
               "mujoco_converged_s": h_conv, "mujoco_converged": rk4 * self.duration / h_conv + own,
               "mujoco_converged_loop": rk4 * self.duration / h_conv, "mujoco_converged_verification": own,
               "mandatory_windows": [why for _, why, _ in self.windows], "mandatory_window_s": self.window_s,
               "probe_reference_s": self.response_s}
        if choice is not None:
            h_shadow = reference_step(choice.dt, self.band.output_interval, self.stiffest_hz)
            laws = getattr(choice.scheme, "linear_bulk", False) and self.prover.cdt.nonlinear_bearings is not None
            cost = ((GAUSS_LAWS_STEP_COST if getattr(choice.scheme, "stages", None) else LAWS_STEP_COST) if laws
                    else choice.scheme.cost_per_step)
            loop = cost * self.duration / choice.dt
            # each window: RK4 at the shadow's step, and the run's own scheme replayed over it (``verify.replay``)
            window_s = self.window_time(choice)
            ver = rk4 * window_s / h_shadow + cost * window_s / choice.dt
            out["mandatory_window_s"] = window_s
            out.update(scheme=choice.integrator, loop=loop, verification=ver, total=loop + ver,
                       verification_share=ver / loop if loop > 0 else float("inf"), time_step_s=choice.dt,
                       shadow_s=h_shadow, window_rk4=rk4 * window_s / h_shadow, output_interval_s=self._dt,
                       stiffest_hz=self.stiffest_hz)
        return out

    def choice(self, searched: StepChoice | None = None, *, redo: tuple[float, str] | None = None) -> StepChoice | None:
        """MuJoCo's converged stepping over the whole run, its eigen probe passed (stability at its step; its in-band
        modes' phase over their memory: ``Prover.prove``'s bound), or None when that fails (``searched`` stands).
        ``redo``: (its step, why): the redo of a chosen run whose window failed (``redo_cost``, ``run.run_case``)."""
        p, h = self.prover, self.converged_step(searched) if redo is None else redo[0]
        if self.refused:
            return None
        r = p.eigen(self.rk4, h, int(self.duration / h))
        if r.failure is not None:
            self.refused = r.message
            return None
        measured = dict(r.measured) | accumulated_phase(list(r.modes), self.duration, p.participation())
        measured["a_priori_error"] = measured["phase_error_over_memory"]
        if p.damped and measured["a_priori_error"] > self.band.bounds.response_error:
            self.refused = f"its accumulated phase {measured['a_priori_error']:.3g} > {self.band.bounds.response_error:g}"
            return None
        pred = self.prediction(searched)
        if redo is not None:  # the redo's own step (the prediction's costs stay those of the first choice)
            why = redo[1]
            pred["mujoco_converged_s"] = h
        elif searched is None:
            why = (f"its probes' RK4 reference ({self.response_s:.3g} s) and the mandatory shadow windows "
                   f"({self.window_s:.3g} s: {', '.join(pred['mandatory_windows'])}) alone step as long as the run "
                   f"({self.duration:.3g} s) and its own windows")
        else:
            why = (f"predicted {pred['mujoco_converged']:.3g} implicitfast steps ({pred['mujoco_converged_loop']:.3g} "
                   f"loop + {pred['mujoco_converged_verification']:.3g} its own windows) against {pred['total']:.3g} for "
                   f"{searched.integrator} at {searched.dt:.3g} s ({pred['loop']:.3g} loop + {pred['verification']:.3g} "
                   "mandatory shadow windows)")
        pred["chosen"] = "mujoco_converged"
        pred["why"] = why
        turning = ", the turning coefficients refreshed at every step" if p.cdt.has_rotating_coefficients() else ""
        how = (f"MuJoCo's converged stepping, the shadow windows' reference itself (RK4 at omega*h = "
               f"{self.band.wmax * h:.3g} at the stiffest mode{turning}), its own step error measured by windows of "
               f"RK4 at half its step; cheaper as a whole process: {why}")
        if searched is not None:  # what passed the probes, given way to the converged stepping
            pred["searched"] = {"scheme": searched.integrator, "rho_inf": searched.rho_inf, "time_step_s": searched.dt,
                                "measured": searched.measured}
        return StepChoice(h, self.rk4.name, how, self.band.bandwidth_hz, list(r.modes), None,
                          vars(self.band.bounds).copy(), measured, searched.tried if searched is not None else [],
                          None, pred, True)

    def decide(self, searched: StepChoice) -> StepChoice:
        """``searched``, or MuJoCo's converged stepping when that is predicted cheaper than its loop and mandatory
        windows; the prediction recorded either way (``StepChoice.whole_process``)."""
        pred = self.prediction(searched)
        if pred["mujoco_converged"] < pred["total"] and (ref := self.choice(searched)) is not None:
            return ref
        return self._kept(searched, pred, "")

    def priced(self, named: StepChoice) -> StepChoice:
        """``named`` (a redo's scheme or step, ``run.run_case``) as it is, its prediction recorded: MuJoCo's converged
        stepping is not chosen here (a redo's next failure weighs it, ``run._converged_redo``). Before, a named redo
        carried none, and on the excited NREL grid fault linear-local, named after generalized-alpha's failed window,
        stepped down to 1.152e-6 s until the redos ran out (686 CPU-s, unverified)."""
        pred = self.prediction(named)
        pred["compared"] = False  # kept as named: not "chosen over" the converged stepping (``run._verify``)
        return self._kept(named, pred, "a redo's scheme and step, kept as named (its next failed window weighs them): ")

    def _kept(self, choice: StepChoice, pred: dict, prefix: str) -> StepChoice:
        pred["chosen"] = choice.integrator
        pred["why"] = (f"{prefix}predicted {pred['total']:.3g} implicitfast steps ({pred['loop']:.3g} loop + "
                       f"{pred['verification']:.3g} mandatory shadow windows) against {pred['mujoco_converged']:.3g} "
                       f"for MuJoCo's converged stepping (RK4 at {pred['mujoco_converged_s']:.3g} s) over the whole run "
                       f"with its own windows ({pred['mujoco_converged_verification']:.3g})"
                       + (f", which its own probe refused ({self.refused})" if self.refused else ""))
        return dataclasses.replace(choice, whole_process=pred)


def redo_cost(pred: dict, ratio: float) -> float | None:
    """The predicted cost (implicitfast steps, as ``WholeProcess.prediction``) of a redo of the chosen scheme of
    ``pred`` (a run's ``step_choice.whole_process``) at ``ratio`` times its step: its loop and the replay of its windows
    grow as 1 / ratio, the windows' RK4 as their step shrinks (``verify.reference_step`` of the smaller step); None:
    no prediction was made."""
    if "window_rk4" not in pred:
        return None
    h = pred["time_step_s"] * ratio
    interval = pred["output_interval_s"]
    h = interval / int(np.ceil(interval / h - 1e-9))  # a whole number of steps per sample, as the redo takes it
    r = h / pred["time_step_s"]
    replay = pred["verification"] - pred["window_rk4"]
    shadow = reference_step(h, interval, pred["stiffest_hz"])
    return (pred["loop"] + replay) / r + pred["window_rk4"] * pred["shadow_s"] / shadow


def _search(queue: list[Candidate], prover, band: Band, *, duration: float, switch: bool = False) -> StepChoice:
    """Pop the cheapest candidate, probe it, return the first that passes (see the module docstring); ``switch``:
    no scheme was asked for, so a failing one may bring in another (``Scheme.follow_ups``)."""
    tried = []
    heapq.heapify(queue)
    while queue:
        c = heapq.heappop(queue)
        h = band.output_interval / c.n
        result, measured, modes = prover.prove(c.scheme, h, int(duration / h))
        if result.failure is None:
            probe_list = modes + ([{"spinning_energy_growth_over_run": measured["spinning_energy_growth_over_run"]}]
                                  if "spinning_energy_growth_over_run" in measured else [])
            return StepChoice(h, c.name, c.scheme.chosen_how(c, h, band), band.bandwidth_hz, probe_list, c.rho_inf,
                              vars(band.bounds).copy(), measured, tried, c.scheme.equations(prover))
        tried.append({"scheme": c.name, "time_step_s": h, "failed": result.message}
                     | ({"rho_inf": c.rho_inf} if c.rho_inf is not None else {}))
        for follow in c.scheme.follow_ups(c, result, band, switch=switch and band.time_step is None):
            heapq.heappush(queue, follow)
        if band.time_step is None and c.attempt < c.scheme.retries and result.failure in RETRIED:
            # accuracy failures: the errors are of the scheme's order (``Scheme.order``; halve for instability): the
            # step that meets the bound with 5 % to spare, a whole number of steps per sample
            ratio = result.ratio if result.ratio is not None else schemes.base.UNSTABLE_RATIO
            order = c.scheme.order if result.ratio is not None else 2
            # (5 % of the step at order 2, i.e. 10 % of the error: the same 10 % of the error at any order)
            m = max(c.n + 1, int(np.ceil(c.n * 1.05 ** (2.0 / order) * ratio ** (1.0 / order))))
            # a MuJoCo-stepped scheme (RK4 aside: the last resort) failing on its in-band modes (frequency, amplitude,
            # accumulated phase) not below
            # 1 / omega_max when the stiffest mode is far above the band: there RK4 (stable to omega h = 2.8 at the
            # stiffest mode, fourth order) is the cheaper scheme, and a mode error that a smaller step does not cure
            # (the midpoint rule's amplitude change on a lightly damped seed model) would shrink the step, and the
            # response probe's reference with it, without bound
            if (not c.scheme.linear and c.name != schemes.reference().name and result.failure is Failure.ACCURACY
                    and band.w_band < 0.5 * band.wmax and band.output_interval / m < 1.0 / band.wmax):
                tried[-1]["failed"] += (f"; the step that meets it is below 1 / omega_max = {1.0 / band.wmax:.3g} s "
                                        "(the stiffest mode): not tried")
                continue
            heapq.heappush(queue, Candidate(c.cost / c.n * m, c.name, m, c.how, c.attempt + 1, c.rho_inf, c.scheme))
    last = tried[-1]
    first = {}
    for x in tried:  # each scheme's first failure: why it was left
        first.setdefault(x["scheme"], f"{x['scheme']} at {x['time_step_s']:.3g} s: {x['failed']}")
    raise RunError(f"no time step passed the probes ({last['scheme']} at {last['time_step_s']:g} s: {last['failed']}); "
                   f"try {last['time_step_s'] / 2:.3g} s. Each scheme's first failure: " + "; ".join(first.values()))


def probe_step(cdt: CompiledDriveTrain, dt: float, *, integrator: str = "rk4", steps: int = 600, damped: bool = False,
               modes=None) -> list[dict]:
    """The time-domain probe (``probes.modal_probe``) of the MuJoCo integrator named ``integrator`` at step ``dt``."""
    return modal_probe(cdt, dt, schemes.get(integrator), steps=steps, damped=damped, modes=modes)


def choose_time_step(lin: LinearModel, fmax_hz: float) -> float:
    """The time-domain FRF's RK4 step: omega*dt <= 0.2 at the top of the band (GUIDE: amplitude 0.999,
    frequency to 0.05 %), and omega*dt <= 2 for the stiffest mode (inside RK4's stability limit 2.78)."""
    w2 = lin.modes(vectors=False).omega2
    wmax = np.sqrt(max(w2.max(), 1e-300))
    return float(min(0.2 / (2 * np.pi * fmax_hz), 2.0 / wmax))


__all__ = [
    "SPIN_RHO_LADDER",
    "AccuracyBounds",
    "Excitation",
    "Prover",
    "ConvergedRefused",
    "RunError",
    "StepChoice",
    "choose_step",
    "accumulated_phase",
    "envelope_s",
    "gear_candidates",
    "choose_time_step",
    "probe_step",
    "rest_eigenvalues",
    "rest_linearisation",
]
