"""The linear scheme (mjdrive.transient.linear_map): the exact discrete map of the linearised equations.

Claims checked against analytic numbers: an undamped mode turns by exactly omega h per step and keeps its
amplitude at any step (omega h = 2.5, far beyond the core's accuracy bound, and 50, far beyond any explicit
scheme's stability); under a load linear in time (held first-order: exact) the free-free torsional pair follows
the closed-form solution (rigid acceleration plus the elastic mode's ramp response) at steps of a third of its
period, rigid-body (Jordan) block included; where the model is not linear (backlash) the scheme is not chosen (where the
response depends on the carrier angle, the map follows the angles: tests/test_angle_follow.py).
"""

import numpy as np
import pytest
import yaml
from conftest import MODELS, model_path

import mjdrive as md
from mjdrive.analysis.linear import linearise
from mjdrive.transient import run
from mjdrive.transient.linear_map import LinearEquations, LinearMap
from mjdrive.transient.schemes import Failure, get
from mjdrive.transient.stepping import RunError

F_KAHRAMAN = 2955.433098  # Hz, the torsional mesh mode of the Kahraman pair (tests/test_kahraman.py)


@pytest.fixture(scope="module")
def pair():
    cdt = md.build(md.load_model(model_path("kahraman_helical_pair")), level="torsional")
    return cdt, LinearEquations(cdt, np.zeros(cdt.nv), np.zeros(cdt.nv))


@pytest.mark.parametrize("wh", [0.3, 2.5, 50.0])
def test_an_undamped_mode_keeps_frequency_and_amplitude_at_any_step(pair, wh):
    cdt, lm = pair
    assert lm.r == 2 and len(lm.s) == 1  # the rigid rotation (a Jordan block) apart, one oscillating pair (one root kept)
    f, z = lm.frequencies()
    assert f[0] == pytest.approx(F_KAHRAMAN, rel=1e-9)
    w = 2 * np.pi * F_KAHRAMAN
    h = wh / w
    lin = linearise(cdt)
    vals, vecs = np.linalg.eig(np.linalg.solve(lin.M, lin.K))
    q0 = 1e-6 * vecs[:, int(np.argmax(vals.real))].real  # the elastic mode's shape (M-orthogonal to the rigid turn)
    n = 400
    W = LinearMap(lm, h).run(lm.to_w(q0, np.zeros(2)), np.zeros((n + 1, 2)), np.arange(n + 1))
    Q, V = lm.physical(W, h * np.arange(n + 1))
    E = 0.5 * np.einsum("ni,ij,nj->n", V, lin.M, V) + 0.5 * np.einsum("ni,ij,nj->n", Q, lin.K, Q)
    assert np.abs(E / E[0] - 1).max() < 1e-9  # amplitude kept to roundoff at any step
    x = Q @ (lin.K @ q0)  # the elastic coordinate: cos(omega t) exactly
    assert np.abs(x / x[0] - np.cos(wh * np.arange(n + 1))).max() < 1e-8


def test_a_ramp_load_is_followed_exactly_with_the_rigid_body_block(pair):
    """Torque T(t) = c t on the pinion of the free pair: the rigid rotation accelerates as c t / J_total
    (angle c t^3 / (6 J_total)), the elastic mode answers (b c / omega^2) (t - sin(omega t) / omega)."""
    cdt, lm = pair
    lin = linearise(cdt)
    M, K = lin.M, lin.K
    vals, vecs = np.linalg.eig(np.linalg.solve(M, K))
    order = np.argsort(vals.real)
    P = vecs[:, order].real
    P = P / np.sqrt(np.einsum("ij,ik,kj->j", P, M, P))  # mass-normalised: rigid, elastic
    w = np.sqrt(vals.real[order][1])
    c = 5.0e3  # N m / s
    h = (2 * np.pi / w) / 3  # three steps per period
    n = 60
    t = h * np.arange(n + 1)
    F = np.zeros((n + 1, 2))
    F[:, 0] = c * t
    W = LinearMap(lm, h).run(lm.to_w(np.zeros(2), np.zeros(2)), F, np.arange(n + 1))
    Q, _ = lm.physical(W, t)
    b = P[0]  # the modal participation of a unit pinion torque
    eta_rigid = b[0] * c * t**3 / 6
    eta_el = b[1] * c / w**2 * (t - np.sin(w * t) / w)
    exact = np.outer(eta_rigid, P[:, 0]) + np.outer(eta_el, P[:, 1])
    strain = (Q - exact) @ K  # the elastic part (the rigid angle grows as t^3: compared apart)
    assert np.abs(strain).max() < 1e-8 * np.abs(exact @ K).max()
    assert np.abs(Q[:, 0] - exact[:, 0]).max() < 1e-9 * np.abs(exact[:, 0]).max()


def test_lin_parker_grid_fault_chooses_the_linear_map_within_the_response_bound(tmp_path):
    r = run(model_path("lin_parker_1999_n4"), MODELS / "cases" / "seed_grid_fault.yaml", tmp_path / "out",
            level="rigid")
    assert r.status == "completed" and r.step.integrator == "linear"
    assert r.step.dt == pytest.approx(1 / 2000.0)  # the output interval: the step follows from the loads
    m = r.step.measured
    assert m["response_error"] < 0.01 and m["max_frequency_error"] == 0.0
    assert m["angle_reached_rad"] < 1e-6  # the rotor held by its flywheel: nothing turns, no angle probe needed


def test_a_spinning_symmetric_stage_is_angle_independent():
    """Lin & Parker's stage at 60 rpm of the carrier for 10 s: equal, equally spaced planets under torques only,
    so the response does not depend on the carrier angle (the angle probe measures it over ten revolutions)."""
    from mjdrive.description.case import load_case
    from mjdrive.transient.run import prepare

    case, cdir = load_case(MODELS / "cases" / "carrier_spin_60rpm.yaml")
    p = prepare(md.load_model(model_path("lin_parker_1999_n4")), case.with_options(level="rigid"), cdir)
    m = p.step.measured
    assert p.step.integrator == "linear"
    assert m["angle_reached_rad"] / (2 * np.pi) == pytest.approx(10.0, rel=1e-3)  # ten carrier revolutions
    assert m["angle_spread"] < 1e-3 and m["response_error"] < 0.01  # every force above 1e-4 of the largest compared


def _write(tmp_path, name, data):
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_backlash_is_not_linear(tmp_path):
    case = MODELS / "cases" / "seed_grid_fault.yaml"
    excited = model_path("nrel_5mw_drivetrain_excited")
    dt = md.load_model(excited)
    from mjdrive.description.case import load_case
    from mjdrive.transient.run import _nonlinear

    cdt = md.build(dt)
    assert "excited meshes" in _nonlinear(cdt, dt, None)
    c, cdir = load_case(case)
    with pytest.raises(RunError, match="integrator linear: the model has excited meshes"):
        md.transient.run_case(dt, c.with_options(integrator="linear"), case_dir=cdir, out_dir=tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_the_case_accuracy_is_what_the_step_choice_proves(tmp_path):
    """``accuracy.response_error`` of the case is the bound the response probe enforces and run.json records: at
    0.002 (below the 0.0035 the linear map measures on this case at the output interval, 0.0021 at half of it) the
    linear map is refused and the scheme chosen keeps the bound."""
    case = yaml.safe_load((MODELS / "cases" / "seed_grid_fault.yaml").read_text())
    case.update(level="rigid", accuracy={"response_error": 0.002})
    r = run(model_path("lin_parker_1999_n4"), _write(tmp_path, "case", case), tmp_path / "out")
    assert r.status == "completed" and r.step.bounds["response_error"] == 0.002
    # the scheme that passed the probes; or, where it was predicted dearer as a whole process than MuJoCo's converged
    # stepping (``stepping.WholeProcess``), that stepping, whose stated error (its phase drift) keeps the bound too
    passed = r.step.whole_process["searched"]["measured"] if r.step.reference_run else r.step.measured
    assert passed["response_error"] <= 0.002
    assert r.verification.error is None or r.verification.error <= 0.002
    assert not r.step.reference_run or r.step.measured["a_priori_error"] <= 0.002
    assert r.step.tried and r.step.tried[0]["scheme"] == "linear" and r.step.tried[0]["time_step_s"] == 0.0005


def _prover(model, case_path):
    from mjdrive.description.case import load_case
    from mjdrive.transient.run import _excitation, prepare
    from mjdrive.transient.stepping import AccuracyBounds, Prover

    c, cdir = load_case(case_path)
    p = prepare(md.load_model(model_path(model)), c, cdir, integrator="rk4", unchecked=True, time_step=1e-5)
    ex = _excitation(p.cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, c.duration, c.bandwidth_hz)
    pr = Prover(p.cdt, bandwidth_hz=c.bandwidth_hz, bounds=AccuracyBounds(), duration=c.duration, excitation=ex,
                 qvel0=p.qvel0 if np.any(p.qvel0) else None)
    return pr, 1 / c.output_rate_hz


def test_the_speed_probe_refuses_a_spin_up_and_passes_a_steady_spin(tmp_path):
    """The map keeps the start's centrifugal and gyroscopic forces, linearised in the speed: a carrier spun up
    from rest to 200 rad/s in 0.5 s leaves out the planets' centrifugal forces at the end speed (their static
    effect dwarfs the forces' swing), a steady 60 rpm spin leaves out nothing."""
    case = {"name": "spinup", "duration": 0.5, "output_rate_hz": 2000, "bandwidth_hz": 500, "level": "rigid",
            "initial": {"component": "@input"},
            "rotor": {"component": "@input", "speed": {"ramp": {"slope": 400.0, "start": 0.0, "end": 0.5}}},
            "generator": {"model": "torque", "component": "@output", "torque_signal": {"constant": -10.0}},
            "damping": {"modal_ratio": 0.02, "at_hz": 1500}}
    pr, h = _prover("lin_parker_1999_n4", _write(tmp_path, "spinup", case))
    r = pr.linear.speed(get("linear"), h, 1)
    assert r.failure is Failure.NOT_LINEAR and "the speed changes" in r.message
    assert r.measured["speed_residual_effect"] > 1.0
    pr, h = _prover("lin_parker_1999_n4", MODELS / "cases" / "carrier_spin_60rpm.yaml")
    r = pr.linear.speed(get("linear"), h, 1)
    assert r.failure is None and r.measured["speed_residual_effect"] < 1e-9
