"""The seam of the time-stepping layer: what a scheme is (``Scheme``), what it steps with (``Stepper``, one block
interface for the time loop), what a probe returns (``ProbeResult``, a ``Failure`` or none) and what the step
search holds (``Candidate``). The schemes themselves are the other modules of this package, one each; the
registry (``__init__``) names them.
"""

from __future__ import annotations

import enum
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import mujoco
import numpy as np


class RunError(RuntimeError):
    """The run stopped (instability, bad step); the data up to ``time`` were written."""


class Failure(enum.Enum):
    """Why a probe failed a step, and so what the search does next (``RETRIED``: a smaller step may cure it)."""

    UNSTABLE = "a mode grows per step"
    ACCURACY = "an in-band mode's frequency or amplitude error is beyond its bound"
    RESPONSE = "the in-band response error is beyond its bound"
    BLOWUP = "the response window blows up"
    SPINNING = "a perturbed rigid spin gains energy over the run"
    NOT_LINEAR = "the linearised equations do not hold for this run"
    ANGLES = "the frozen map's response depends on the angle its carriers turn through"


RETRIED = frozenset({Failure.UNSTABLE, Failure.ACCURACY, Failure.RESPONSE, Failure.BLOWUP})
UNSTABLE_RATIO = 4.0  # the retry's error ratio where a probe gives none (an instability): half the step


@dataclass(frozen=True)
class ProbeResult:
    """What one probe measured at one step: ``measured`` (what run.json records), ``modes`` (per in-band mode,
    the eigenvalue probes), ``failure`` (None: passed) with its ``message``, and ``ratio``: the error over its
    bound when a smaller step can meet it (second order: the retry's step scale), else None."""

    measured: dict = field(default_factory=dict)
    modes: tuple = ()
    failure: Failure | None = None
    message: str | None = None
    ratio: float | None = None

    @staticmethod
    def fail(failure: Failure, message: str, measured: dict | None = None, *, modes=(), ratio=None) -> "ProbeResult":
        return ProbeResult(measured or {}, tuple(modes), failure, message, ratio)


PASSED = ProbeResult()


def bound_ratio(bounds, frequency_error: float, amplitude_change: float) -> float:
    """The larger of the in-band errors over its bound (``stepping.AccuracyBounds``; above 1: the step fails, and
    the retry's scale): the eigenvalue probes of every scheme share it."""
    return max(frequency_error / bounds.frequency_error, amplitude_change / bounds.amplitude_per_100_periods)


@dataclass(frozen=True, order=True)
class Candidate:
    """A scheme at ``n`` steps per output sample in the step search, ordered by ``cost`` (steps per output sample x
    cost per step) then name; ``attempt``: the failed probes that led to this step; ``how``: why this step."""

    cost: float
    name: str
    n: int
    how: str
    attempt: int
    rho_inf: float | None
    scheme: "Scheme" = field(compare=False, repr=False)


@dataclass(frozen=True)
class Band:
    """What a scheme's first step follows from: the band edge ``bandwidth_hz`` (its highest mode inside at
    ``w_band`` rad/s), the stiffest mode ``wmax`` rad/s, the output interval, the accuracy ``bounds``
    (``stepping.AccuracyBounds``) and the step the user gave (None: chosen)."""

    bandwidth_hz: float
    w_band: float
    wmax: float
    output_interval: float
    bounds: object
    time_step: float | None = None

    def steps_per_sample(self, h: float) -> int:
        """A whole number of steps per output sample at most ``h`` long."""
        return max(1, int(np.ceil(self.output_interval / h - 1e-9)))


@dataclass
class RunContext:
    """What a stepper of the time loop takes: the compiled drive train ``cdt`` and its ``MjData`` ``d``, the step
    ``h``, ``refresh`` (the rotating coefficients' refresh, None when nothing turns), ``before_step`` (the mesh
    excitation's per-step hook or None), ``spinning`` (the run starts at speed), ``torque(j, qvel)`` (a
    speed-dependent generalised force or None), the linearised equations the step choice built (or None) and ``gears``."""

    cdt: object
    d: mujoco.MjData
    h: float
    refresh: object = None
    before_step: object = None
    spinning: bool = False
    torque: object = None
    equations: object = None
    gears: object = None  # the run's ``excitation.MeshExcitation`` (excited meshes, dead bands) or None


class Stepper(ABC):
    """The time loop's one interface to a scheme: start at the state in ``d``, then blocks of output samples."""

    exact_accelerations = False  # the block writes the samples' accelerations (buf["A"]); else central differences

    @abstractmethod
    def start(self, d: mujoco.MjData, t: float = 0.0) -> tuple[np.ndarray, np.ndarray | None]:
        """Begin at the state and loads in ``d`` (forward-evaluated) at time ``t`` (a shadow window's replay of the
        run from one of its samples, ``verify.replay``): (acceleration, tie forces or None) there."""

    @abstractmethod
    def block(self, buf: dict, t0: float, nb: int, sub: int, loads, *, refresh_every: int, stop: int | None) -> bool:
        """Step the ``nb`` output samples after ``t0`` (``sub`` steps each, ``loads(t)`` the applied forces) into
        rows 1.. of ``buf`` (``loop.TimeLoop._buffer``), ``buf["n"]`` the rows completed; end after row ``stop``
        (None: none) or at the first row that is not finite. True when it ended at such a row (a blow-up)."""

    def pose(self, Q: np.ndarray) -> np.ndarray | None:
        """Where the channel maps take their carrier-dependent entries for the states ``Q`` (None: ``Q``)."""
        return None

    @property
    def equations(self):
        """The linearised equations it steps (None: MuJoCo's own), which a replay of the run takes as they are."""
        return None


class Scheme(ABC):
    """One time-stepping scheme: its ``name`` (what a case asks for, what run.json records), its cost per step
    (relative to MuJoCo's implicitfast), its first step for a band, the probes that prove a step, how it sets the
    model and the stepper the time loop runs. ``retries``: accuracy failures retried at a smaller step;
    ``load_fraction``: where in a step the applied loads are taken (t + this h); ``linear``: it steps the
    linearised equations (not a run that is nonlinear); ``spinning_flexible``: it holds a loaded flexible body at
    speed; ``rho_inf``: the core's spectral radius (None for the others); ``step_error``: a smaller step reduces
    its error (False: the exact linear map); ``escalation``: the scheme a redo of a chosen run whose shadow window
    failed moves to when a smaller step does not help (``run.run_case``; None: none); ``stalls``: a redo whose
    smaller step did not halve the error moves on to ``escalation`` (False: it steps on down); ``excited_gears``: its
    probes and stepper carry the gear excitation (varying mesh stiffness, dead bands); ``order``: the order of its step
    error (the retries' and the redo's step scale: the error's ratio to the bound to the power 1 / order)."""

    name: str
    cost_per_step: float
    retries = 5
    load_fraction = 0.5
    linear = False
    spinning_flexible = True
    rho_inf: float | None = None
    step_error = True
    order = 2
    escalation: str | tuple[str, ...] | None = None  # several: the step choice takes the cheapest that passes
    stalls = True
    excited_gears = False
    predicts_refresh = False  # its stepper predicts the pose it refreshes the turning coefficients at (the core)

    @abstractmethod
    def first_step(self, band: Band) -> tuple[float, str]:
        """(step, why) of the scheme's first candidate."""

    def candidate(self, band: Band) -> Candidate:
        h, how = self.first_step(band)
        n = band.steps_per_sample(h)
        return Candidate(self.cost_per_step * n, self.name, n, how, 0, self.rho_inf, self)

    def check_given_step(self, h: float, wmax: float) -> None:
        """Refuse (``RunError``) a step the user gave that the scheme cannot take at all."""

    @abstractmethod
    def probes(self, prover) -> tuple:
        """The probes that prove a step of this scheme: callables (scheme, h, steps in the run) -> ProbeResult,
        in order (the first failure ends the proof)."""

    @abstractmethod
    def response_window(self, prover, h: float) -> tuple[np.ndarray, np.ndarray]:
        """(t, channels) of the response probe's window stepped by this scheme at ``h`` (``stepping.Prover``)."""

    def chosen_how(self, c: Candidate, h: float, band: Band) -> str:
        """What run.json says about the step that passed."""
        if not c.attempt:
            return c.how
        return (f"made smaller after {c.attempt} failed probe(s) (first: {c.how}): omega*h = "
                f"{2 * np.pi * band.bandwidth_hz * h:.3g} at the band edge {band.bandwidth_hz:g} Hz")

    def follow_ups(self, c: Candidate, result: ProbeResult, band: Band, *, switch: bool) -> list[Candidate]:
        """Candidates of another scheme that may pass where ``c`` failed with ``result`` (``switch``: the user asked
        for no scheme and no step, so the search may change them)."""
        return []

    def equations(self, prover):
        """The linearised equations a chosen step runs (None: the scheme steps MuJoCo)."""
        return None

    @abstractmethod
    def configure(self, m: mujoco.MjModel, h: float) -> float | None:
        """Set ``m`` to this scheme at step ``h``; the MuJoCo time step the rigid ties are stiffened to (None: MuJoCo
        does not step)."""

    @abstractmethod
    def stepper(self, run: RunContext) -> Stepper:
        """The time loop's stepper (the model already set by ``configure``)."""


class SteppedScheme(Scheme):
    """A scheme MuJoCo steps (``mj_step`` on a model ``configure`` set): its steppers advance one ``MjData`` output
    sample by output sample; the probes integrate, linearise and take its one-step map through it."""

    bias_corrected = False  # the spin probe extrapolates the bias forces as a spinning run does

    @abstractmethod
    def sample_stepper(self, m: mujoco.MjModel, d: mujoco.MjData, h: float, *, refresh=None, bias_correction=False,
                       before_step=None):
        """``core.CoreStepper`` or ``core.MujocoStepper`` (``start``, ``advance`` one output sample, ``run``)."""

    @abstractmethod
    def integrate(self, m, d, h: float, n: int, loads, t0: float, *, refresh=None, refresh_every: int = 1,
                  bias_correction: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(Q, V) (n + 1, nv) of ``n`` steps from the state in ``d`` under ``loads(t)``, taken at the scheme's load
        times (``probes.simulate``: the model already set)."""

    @abstractmethod
    def transition(self, m, d, h: float):
        """(x -> x after one step, the length of the scheme's own state beyond (q, v) in units of nv) for the
        one-step map (``probes.step_map``: the model already set)."""

    def probes(self, prover) -> tuple:
        return prover.eigen, prover.response, prover.spin

    def response_window(self, prover, h: float) -> tuple[np.ndarray, np.ndarray]:
        return prover.simulated(self, h)

    def stepper(self, run: RunContext) -> Stepper:
        m = run.cdt.model
        inner = self.sample_stepper(m, run.d, run.h, refresh=run.refresh, bias_correction=run.spinning,
                                    before_step=run.before_step)
        return SampleStepper(inner, m, run.d, run.h, self.load_fraction * run.h, run.torque)


class SampleStepper(Stepper):
    """A MuJoCo-stepped scheme in the time loop: one ``advance`` per output sample (the velocities one step after
    the previous sample and one before this one kept for the central-difference accelerations)."""

    def __init__(self, inner, m: mujoco.MjModel, d: mujoco.MjData, h: float, load_shift: float, torque):
        self.inner, self.m, self.d, self.h, self.load_shift, self.torque = inner, m, d, h, load_shift, torque

    def start(self, d: mujoco.MjData, t: float = 0.0) -> tuple[np.ndarray, np.ndarray | None]:
        self.inner.start()
        return d.qacc.copy(), self._constraint()

    def _constraint(self) -> np.ndarray | None:
        if not self.m.neq:
            return None
        mujoco.mj_forward(self.m, self.d)
        return self.d.qfrc_constraint.copy()

    def block(self, buf: dict, t0: float, nb: int, sub: int, loads, *, refresh_every: int, stop: int | None) -> bool:
        d = self.d
        U = loads(t0 + self.h * np.arange(nb * sub) + self.load_shift)
        Q, V, Vpre, Vfirst, C = buf["Q"], buf["V"], buf["Vpre"], buf["Vfirst"], buf["C"]
        qvel = d.qvel
        for i in range(1, nb + 1):
            self.inner.advance(U[(i - 1) * sub:i * sub], refresh_every=refresh_every, torque=self.torque,
                               out=(Vfirst[i], Vpre[i]))
            Q[i], V[i] = d.qpos, qvel
            if C is not None:
                C[i] = self._constraint()
            buf["n"] = i
            if not np.isfinite(qvel.sum()):
                return True  # blown up: the block ends here (its record reports it)
            if stop is not None and i >= stop:
                return False
        return False
