"""Transient runs: a load case on a model, integrated by MuJoCo, recorded channels written atomically.

A run is a pure function of (drive train, load case, options) -> files in the output folder
(``files.py``): ``run_case`` takes the objects in memory, ``run`` the model and case files. The
step and integrator are chosen and proved in ``stepping.py``; the generator models are
``generators.py``; the channels ``recorder.py``.

``prepare`` builds the model the case runs (the case's changes to the description applied once, the
flywheel of a prescribed rotor speed, added damping, the generator) and chooses the step; the time loop
then integrates output interval by output interval (the rotating coefficients refreshed often enough,
the state checked for blow-ups), and the summary adds each channel's statistics and dynamic amplification.
"""

from __future__ import annotations

import json

import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from threadpoolctl import threadpool_limits

from ..analysis.damping import (
    build_damped,
    add_stiffness_proportional_damping,
    beta_for_ratio,
    check_dampers,
    low_damping_warnings,
    modal_damping_ratios,
)
from ..analysis.channels import catalogue
from ..analysis.linear import mass_matrix, operating_point
from ..analysis.sharing import run_sharing
from ..analysis.static import pin_error_load
from ..analysis.steady import quasi_static_state, rigid_rotation
from ..description.case import LoadCase, check_signals, load_case, signal_function
from ..description.loader import load_model, parse_model
from ..description.model import DriveTrain
from ..mjcf.builder import CompiledDriveTrain
from ..mjcf.nonlinear_bearings import NonlinearBearings, run_guard
from . import schemes
from .block import BlockRecorder
from .excitation import MeshExcitation, contact_events, has_excitation
from .files import file_sources, memory_sources, run_record, write_run_files
from .generators import GeneratorModel, generator_model
from .inputs import Loads, add_polar_armature, case_inputs, polar_only
from .limits import excessive_loads
from .loop import TimeLoop, initial_state, response_window
from .probes import set_method
from .recorder import make_recorder
from .rotor_aero import AeroRotor
from .stepping import (AccuracyBounds, ConvergedRefused, Excitation, RunError, StepChoice, choose_step, redo_cost,
                       rest_linearisation)
from .verify import ShadowVerifier, Verification, VerificationError, change_memory, check, long_window

BLAS_THREADS = 1  # a run's dense matrices (tens to a few hundred DOF) are fastest on one BLAS thread
SEED_MESH_DAMPING = 2721.0 / 5.0e8  # N s/m per N/m (Al-Shyyab & Kahraman, seed section 4.4)


# ------------------------------------------------------------------------------------------------
def _resolve(name: str, dt_model, field: str) -> str:
    if name in ("@input", "@output"):
        if dt_model.drive is None:
            raise ValueError(f"{field}: '{name}' needs a 'drive' in the model file")
        return dt_model.drive.input if name == "@input" else dt_model.drive.output
    return name


@dataclass
class Prepared:
    cdt: CompiledDriveTrain
    case: LoadCase
    step: StepChoice
    inputs: list[tuple[np.ndarray, object]]  # (generalised-force direction (nv,), signal function)
    generator: GeneratorModel | None
    damping_report: list[dict]
    flywheel: dict | None
    qvel0: np.ndarray  # the initial velocity (nv,): the rigid spin at the case's initial speed (zero: at rest)
    rotor_speed: object | None = None  # a speed-held rotor's prescribed speed t -> rad/s (None: held at qvel0)
    warnings: list[str] | None = None  # what the user should know before trusting the run (lightly damped modes)
    stiffest_hz: float = 0.0  # the stiffest mode of the linearised model (the shadow windows' RK4 step)


def case_model(drive_train: DriveTrain, case: LoadCase, generator: GeneratorModel | None) -> DriveTrain:
    """The model description the case runs: the generator's change (a locked rotor) and the seed mesh
    damping, applied in one place to one copy (the drive train itself when the case changes neither).
    The case's level is applied by the build (``build(level=...)``); a hub-loaded rotor loses its mass and
    transverse inertia here (``hub_loads.rotor_inertia: polar_only``; `_hub_rotor` puts its polar inertia back)."""
    data = drive_train.model_dump(mode="json")
    changed = generator.adapt_description(data) if generator is not None else False
    hub = _hub_rotor(drive_train, case)
    if hub is not None:
        polar_only(data, hub)
        changed = True
    if case.damping.mesh_seed_ratio:
        for s in data["parallel_stages"]:
            s["mesh"]["damping"] = SEED_MESH_DAMPING * s["mesh"]["stiffness"]
        for s in data["planetary_stages"]:
            for k in ("sun_planet", "ring_planet"):
                s[k]["damping"] = SEED_MESH_DAMPING * s[k]["stiffness"]
        changed = True
    if not changed:
        return drive_train
    return parse_model(data)


def _hub_rotor(drive_train: DriveTrain, case: LoadCase):
    """The component that runs with its polar inertia only (hub loads with ``rotor_inertia: polar_only``), or None."""
    hub = case.hub_loads
    if hub is None or hub.rotor_inertia != "polar_only":
        return None
    name = _resolve(hub.component, drive_train, "hub_loads.component")
    comp = next((c for c in drive_train.components if c.name == name), None)
    if comp is None:
        raise ValueError(f"hub_loads.component: '{name}' is not a component of model '{drive_train.name}'")
    return comp


def _add_flywheel(cdt: CompiledDriveTrain, rot, rot_name: str) -> dict:
    """A prescribed rotor speed: a flywheel much heavier than everything the rotor drives."""
    mode = rigid_rotation(cdt, rot_name)
    J_reflected = float(mode @ mass_matrix(cdt) @ mode)
    J_add = rot.flywheel_factor * J_reflected
    # a flywheel on the spin axis is joint armature: polar inertia only, no tilt inertia
    cdt.model.dof_armature[cdt.components[rot_name].dofs["spin"]] += J_add
    return {"component": rot_name, "added_inertia_kgm2": J_add, "reflected_inertia_kgm2": J_reflected,
            "speed_error_bound": f"a torque T for t s changes the speed by T t / {J_add:.3g} rad/s"}


def _inputs(cdt: CompiledDriveTrain, case: LoadCase, drive_train: DriveTrain, rot_name: str | None,
            case_dir: Path) -> list[tuple[np.ndarray, object]]:
    """(generalised-force direction, signal function) of every prescribed input (`mjdrive.transient.inputs`)."""
    return case_inputs(cdt, case, lambda name, field: _resolve(name, drive_train, field), rot_name, case_dir)


def _pin_errors(cdt: CompiledDriveTrain, case: LoadCase) -> list[tuple[np.ndarray, object]]:
    """The case's carrier-pin position errors as one constant generalised force (`analysis.static.pin_error_load`:
    each planet bearing's compiled spring towards its displaced pin; a rolling planet bearing's tangent), or none."""
    if not case.pin_errors_um:
        return []
    errors = {p: (1e-6 * e[0], 1e-6 * e[1]) for p, e in case.pin_errors_um.items()}
    try:
        f = pin_error_load(cdt, errors)
    except ValueError as e:
        raise ValueError(str(e).replace("--pin-error", "pin_errors_um")) from None
    return [(f, lambda t: np.ones(np.shape(t)))]


def _initial_velocity(cdt: CompiledDriveTrain, case: LoadCase, drive_train: DriveTrain, rot_name: str | None = None,
                      rotor_speed=None) -> np.ndarray:
    """The rigid spin at the case's initial speed, or at a prescribed rotor speed's value at t = 0."""
    init = _resolve(case.initial.component, drive_train, "initial.component")
    qvel = np.zeros(cdt.model.nv)
    if case.initial.speed_rpm:
        if init not in cdt.components:
            raise ValueError(f"initial.component: '{init}' is not a component of model '{drive_train.name}'")
        qvel = rigid_rotation(cdt, init) * case.initial.speed_rpm * 2 * np.pi / 60
    if rotor_speed is None:
        return qvel
    held = rigid_rotation(cdt, rot_name) * float(rotor_speed(np.zeros(1))[0])
    if case.initial.speed_rpm and not np.allclose(qvel, held, rtol=1e-3, atol=1e-6 * np.abs(held).max()):
        rpm = held[cdt.components[rot_name].dofs["spin"]] * 60 / (2 * np.pi)
        raise ValueError(f"initial.speed_rpm: {case.initial.speed_rpm:g} rpm of '{init}' disagrees with rotor.speed at "
                         f"t = 0 ({rpm:.6g} rpm of '{rot_name}'); leave initial.speed_rpm out or make them agree")
    return held


def _aero_reference(rot, case_dir: Path):
    """A free aerodynamic rotor's reference speed t -> rad/s (where its torque is linearised), or None."""
    aero = rot.aerodynamics if rot is not None else None
    if aero is None or aero.reference_speed is None:
        return None
    return signal_function(aero.reference_speed, case_dir, unit="rad/s", field="rotor.aerodynamics.reference_speed")


def _aero_rotor(cdt: CompiledDriveTrain, rot, rot_name: str | None, case_dir: Path, qvel0: np.ndarray,
                inputs: list) -> AeroRotor | None:
    """A rotor on quasi-steady aerodynamics: its damper -dQ/dOmega on the spin and its torque appended to ``inputs``."""
    if rot is None or rot.aerodynamics is None:
        return None
    aero = AeroRotor(rot.aerodynamics, case_dir, float(qvel0[cdt.components[rot_name].dofs["spin"]]))
    inputs.append(aero.attach(cdt, rot_name))
    return aero


def _excitation(cdt, inputs, generator, flywheel, qvel0, rotor_speed, duration: float, band: float,
                drive_train=None) -> Excitation:
    """The response probe's window of the case: its loads where they change fastest, from the run's starting
    state there, measured on the mesh and bearing forces; ``gears`` where the gear excitation of ``drive_train`` is
    the run's only nonlinearity (the linear-local scheme)."""
    loads = Loads(cdt, inputs, generator, flywheel, qvel0, rotor_speed, duration)
    t0, length = response_window(loads, duration, band)
    rec = make_recorder(cdt, None)
    brec = BlockRecorder(cdt, rec)
    forces = [i for i, n in enumerate(rec.names) if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]

    def channels(Q, V, pose=None):  # the forces [N] (the moments' floor would need their own largest channel)
        return brec.values(Q, V, np.zeros_like(V), pose=pose)[:, forces]

    local = (drive_train is not None and has_excitation(drive_train) and cdt.nonlinear_bearings is None
             and not (generator is not None and generator.speed_dependent))
    return Excitation(loads, lambda t: initial_state(cdt, generator, qvel0, loads, t), channels, t0, length,
                      tuple(rec.names[i] for i in forces),
                      (lambda: MeshExcitation(cdt, drive_train)) if local else None)


def _nonlinear(cdt: CompiledDriveTrain, drive_train: DriveTrain, generator: GeneratorModel | None) -> str | None:
    """Why the run's equations are not linear (the linear scheme then does not apply), or None. The rolling
    bearings' laws are not named here: the followed map takes them as local forces, and the linear-bulk schemes that do
    not are refused with their reason (``bearing_forces.refusal``)."""
    if generator is not None and generator.speed_dependent:
        return f"the generator's torque depends on its speed ({type(generator).__name__})"
    if has_excitation(drive_train):
        return "the model has excited meshes or bearing clearances (a varying stiffness, a transmission error, dead bands)"
    band = cdt.model.tendon_lengthspring
    if cdt.model.ntendon and np.any(band[:, 1] > band[:, 0]):
        return "a spring of the model has a dead band"
    return None


def attach_bearing_laws(cdt: CompiledDriveTrain, drive_train: DriveTrain) -> None:
    """The rolling bearings of ``drive_train`` as their own laws in every MuJoCo step of the run on ``cdt`` (its
    ``nonlinear_bearings``: the probes' windows, the time loop, the shadow windows; `mjcf.nonlinear_bearings`)."""
    laws = drive_train.rolling_bearings()
    cdt.nonlinear_bearings = NonlinearBearings(cdt, laws) if laws else None


def bearing_model(cdt: CompiledDriveTrain) -> dict:
    """What run.json says of the bearings a run integrated."""
    if cdt.nonlinear_bearings is not None:
        return cdt.nonlinear_bearings.describe()
    return {"model": "constant springs (each bearing's compiled 6x6 stiffness and damping)", "bearings": {}}


def _check_loads(cdt: CompiledDriveTrain, case: LoadCase, loads: Loads) -> None:
    """ValueError before the run when the loads alone accelerate a DOF beyond what MuJoCo simulates
    (`limits.excessive_loads`, on up to 4097 times of the output grid): no time step could run them."""
    t = np.linspace(0.0, case.duration, int(min(round(case.duration * case.output_rate_hz), 4096)) + 1)
    why = excessive_loads(mass_matrix(cdt), loads(t), t, cdt.dof_labels)
    if why is not None:
        raise ValueError(f"loads of case '{case.name}': {why}")


def prepare(drive_train: DriveTrain, case: LoadCase, case_dir: Path, *, time_step: float | None = None,
            bandwidth_hz: float | None = None, integrator: str | None = None, unchecked: bool = False,
            rho_inf: float | None = None, converged: tuple[float, str] | None = None,
            candidates: tuple[str, ...] | None = None, priced: bool = False) -> Prepared:
    """Build the model for the case (generator lock, flywheel, mesh damping) and choose the step.
    ``case_dir``: where the case's table signals are read; ``converged``: (step, why): MuJoCo's converged stepping
    at that step (``stepping.choose_step``: a redo, ``run_case``); ``candidates``: the schemes the step choice takes
    the cheapest of (a redo's escalation to several, ``Scheme.escalation``; None: the defaults); ``priced``: a redo's
    scheme or step, its whole-process prediction recorded (``stepping.choose_step``)."""
    check_signals(case, case_dir)  # files, channels, units and windows fail before the build
    gen, rot = case.generator, case.rotor
    gen_name = _resolve(gen.component, drive_train, "generator.component") if gen else None
    rot_name = _resolve(rot.component, drive_train, "rotor.component") if rot else None
    names = {c.name for c in drive_train.components}
    for n, fld in ((gen_name, "generator.component"), (rot_name, "rotor.component")):
        if n is not None and n not in names:
            raise ValueError(f"{fld}: '{n}' is not a component of model '{drive_train.name}'")
    generator = generator_model(gen, gen_name, case_dir) if gen is not None else None
    cdt = build_damped(case_model(drive_train, case, generator), level=case.level)
    attach_bearing_laws(cdt, drive_train)
    hub_rotor = _hub_rotor(drive_train, case)
    if hub_rotor is not None:  # the polar inertia back on the spin (the mass and tilt inertia are in the hub loads)
        add_polar_armature(cdt, hub_rotor)
    flywheel = _add_flywheel(cdt, rot, rot_name) if rot is not None and rot.held else None
    if case.damping.beta is not None or case.damping.modal_ratio is not None:
        beta = case.damping.beta if case.damping.beta is not None else beta_for_ratio(case.damping.modal_ratio,
                                                                                      case.damping.at_hz)
        add_stiffness_proportional_damping(cdt, beta)
    check_dampers(cdt)
    if generator is not None:
        generator.attach(cdt)
    inputs = _inputs(cdt, case, drive_train, rot_name, case_dir) + _pin_errors(cdt, case)
    rotor_speed = (signal_function(rot.speed, case_dir, unit="rad/s", field="rotor.speed")
                   if rot is not None and rot.speed is not None else None)
    aero_ref = _aero_reference(rot, case_dir)
    qvel0 = _initial_velocity(cdt, case, drive_train, rot_name, rotor_speed or aero_ref)
    aero = _aero_rotor(cdt, rot, rot_name, case_dir, qvel0, inputs)
    if generator is not None:  # a generating torque that would motor the generator is refused
        generator.check_generating(cdt, qvel0, np.linspace(0.0, case.duration, 2001))
    _check_loads(cdt, case, Loads(cdt, inputs, generator, flywheel, qvel0, rotor_speed, case.duration))
    band = bandwidth_hz or case.bandwidth_hz
    excitation = _excitation(cdt, inputs, generator, flywheel, qvel0, rotor_speed, case.duration, band, drive_train)
    rest = rest_linearisation(cdt)  # the run's one linearisation at rest: the step choice's probes, the damping report
    step = choose_step(cdt, bandwidth_hz=band, qvel0=qvel0 if np.any(qvel0) else None, duration=case.duration,
                       output_interval=1.0 / case.output_rate_hz, time_step=time_step or case.time_step,
                       integrator=integrator or case.integrator, unchecked=unchecked,
                       rho_inf=case.rho_inf if rho_inf is None else rho_inf,
                       excitation=excitation, nonlinear=_nonlinear(cdt, drive_train, generator),
                       bounds=AccuracyBounds(**case.accuracy.model_dump()), rest=rest, converged=converged,
                       candidates=candidates, priced=priced)
    f, z = modal_damping_ratios(rest.symmetric())  # the rest linearisation the probes used: no second one
    operating_point(cdt)  # the run starts from the carrier-dependent coefficients of the reference pose, refreshed
    damping_report = [{"frequency_hz": float(a), "damping_ratio": (None if np.isnan(b) else float(b))}
                      for a, b in zip(f, z)]
    warnings = low_damping_warnings(f, z, band) + (aero.warnings(case.duration) if aero is not None else [])
    # the shadow windows' RK4 step follows the largest root |s|, which on an overdamped mode (stiffness-proportional
    # damping, zeta > 1 far above its reference frequency) is omega (zeta + sqrt(zeta^2 - 1)), not omega: on the
    # toothed Lin & Parker stage (5 % at 300 Hz) the 13 kHz mode's real root is 59.7 kHz, and RK4 at the undamped
    # rule's step blew up (h |s| = 4.7 > 2.78) in every shadow window
    zr = np.nan_to_num(z, nan=0.0)
    stiffest = float(np.nanmax(f * np.where(zr > 1, zr + np.sqrt(np.maximum(zr * zr - 1, 0.0)), 1.0))) if len(f) else 0.0
    return Prepared(cdt, case, step, inputs, generator, damping_report, flywheel, qvel0, rotor_speed, warnings,
                    stiffest)




# ------------------------------------------------------------------------------------------------
@dataclass
class RunResult:
    status: str  # completed, interrupted, unstable
    message: str
    time_reached: float
    out_dir: Path
    channels: list[str]
    wall_s: float
    cpu_s: float
    cpu_s_per_dof_per_sim_s: float
    step: StepChoice
    warnings: tuple[str, ...] = ()  # e.g. the in-band modes damped below LOW_DAMPING_RATIO (also in run.json)
    verification: Verification | None = None  # the shadow windows (``verify``; run.json "verification")


def run_case(drive_train: DriveTrain, case: LoadCase, *, case_dir: str | Path, out_dir: str | Path, csv: bool = False,
             time_step: float | None = None, bandwidth_hz: float | None = None, integrator: str | None = None,
             progress=None, stop_after_s: float | None = None, refresh_every: int = 10, unchecked: bool = False,
             sources: dict | None = None, rho_inf: float | None = None, verify: bool = True) -> RunResult:
    """Run a load case on a drive train in memory and write the outputs to ``out_dir``. ``case_dir``: where
    the case's table signals are read; ``progress(t, duration)`` is called at every output sample;
    ``stop_after_s`` simulates an interruption (tests of the partial-file guarantee); ``sources``: the
    provenance recorded in run.json (default: the objects' names and the sha256 of their JSON). ``time_step``,
    ``bandwidth_hz``, ``integrator``, ``rho_inf`` (the core's numerical damping of out-of-band modes, 1: none):
    options in place of the case's (None: the case's), validated like the case file (ModelError). ``verify``: the
    shadow windows of a completed run (``verify.py``; False: none, for speed studies; run.json says which); a window
    beyond the case's response bound raises ``verify.VerificationError`` (a ``RunError``) after the files are written
    with status 'unverified'."""
    # the tool's own choice of scheme and step (none given by the user): a failed shadow window redoes the run at a
    # smaller step of the same scheme, up to REDOS times; a step the user gave stands or falls as given
    chosen = time_step is None and integrator is None and case.time_step is None and case.integrator is None
    redone: list[dict] = []
    converged = None  # a redo's MuJoCo converged stepping: (its step, why) (``_converged_redo``)
    candidates = None  # a redo's escalation to several schemes, the cheapest that passes its probes taken
    user_rho_inf = rho_inf  # a spectral radius the user asked for stays with an escalated scheme
    # (not with rolling bearings: linear-local would run their tangent springs)
    gears = has_excitation(drive_train) and not drive_train.rolling_bearings()  # a failed run of another scheme moves to the gear scheme (below)
    # small dense matrices: one BLAS thread (cli.common); a run with rolling-bearing laws alone in the process
    with threadpool_limits(BLAS_THREADS, user_api="blas"), run_guard(bool(drive_train.rolling_bearings())):
        while True:
            try:
                return _run_case(drive_train, case, case_dir=case_dir, out_dir=out_dir, csv=csv, time_step=time_step,
                                 bandwidth_hz=bandwidth_hz, integrator=integrator, progress=progress,
                                 stop_after_s=stop_after_s, refresh_every=refresh_every, unchecked=unchecked,
                                 sources=sources, rho_inf=rho_inf, verify=verify, redone=redone, converged=converged,
                                 candidates=candidates, priced=bool(redone))
            except VerificationError as e:
                if not chosen or len(redone) >= REDOS:
                    raise
                choice = json.loads((Path(out_dir) / "run.json").read_text())["step_choice"]
                candidates = None
                w = e.window
                scheme = choice["scheme"]
                # a step's error falls as h^order (2: trapezoidal rule, midpoint, generalized-alpha; 4: the Gauss
                # followed map, ``Scheme.order``): a step that brings the
                # window to half the bound, at least halved, at most a tenth. The exact linear map has no step error,
                # and an error a smaller step did not halve is the equations' (a turning the linear map leaves out,
                # a nonlinearity): then the scheme's ``escalation``, at the step the chooser proves for it (not a
                # scheme that ``stalls`` False, linear-local: on the excited NREL grid fault its windows fell 0.0157 ->
                # 0.0118 -> 0.0072 at 3.3e-5, 1.7e-5, 1.4e-5 s, not as h^2 while the wave drives parametric
                # resonances: it steps on down)
                sch = schemes.get(scheme)
                stalled = (sch.stalls and bool(redone) and redone[-1]["scheme"] == scheme
                           and w.error > 0.5 * (redone[-1]["error"] or 0.0))
                stated = w.error + e.verification.accumulated  # the window's error and the drift it cannot see
                ratio = float(np.clip((0.5 * e.verification.bound / max(stated, 1e-300)) ** (1.0 / sch.order), 0.1,
                                      0.5))
                move = not sch.step_error or stalled
                nxt = sch.escalation if move else None
                if gears and not sch.excited_gears and not any(schemes.get(x["scheme"]).excited_gears for x in redone):
                    # gear excitation: the MuJoCo-stepped schemes' probes step the model without it (their response
                    # window has no MeshExcitation hook); the gear scheme's probes check the excited model
                    nxt = schemes.gear_scheme()
                if move and nxt is None:
                    raise
                converged = None if nxt else _converged_redo(choice, ratio)
                if converged is not None and _stepped_finer(converged[0], [*redone, {"scheme": scheme,
                                                                         "time_step_s": choice["time_step_s"]}]):
                    converged = None  # MuJoCo's RK4 at that step or finer has failed its window already
                smaller = (scheme, choice["rho_inf"], choice["time_step_s"] * ratio)  # if its own probe refuses it
                redone.append({"scheme": scheme, "rho_inf": choice["rho_inf"], "time_step_s": choice["time_step_s"],
                               "window_start_s": w.start_s, "why": w.why, "error": w.error,
                               "worst_channel": w.worst_channel,
                               "next": f"{_named(nxt)} at its chosen step" if nxt else converged[1] if converged
                               else f"{scheme} at {ratio:.3g} x the step"})
                if nxt:
                    (integrator, candidates), rho_inf, time_step = _escalated(nxt), user_rho_inf, None
                elif converged:
                    integrator, rho_inf, time_step = None, user_rho_inf, None
                else:
                    integrator, rho_inf, time_step = scheme, choice["rho_inf"], choice["time_step_s"] * ratio
            except RunError as e:
                if converged is not None:  # the converged stepping refused by its probe, or failed: the smaller step
                    (integrator, rho_inf, time_step), converged = smaller, None
                    what = "refused" if isinstance(e, ConvergedRefused) else "failed"
                    redone[-1]["next"] += f"; {what} ({e}): {integrator} at {time_step:.4g} s"
                    continue
                # a redo's escalated scheme whose probes pass no step (the followed map's accumulated phase at a
                # lightly damped mode): that scheme's ``escalation``, as when its window had failed
                tried = integrator or (candidates[0] if candidates else None)  # the followed maps escalate alike
                nxt = schemes.get(tried).escalation if tried in schemes.REGISTRY else None
                if isinstance(e, VerificationError) or not redone or time_step is not None or nxt is None \
                        or len(redone) >= REDOS:
                    raise
                redone.append({"scheme": candidates[0] if candidates else integrator, "rho_inf": rho_inf,
                               **({"candidates": list(candidates)} if candidates else {}),
                               "time_step_s": None, "window_start_s": None, "why": "no step passed the probes",
                               "error": None, "worst_channel": "", "failed": str(e),
                               "next": f"{_named(nxt)} at its chosen step"})
                (integrator, candidates), rho_inf = _escalated(nxt), user_rho_inf


def _escalated(nxt: str | tuple[str, ...]) -> tuple[str | None, tuple[str, ...] | None]:
    """(integrator, candidates) of a redo's escalation (``Scheme.escalation``): one scheme by name, or several, of
    which the step choice takes the cheapest that passes its probes."""
    return (nxt, None) if isinstance(nxt, str) else (None, tuple(nxt))


def _named(nxt: str | tuple[str, ...]) -> str:
    return nxt if isinstance(nxt, str) else "the cheaper of " + " and ".join(nxt)


REDOS = 3  # redos of a chosen run whose shadow window failed (``run_case``) before its VerificationError stands


def _stepped_finer(h: float, attempts: list[dict]) -> bool:
    """Whether one of ``attempts`` (``run_case``'s failed ones) was MuJoCo's RK4 at ``h`` or finer: a redo priced
    against the converged stepping (``_converged_redo``) is not sent back to a step whose window has failed (a
    converged run at 2/omega_max that failed, then RK4 at a smaller step, priced: its converged stepping is the first
    attempt again)."""
    ref = schemes.reference().name
    return any(x.get("scheme") == ref and x.get("time_step_s") and x["time_step_s"] <= h * (1 + 1e-9) for x in attempts)


def _converged_redo(choice: dict, ratio: float) -> tuple[float, str] | None:
    """The redo of a chosen run (``choice``: its run.json ``step_choice``) whose window failed, when the same scheme at
    ``ratio`` times its step is predicted dearer than MuJoCo's converged stepping with its own windows (the whole
    process, ``stepping.WholeProcess``, ``stepping.redo_cost``): (that stepping's step, why); else None."""
    wp = choice.get("whole_process") or {}
    cost = redo_cost(wp, ratio) if not choice.get("reference_run") else None
    if cost is None or not cost > wp.get("mujoco_converged", float("inf")):
        return None
    return wp["mujoco_converged_s"], (
        f"MuJoCo's converged stepping at {wp['mujoco_converged_s']:.4g} s: predicted {wp['mujoco_converged']:.3g} "
        f"implicitfast steps with its own windows against {cost:.3g} for {choice['scheme']} at {ratio:.3g} x the step "
        "and its windows")


def _run_case(drive_train, case, *, case_dir, out_dir, csv, time_step, bandwidth_hz, integrator, progress,
              stop_after_s, refresh_every, unchecked, sources, rho_inf, verify, redone=(), converged=None,
              candidates=None, priced=False) -> RunResult:
    out_dir = Path(out_dir)
    sources = sources if sources is not None else memory_sources(drive_train, case)
    case = case.with_options(time_step=time_step, bandwidth_hz=bandwidth_hz, integrator=integrator, rho_inf=rho_inf)
    prep0 = time.process_time()
    p = prepare(drive_train, case, Path(case_dir), unchecked=unchecked, converged=converged, candidates=candidates,
                priced=priced)
    prep_cpu = time.process_time() - prep0
    cdt, m = p.cdt, p.cdt.model
    set_method(m, p.step.dt, p.step.scheme)
    loop = TimeLoop(p, refresh_every, drive_train)
    loop.start()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    status, message, k_done = loop.integrate(progress, stop_after_s)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    if p.step.reference_run and status == "unstable" and message.startswith("NaN/Inf"):
        # the run is the reference the response probe would have stepped first: the same named error as there
        t_bad = loop.times[min(k_done + 1, loop.n_out)]
        raise RunError(f"the case's loads drive the model to a non-finite state within [0, {t_bad:.6g}] s even with "
                       f"RK4 at {p.step.dt:.3g} s (MuJoCo's converged stepping, which this run is): check the load "
                       "magnitudes and the model's supports (a free body under a load accelerates without bound); "
                       f"{message}")
    if cdt.has_rotating_coefficients():  # the coefficients of the last state kept (a blow-up may have left NaN)
        cdt.refresh(SimpleNamespace(qpos=loop.Q[k_done]))
    n_keep = k_done + 1
    times, Y = loop.times[:n_keep], loop.Y[:n_keep]
    sim_time = loop.times[k_done]
    cpu_per = cpu / (m.nv * sim_time) if sim_time > 0 else float("nan")
    record = run_record(status=status, message=message, time_reached_s=sim_time, sources=sources, step=p.step,
                        case=case, n_dof=m.nv, wall_s=wall, cpu_s=cpu, cpu_s_per_dof_per_sim_s=cpu_per,
                        damping_ratios=p.damping_report, flywheel=p.flywheel)
    record["step_choice"] = p.step.record()
    record["disabled_pipeline_flags"] = int(loop.flags)
    record["warnings"] = list(p.warnings or [])
    record["preparation_cpu_s"] = prep_cpu
    record["bearing_model"] = bearing_model(cdt)
    v = _verify(p, loop, status, k_done, cpu, verify)
    record["verification"] = v.record()
    folded = v.folding()  # the output files fold what the windows judged resolved: said, not enforced
    if folded:
        record["warnings"].append(folded)
    if redone:  # the attempts before this one whose shadow windows failed (``run_case``)
        record["verification"]["redone"] = list(redone)
    probe = p.step.measured.get("response_error")
    # the stated error: the largest shadow window's (the probe's beside it); unverified: the probe's, said so
    stated = v.error if v.windows else probe
    record["response_error"] = {"stated": stated, "verified": bool(v.windows),
                                "probe": probe, "bound": v.bound, "enforced": v.enforced,
                                "output_samples": v.output_error}
    failed = v.failed
    if failed is not None:
        status, message = ("unverified", f"shadow window at {failed.start_s:.6g} s: error {failed.error:.3g}"
                           + (f" + {v.accumulated:.3g} accumulated" if v.accumulated else "") + f" > {v.bound:g}")
        record["status"], record["message"] = status, message
    write_run_files(out_dir, times=times, channels=loop.rec.names, values=Y, qpos=loop.Q[:n_keep],
                    dof_labels=cdt.dof_labels, summary=_summary(cdt, loop.rec, times, Y, loop.force, status, loop.Q[:n_keep]),
                    record=record, csv=csv)
    check(v)
    return RunResult(status, message, float(sim_time), out_dir, loop.rec.names, wall, cpu, cpu_per, p.step,
                     tuple(record["warnings"]), v)


def _verify(p: Prepared, loop: TimeLoop, status: str, k_done: int, cpu: float, verify: bool) -> Verification:
    """The shadow windows of a completed run (``verify.ShadowVerifier``), or why there are none."""
    bound = p.case.accuracy.response_error
    if not verify:
        return Verification(False, bound, note="turned off (verify=False, --no-verify): the stated error is the probe's")
    if status != "completed":
        return Verification(False, bound, note=f"the run did not complete ({status})")
    drift = float(p.step.measured.get("phase_error_over_memory", 0.0))  # what the windows cannot see
    memory = float(p.step.measured.get("phase_memory_s", 0.0)) or p.case.duration  # a gear run's window length
    memory = change_memory(p.step.scheme, long_window(loop.ex), memory)  # and the largest load change's, after it
    # MuJoCo's converged stepping itself (the windows' reference): its windows measure its own step error against RK4
    # at half its step (``verify.check_step``), the stated error's part beside its accumulated phase
    own = p.step.reference_run
    v = ShadowVerifier(loop, k_done, stiffest_hz=p.stiffest_hz, bound=bound, memory_s=memory,
                       self_check=own).verify(cpu, drift)
    if own:
        v.by_construction = (f"the run is MuJoCo's converged stepping itself (rk4 at {p.step.dt:.4g} s, the shadow "
                             f"windows' reference); chosen because {p.step.whole_process.get('why', '')}")
    elif p.step.whole_process.get("compared", True):  # a redo kept as named was not chosen over it (``priced``)
        v.choice = p.step.whole_process.get("why", "")
    return v


def run(model_path: str | Path, case_path: str | Path, out_dir: str | Path, *, csv: bool = False,
        time_step: float | None = None, bandwidth_hz: float | None = None, integrator: str | None = None,
        progress=None, stop_after_s: float | None = None, refresh_every: int = 10,
        unchecked: bool = False, level: str | None = None, rho_inf: float | None = None,
        verify: bool = True) -> RunResult:
    """Run a load case from its files and write the outputs (``run_case`` on the loaded model and case; run.json
    records the files and their sha256). ``level`` overrides the case's modelling level."""
    model_path, case_path = Path(model_path), Path(case_path)
    drive_train = load_model(model_path)
    case, case_dir = load_case(case_path)
    if level is not None:
        case = case.with_options(level=level)
    return run_case(drive_train, case, case_dir=case_dir, out_dir=out_dir, csv=csv, time_step=time_step,
                    bandwidth_hz=bandwidth_hz, integrator=integrator, progress=progress, stop_after_s=stop_after_s,
                    refresh_every=refresh_every, unchecked=unchecked, sources=file_sources(model_path, case_path),
                    rho_inf=rho_inf, verify=verify)


def _summary(cdt, rec, times, Y, force, status, Q=None) -> dict:
    """Per channel min, max, mean, RMS, time of max |x|; loads also their dynamic amplification: the
    peak over the quasi-static value of the same channel under the loads of that instant (``force(k)``: the
    external generalised force at sample k). With carrier-dependent coefficients the quasi-static value is
    that of the pose at the peak: the model refreshed to ``Q[k]`` (positions (n, nq)), its stiffness, mass
    and the channel's static map taken there, then the final state's coefficients restored."""
    out = {"status": status, "channels": {}}
    if len(times) == 0:
        return out
    rotating = Q is not None and cdt.has_rotating_coefficients()
    qs_cache: dict[int, tuple[np.ndarray, dict] | None] = {}
    st = _channel_statistics(Y)
    # with turning coefficients: the elements whose static channels peak at each sample (their static maps are taken
    # in that pose; the whole catalogue per pose was a third of a NREL run's summary)
    peaking: dict[int, set[str]] = {}
    rigid: list = []  # the rigid-body basis of the first peak's pose, tried at the others (``quasi_static_state``)
    # the rolling bearings' channels are their laws' loads: the quasi-static reference of the compiled tangent is not
    # theirs (no dynamic amplification for them)
    laws = cdt.nonlinear_bearings.laws if cdt.nonlinear_bearings is not None else {}
    rolling = {i for i, n in enumerate(rec.names) if n.startswith("bearing/") and n.split("/")[1] in laws}
    for i in rec.static_S:
        if i not in rolling:
            peaking.setdefault(int(st["argmax_abs"][i]), set()).add(rec.names[i].split("/")[1])

    def quasi_static(k: int):
        if k not in qs_cache:
            if not rotating:
                qs_cache[k] = (quasi_static_state(cdt, force(k)), rec.static_S)
            elif not np.all(np.isfinite(Q[k])):
                qs_cache[k] = None
            else:
                cdt.refresh(SimpleNamespace(qpos=Q[k]))
                try:  # a state of a blown-up run may have no usable mass matrix: no reference then
                    M = mass_matrix(cdt, Q[k])
                    # the static maps in this pose, by channel name, of the elements peaking here (the run's recorder
                    # may hold channels the catalogue has not, e.g. a backlash mesh's contact state)
                    by_name = {n: ch.static for n, ch in catalogue(cdt, recorded_only=True,
                                                                   elements=peaking.get(k, set())).items()
                               if ch.static is not None}
                    static = {i: by_name[n] for i, n in enumerate(rec.names) if n in by_name}
                    qs_cache[k] = (quasi_static_state(cdt, force(k), M=M, rigid=rigid), static)
                except (ValueError, np.linalg.LinAlgError):
                    qs_cache[k] = None
        return qs_cache[k]

    for i, name in enumerate(rec.names):
        k = int(st["argmax_abs"][i])
        y_k = float(Y[k, i])
        entry = {"min": float(st["min"][i]), "max": float(st["max"][i]), "mean": float(st["mean"][i]),
                 "rms": float(st["rms"][i]), "time_of_max_abs_s": float(times[k]), "max_abs": abs(y_k)}
        if i in rec.static_S and i not in rolling and (qs := quasi_static(k)) is not None and i in qs[1]:
            ref = float(qs[1][i] @ qs[0])
            entry["static_at_time_of_max"] = ref
            entry["dynamic_amplification"] = abs(y_k) / abs(ref) if abs(ref) > 1e-12 * max(abs(y_k), 1e-300) else None
        out["channels"][name] = entry
    if rotating:  # the coefficients of the last state kept, as before the summary
        cdt.refresh(SimpleNamespace(qpos=Q[len(times) - 1]))
    _contact_summary(out, rec.names, times, Y)
    sharing = run_sharing(cdt, rec.names, times, Y)
    if sharing:  # K_gamma per planetary stage over the run (its time distribution: `analysis.sharing`)
        out["load_sharing_factor"] = sharing
    return out


def _channel_statistics(Y: np.ndarray, rows: int = 32768) -> dict[str, np.ndarray]:
    """Per column of the samples ``Y`` (n, channels), NaN ignored: min, max, mean, rms, and the row of the
    largest |x| (the first one; 0 for a column without a finite value), read ``rows`` rows at a time (``Y`` may
    be a memory-mapped buffer of a long run)."""
    nc = Y.shape[1]
    lo, hi = np.full(nc, np.inf), np.full(nc, -np.inf)
    total, squares, count = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    best, arg = np.full(nc, -np.inf), np.zeros(nc, int)
    for a in range(0, len(Y), rows):
        y = np.asarray(Y[a:a + rows])
        finite = np.isfinite(y)
        if finite.all():  # the usual block: the same sums without the masked copies
            z, mag = y, np.abs(y)
            lo, hi = np.minimum(lo, y.min(axis=0)), np.maximum(hi, y.max(axis=0))
            count += len(y)
        else:
            z = np.where(finite, y, 0.0)
            lo = np.minimum(lo, np.where(finite, y, np.inf).min(axis=0))
            hi = np.maximum(hi, np.where(finite, y, -np.inf).max(axis=0))
            count += finite.sum(axis=0)
            mag = np.where(finite, np.abs(y), -np.inf)
        total += z.sum(axis=0)
        squares += (z * z).sum(axis=0)
        j = mag.argmax(axis=0)
        m = mag[j, np.arange(nc)]
        better = m > best
        best, arg = np.where(better, m, best), np.where(better, a + j, arg)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean, rms = total / count, np.sqrt(squares / count)
    none = count == 0
    lo[none] = hi[none] = np.nan
    return {"min": lo, "max": hi, "mean": np.where(none, np.nan, mean), "rms": np.where(none, np.nan, rms),
            "argmax_abs": arg}


MAX_CONTACT_EVENTS = 1000  # events listed in summary.json (all are counted)


def _contact_summary(out: dict, names: list[str], times, Y) -> None:
    """``contact_events``: every change of a backlash mesh's contact state (``mesh/<mesh>/contact``: +1 drive
    flank, 0 separated, -1 back flank) as {time_s, mesh, from, to}, the first MAX_CONTACT_EVENTS of them;
    ``contact_event_counts``: per mesh, the changes and the contact losses (a change from +1 or -1 to 0)."""
    cols = [i for i, n in enumerate(names) if n.startswith("mesh/") and n.endswith("/contact")]
    if not cols:
        return
    meshes = [names[i].split("/")[1] for i in cols]
    S = np.nan_to_num(Y[:, cols]).astype(int)
    events = contact_events(times, S, meshes)
    out["contact_events"] = [{"time_s": t, "mesh": m, "from": a, "to": b} for t, m, a, b in events[:MAX_CONTACT_EVENTS]]
    counts = {m: {"changes": 0, "losses": 0} for m in meshes}
    for _, m, a, b in events:
        counts[m]["changes"] += 1
        counts[m]["losses"] += int(a != 0 and b == 0)
    out["contact_event_counts"] = counts


__all__ = ["RunError", "RunResult", "VerificationError", "StepChoice", "case_model", "choose_step", "prepare", "run", "run_case"]
