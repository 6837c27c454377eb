"""Load-case files for transient runs: duration, output rate, initial state, inputs, generator, damping.

Component names may be the model's drive aliases ``@input`` and ``@output``. The signals (small pure functions of
time) are `signals.py`. Inputs are torques on a component's spin (``inputs``), force and moment vectors on a
component at a point (``loads``) and the hub loads of an OpenFAST file on the main shaft (``hub_loads``). A file path
is relative to the case file (made absolute by `load_case`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, Field, ValidationError, field_validator, model_validator

from . import aeroelastic
from .schema import FormatVersion, Strict
from .loader import ModelError, format_validation_error, read_data_file
from .signals import FileField, NonNeg, PosFloat, Signal, Window, check_values, signal_function

# beyond any drive train (high-speed generators turn at ~3000 rpm, turbomachinery ~1e5 rpm): a typing error, and
# centrifugal loads no step survives
MAX_RPM = 1e6


class Input(Strict):
    """A torque (N m, about the component's spin axis) on a named component."""

    component: str
    torque: Signal


Vector = tuple[Signal | None, Signal | None, Signal | None]  # x, y, z in the model frame; None: zero
Point = tuple[float, float, float]


class Load(Strict):
    """A force (N) and a moment (N m) on a component, each three signals along the model's (ground) x, y, z;
    the force acts at ``point`` (m, ground frame; default: the component's origin), which must lie on a
    spinning component's axis. They act through the body's Jacobian at the reference pose (small
    deflections; a moment about the spin axis is a torque on the spin)."""

    component: str
    point: Point | None = None
    force: Vector | None = None
    moment: Vector | None = None

    @model_validator(mode="after")
    def _check(self):
        if self.force is None and self.moment is None:
            raise ValueError("give a force, a moment or both")
        return self


class HubLoads(FileField):
    """The non-torque hub loads of an OpenFAST file on a component (default: the drive input, the rotor on
    the main shaft) at ``point`` (default: its origin): the shaft force (thrust and shear) and the bending
    moments at the rotor apex (``LSSTip*``) or the shaft's strain gauge (``LSSGag*``), from the fixed-frame
    channels (``*s``) or the rotating ones (``*a``) turned by the azimuth. ``axes``: the OpenFAST shaft axis
    along model x, y, z (default ys, zs, xs: a model with z downwind along the shaft and y up; '-ys' flips
    one); see `mjdrive.description.aeroelastic` for the frames. ``rotor_inertia``: ``polar_only`` (default)
    runs the component with only its polar inertia (as armature on its spin; its mass and transverse
    inertia made negligible), because OpenFAST's shaft loads are the loads of its rotor on the shaft with
    the rotor's own inertia forces in them (weight, platform and tower motion, tilt): keeping the model's
    rotor mass counts them twice; ``full`` keeps them (loads that are not the rotor's reaction)."""

    component: str = "@input"
    point: Point | None = None
    window: Window | None = None
    shift_to_zero: bool = True
    axes: tuple[str, str, str] = ("ys", "zs", "xs")
    scale: float = 1.0
    forces: bool = True
    thrust: bool = True  # with forces: the axial force LSShftFxa / RotThrust
    moments: bool = True
    moments_at: Literal["auto", "tip", "gauge"] = "auto"  # auto: tip if the file has it, else gauge
    rotor_inertia: Literal["polar_only", "full"] = "polar_only"

    def functions(self, base_dir: Path, field: str = "hub_loads"):
        """Six functions t -> (n,) or None (force x, y, z [N], moment x, y, z [N m]) and the channels used."""
        return aeroelastic.hub_load_functions(
            file=Path(base_dir) / self.file, span=self.window, shift_to_zero=self.shift_to_zero, axes=self.axes,
            scale=self.scale, forces=self.forces, thrust=self.thrust, moments=self.moments,
            moments_at=self.moments_at, field=field)


class Generator(Strict):
    """The generator model on a component (default: the model's drive output).

    ``torque``: prescribed (``input`` carries it); ``fixed``: locked rotor; ``free``: inertia only;
    ``slip_damper``: T = -D (w - w_sync) (seed appendix A, D default 50 kN m/(rad/s));
    ``induction``: Kloss curve T = -2 T_b / (s/s_b + s_b/s) with slip s = (w - w_sync)/w_sync.
    ``torque_signal`` is added for ``torque`` and ``slip_damper`` (e.g. a start-up ramp).
    ``generating``: true: the ``torque_signal`` is the generator's braking torque, > 0 while it generates
    (OpenFAST's GenTq), applied against the generator's rotation as the model turns it (the rotor turning
    forward: the sign from the drive train's rigid rotation, so one case fits every model); None (default): as
    given, and a run refuses a signal from an OpenFAST GenTq channel that makes the generator motor; false: as
    given, unchecked (a motoring case).
    """

    model: Literal["torque", "fixed", "free", "slip_damper", "induction"] = "torque"
    component: str = "@output"
    torque_signal: Signal | None = None
    damping_Nms_per_rad: PosFloat = 5.0e4
    sync_speed_rad_s: float = 0.0
    grid_frequency_hz: PosFloat = 50.0
    pole_pairs: Annotated[int, Field(ge=1)] = 2
    rated_slip: PosFloat = 0.01
    breakdown_torque_Nm: PosFloat | None = None
    breakdown_slip: PosFloat | None = None
    generating: bool | None = None

    @model_validator(mode="after")
    def _check(self):
        if self.generating and self.torque_signal is None:
            raise ValueError("generating: true needs a torque_signal (the generator's braking torque)")
        if self.model == "induction" and self.breakdown_torque_Nm is None:
            raise ValueError("induction: breakdown_torque_Nm is required")
        if self.model in ("fixed", "free") and self.torque_signal is not None:
            raise ValueError(f"torque_signal does not apply to a '{self.model}' generator")
        return self


class RotorAerodynamics(FileField):
    """Quasi-steady rotor aerodynamics: the torque Q = 1/2 rho pi R^3 V^2 Cq(lambda, beta), lambda = Omega R / V,
    from the rotor performance table ``file`` (ROSCO's ``Cp_Ct_Cq`` text layout, `mjdrive.io.rotor_performance`),
    the ``wind_speed`` (m/s) and the blade ``pitch`` (rad) signals, on a free rotor. The torque follows the model's
    own rotor speed to first order: linearised about ``reference_speed`` (rad/s; default: the initial speed), its
    slope dQ/dOmega at the start is a damper on the rotor's spin (`mjdrive.transient.rotor_aero`). ``outside_table``:
    what Cq is beyond the table's pitch range (`mjdrive.mechanics.rotor_aero.CqSurface.coefficient`)."""

    radius_m: PosFloat
    air_density_kg_m3: PosFloat = 1.225
    wind_speed: "Signal"
    pitch: "Signal"
    reference_speed: "Signal | None" = None
    # beyond the table's pitch range (a rotor pitching to feather): its edge value, or its last two columns' trend
    outside_table: Literal["edge", "linear"] = "edge"


class Rotor(Strict):
    """The rotor (default: the model's drive input): free with an optional torque, or at a prescribed speed:
    held at the initial speed (``speed_rpm``, any value: the flag) or following ``speed`` (a signal in
    rad/s, e.g. an OpenFAST RotSpeed; the run starts at its value at t = 0). A flywheel of
    ``flywheel_factor`` x the drive train's inertia on the rotor's spin takes the elastic fluctuations.
    Or free on quasi-steady ``aerodynamics`` (`RotorAerodynamics`): the torque follows its own speed. A prescribed
    speed suits a stiff drive train whose modes lie far above the rotor's; it clamps the rotor, so a drive-train
    mode that moves the rotor (the 1-2 Hz torsion of a wind turbine) rings against a wall at the wrong frequency."""

    component: str = "@input"
    torque: Signal | None = None
    speed_rpm: Annotated[float, Field(ge=-MAX_RPM, le=MAX_RPM)] | None = None
    speed: Signal | None = None  # rad/s
    aerodynamics: RotorAerodynamics | None = None
    flywheel_factor: PosFloat = 1.0e4

    @model_validator(mode="after")
    def _check(self):
        given = [k for k in ("torque", "speed_rpm", "speed", "aerodynamics") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"give the rotor one of a torque, a held speed_rpm, a speed signal or aerodynamics, "
                             f"not {given}")
        return self

    @property
    def held(self) -> bool:
        """True if the rotor's speed is prescribed (held or following ``speed``)."""
        return self.speed_rpm is not None or self.speed is not None


RotorAerodynamics.model_rebuild()


class Damping(Strict):
    """Damping added for the run: mesh dampers c = 2721 N s/m * kappa / 5e8 (seed section 4.4), and
    stiffness-proportional damping giving ``modal_ratio`` at ``at_hz`` (or an explicit ``beta``)."""

    mesh_seed_ratio: bool = False
    beta: NonNeg | None = None
    # at most critical at at_hz: stiffness-proportional damping grows with frequency, so the modes above at_hz are
    # damped more still; 1e6 was a typing error that asked for 39.6 GiB (MemoryError) before it was a field error
    modal_ratio: Annotated[float, Field(ge=0.0, le=1.0)] | None = None
    at_hz: PosFloat | None = None

    @model_validator(mode="after")
    def _check(self):
        if self.beta is not None and self.modal_ratio is not None:
            raise ValueError("give beta or modal_ratio, not both")
        if self.modal_ratio is not None and self.at_hz is None:
            raise ValueError("modal_ratio needs at_hz (the frequency where it holds)")
        return self


class Initial(Strict):
    """Operating point at t = 0: the drive train spins rigidly at ``speed_rpm`` of ``component``,
    deflected by the inputs' torques at t = 0 and the centrifugal loads (steady state)."""

    component: str = "@input"
    speed_rpm: Annotated[float, Field(ge=-MAX_RPM, le=MAX_RPM)] = 0.0


class Accuracy(Strict):
    """The accuracy the step choice proves (docs/transient.md): in-band frequency error, amplitude change per 100
    periods of an in-band mode, and the in-band response error of the mesh and bearing forces against a converged
    reference (each a fraction: 0.01 = 1 %); run.json records them with what the probes measured."""

    frequency_error: float = Field(5e-3, gt=0.0, le=0.1)
    amplitude_per_100_periods: float = Field(1e-2, gt=0.0, le=0.5)
    response_error: float = Field(1e-2, gt=0.0, le=0.5)


# the lowest spectral radius of the core (generalized-alpha): below it the in-band amplitude loss exceeds 17 % per
# 100 periods at omega h = 0.245 (transient/core.py); the case file, the run options, the CLI and the core check it
RHO_INF_MIN = 0.5


def check_rho_inf(value: float, field: str = "rho_inf") -> float:
    """``value`` when it is a spectral radius the core takes (RHO_INF_MIN to 1), else ValueError naming ``field``."""
    if not RHO_INF_MIN <= value <= 1.0:
        raise ValueError(f"{field}: {value:g} is outside [{RHO_INF_MIN:g}, 1] (the core's spectral radius at omega h -> "
                         f"infinity; below {RHO_INF_MIN:g} the in-band amplitude loss exceeds 17 % per 100 periods at "
                         "omega h = 0.245)")
    return value


# the time-stepping schemes a case may ask for, name -> what it is: filled by the scheme registry
# (transient/schemes/__init__.py registers each scheme here; ``import mjdrive`` imports it), so that a scheme's name is
# written once, beside the scheme, and the description layer imports nothing above it
SCHEMES: dict[str, str] = {}


def _known_scheme(name: str) -> str:
    if name not in SCHEMES:
        raise ValueError(f"'{name}' is not one of {', '.join(SCHEMES)}")
    return name


# a scheme's name in a case or a batch file (the JSON Schema lists the registered names when it is written)
SchemeName = Annotated[str, AfterValidator(_known_scheme),
                       Field(json_schema_extra=lambda schema: schema.update(enum=list(SCHEMES)))]


class LoadCase(Strict):
    format_version: FormatVersion = 1
    name: str
    description: str = ""
    duration: PosFloat  # s
    output_rate_hz: PosFloat = 2000.0
    bandwidth_hz: PosFloat = 1500.0
    time_step: PosFloat | None = None  # s; None: chosen from the bandwidth and proved by a probe
    # None: the cheapest that passes the probes; linear (the linearised equations' exact map), midpoint and
    # generalized-alpha are mjdrive's (docs/transient.md)
    integrator: SchemeName | None = None
    # the core's damping of out-of-band modes (1: none, RHO_INF_MIN: strongest; checked by ``check_rho_inf``)
    rho_inf: float = Field(1.0, json_schema_extra={"minimum": RHO_INF_MIN, "maximum": 1.0})
    accuracy: Accuracy = Accuracy()  # what the chosen step must keep (defaults: 0.5 %, 1 %, 1 %)
    level: Literal["torsional", "planar", "rigid"] | None = None
    initial: Initial = Initial()
    inputs: list[Input] = Field(default_factory=list)
    generator: Generator | None = None
    rotor: Rotor | None = None
    loads: list[Load] = Field(default_factory=list)
    hub_loads: HubLoads | None = None
    damping: Damping = Damping()
    # planet -> [radial, tangential] position error of its carrier pin (um, carrier frame), as `mjdrive stiffness
    # --pin-error`: the planet bearing's spring pulls the planet towards the displaced pin (a constant load R^T K6 e)
    pin_errors_um: dict[str, tuple[float, float]] = Field(default_factory=dict)
    stop_on_energy_factor: PosFloat = 2.0  # stop when the energy held exceeds this x (initial energy + energy the loads put in)

    @field_validator("rho_inf")
    @classmethod
    def _rho_inf(cls, v: float) -> float:
        try:
            return check_rho_inf(v)
        except ValueError as exc:  # pydantic prefixes the field path itself
            raise ValueError(str(exc).removeprefix("rho_inf: ")) from None

    @model_validator(mode="after")
    def _whole_output_intervals(self):
        """The run ends on an output sample: duration is a whole number of output intervals (an error,
        not a silent truncation or rounding; the message gives the nearest durations that are)."""
        n = self.duration * self.output_rate_hz
        interval = 1.0 / self.output_rate_hz
        if n < 1 - 1e-9:
            raise ValueError(f"duration: {self.duration:g} s is shorter than one output interval "
                             f"({interval:g} s = 1/output_rate_hz)")
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            lo, hi = np.floor(n) * interval, np.ceil(n) * interval
            raise ValueError(f"duration: {self.duration:g} s is not a whole number of output intervals "
                             f"({interval:g} s = 1/output_rate_hz): give {lo:.10g} s or {hi:.10g} s")
        return self

    def signals(self):
        """(field, signal, SI unit) of every signal of the case."""
        for k, inp in enumerate(self.inputs):
            yield f"inputs[{k}].torque", inp.torque, "N-m"
        for k, ld in enumerate(self.loads):
            for what, unit in (("force", "N"), ("moment", "N-m")):
                for i, sig in enumerate(getattr(ld, what) or ()):
                    if sig is not None:
                        yield f"loads[{k}].{what}[{i}]", sig, unit
        if self.generator is not None and self.generator.torque_signal is not None:
            yield "generator.torque_signal", self.generator.torque_signal, "N-m"
        if self.rotor is not None:
            if self.rotor.torque is not None:
                yield "rotor.torque", self.rotor.torque, "N-m"
            if self.rotor.speed is not None:
                yield "rotor.speed", self.rotor.speed, "rad/s"
            aero = self.rotor.aerodynamics
            if aero is not None:
                yield "rotor.aerodynamics.wind_speed", aero.wind_speed, "m/s"
                yield "rotor.aerodynamics.pitch", aero.pitch, "rad"
                if aero.reference_speed is not None:
                    yield "rotor.aerodynamics.reference_speed", aero.reference_speed, "rad/s"

    def warnings(self) -> list[str]:
        """What of the case the run never reaches (a grid fault, ramp, sine or chirp starting after its end), and a
        band far above what the output shows (more than twice its Nyquist frequency: legal, but the step then
        resolves content the recorded channels alias)."""
        out = [w for field, sig, _ in self.signals() for w in sig.warnings(self.duration, field)]
        nyquist = self.output_rate_hz / 2
        if self.bandwidth_hz > 2 * nyquist:
            out.append(f"bandwidth_hz: {self.bandwidth_hz:g} Hz is far above the output's Nyquist frequency "
                       f"({nyquist:g} Hz = output_rate_hz / 2): the step resolves content the recorded channels "
                       f"cannot show (it aliases); lower bandwidth_hz or raise output_rate_hz")
        return out

    def with_options(self, **options) -> "LoadCase":
        """The case with run options in place of its own (``bandwidth_hz``, ``time_step``, ``integrator``,
        ``duration`` ...; None: keep the case's), validated like the file: ``bandwidth_hz=0`` is an error
        naming the field, never ignored. Raises ModelError."""
        given = {k: v for k, v in options.items() if v is not None}
        try:
            return LoadCase.model_validate({**self.model_dump(exclude_unset=True), **given})
        except ValidationError as exc:
            raise ModelError(f"invalid run option\n{format_validation_error(exc)}") from None


def check_signals(case: LoadCase, base_dir: Path) -> None:
    """Make every signal (and the hub loads) and evaluate it over the run, [0, duration]: a bad file, channel,
    unit or window fails here, before the model is built (OpenFASTError or ValueError naming the field), and
    so does a value that is not finite or beyond any physical one (`signals.check_values`: on the output grid and
    at every sample of a table or file, so a NaN inside the run is found wherever it is)."""
    grid = np.linspace(0.0, case.duration, int(min(max(round(case.duration * case.output_rate_hz), 1024), 2e6)) + 1)
    for field, sig, unit in case.signals():
        fn = signal_function(sig, base_dir, unit=unit, field=field)
        check_values(fn, field, grid, case.duration)
    if case.hub_loads is not None:
        what = ("force x", "force y", "force z", "moment x", "moment y", "moment z")
        for fn, name in zip(case.hub_loads.functions(base_dir)[0], what):
            if fn is not None:
                check_values(fn, f"hub_loads ({name})", grid, case.duration)


def load_case(path: str | Path) -> tuple[LoadCase, Path]:
    path = Path(path)
    data = read_data_file(path, "case")
    if not isinstance(data, dict):
        raise ModelError(f"{path}: the case file must contain a mapping")
    try:
        case = LoadCase.model_validate(data, context={"base_dir": str(path.resolve().parent)})
    except ValidationError as exc:
        raise ModelError(f"{path}: invalid load case\n{format_validation_error(exc)}") from None
    try:
        check_signals(case, path.parent)
    except ValueError as exc:  # OpenFASTError, a table's file
        raise ModelError(f"{path}: {exc}") from None
    return case, path.parent
