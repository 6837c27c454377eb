"""Transient runs against analytic and linear-theory numbers (the transient issue's acceptance)."""

import json

import mujoco
import numpy as np
import pyarrow.parquet as pq
import pytest
import scipy.linalg
import scipy.signal
import yaml

import mjdrive as md
from mjdrive.description.case import load_case, signal_function
from mjdrive.analysis.damping import add_stiffness_proportional_damping
from mjdrive.transient import load_run, probe_step, run
from mjdrive.transient.probes import element_error
from conftest import MODELS, model_path

CASES = MODELS / "cases"


def write_case(tmp_path, **fields):
    p = tmp_path / f"{fields['name']}.yaml"
    p.write_text(yaml.safe_dump(fields))
    return p


def test_shipped_cases_load():
    for name in ("seed_startup", "seed_grid_fault", "carrier_spin_60rpm"):
        case, _ = load_case(CASES / f"{name}.yaml")
        assert case.name == name


def test_grid_fault_signal_is_the_seeds():
    case, d = load_case(CASES / "seed_grid_fault.yaml")
    f = signal_function(case.generator.torque_signal, d)
    t = np.linspace(0, 1, 200001)
    fault = f(t) - (-1000.0 * t)
    on = np.abs(fault) > 1e-9
    assert t[on].min() == pytest.approx(0.5, abs=1e-4) and t[on].max() == pytest.approx(0.6, abs=1e-4)  # 2 periods of 20 Hz
    assert np.abs(fault).max() == pytest.approx(9100.0, rel=1e-4)
    assert f(np.array([1.0]))[0] == pytest.approx(-1000.0)  # the 1 kN m/s ramp reaches 1 kN m at 1 s


@pytest.mark.parametrize("model,level,analytic", [
    ("lin_parker_1999_n4", "rigid", {"s1_sun_planet": 24.07 / (4 * 0.0387)}),
    ("seed_two_stage_gearbox", None, {"s1_sun_planet": 24.07 / (4 * 0.0387),
                                      "hs_mesh": 24.07 / (0.05 * np.cos(np.radians(20)))}),
])
def test_large_rotation_mesh_forces_stay_static(tmp_path, model, level, analytic):
    case = CASES / "carrier_spin_60rpm.yaml"
    if level:
        data = yaml.safe_load(case.read_text())
        data["level"] = level
        case = write_case(tmp_path, **data)
    r = run(model_path(model), case, tmp_path / "out")
    assert r.status == "completed" and r.time_reached == pytest.approx(10.0)
    t, ch = load_run(tmp_path / "out")
    angle = ch["body/carrier/angle_rad"]
    assert angle[-1] / (2 * np.pi) == pytest.approx(10.0, rel=1e-3)  # ten revolutions
    for prefix, value in analytic.items():
        forces = np.array([ch[k] for k in ch if k.startswith(f"mesh/{prefix}") and k.endswith("force_N")])
        assert len(forces) >= 1
        assert np.max(np.abs(np.abs(forces) / value - 1)) < 1e-3  # within 0.1 % of the static value
        if len(forces) > 1:  # equal load sharing within 0.1 %
            assert np.max(np.abs(forces - forces.mean(axis=0))) < 1e-3 * value


def _ramp_response(w: float, z: float, t: np.ndarray) -> np.ndarray:
    """eta(t) of eta'' + 2 z w eta' + w^2 eta = t for t >= 0 (0 before), from rest, z < 1."""
    t = np.maximum(t, 0.0)
    wd = w * np.sqrt(1.0 - z * z)
    decay = np.exp(-z * w * t)
    return (t / w ** 2 - 2 * z / w ** 3
            + decay * (2 * z / w ** 3 * np.cos(wd * t) + (2 * z * z - 1) / (w * w * wd) * np.sin(wd * t)))


def test_the_ramp_response_is_scipys_lsim():
    """The closed form of the step-response test against scipy.signal.lsim (linear interpolation of the load between
    samples: exact for a ramp) on a light and a heavier damping, and at rest at t = 0 with zero rate."""
    t = np.linspace(0.0, 0.01, 4001)
    for f_hz, z in ((700.0, 0.01), (5000.0, 0.3)):
        w = 2 * np.pi * f_hz
        _, ref, _ = scipy.signal.lsim(([1.0], [1.0, 2 * z * w, w * w]), t, t)
        assert np.abs(_ramp_response(w, z, t) - ref).max() < 1e-9 * np.abs(ref).max()
    assert _ramp_response(w, z, np.array([-1.0, 0.0])).tolist() == pytest.approx([0.0, 0.0], abs=1e-18)


def test_step_response_matches_modal_superposition(tmp_path):
    """A torque step on lin_parker_1999_n4 (on the sun, reacted at the carrier so that nothing spins up;
    ramped over 2 ms) with light damping: the sun-planet mesh force from MuJoCo equals the
    modal-superposition solution of the linearised model (scipy) over 50 ms within 1e-3 by the element-scaled
    in-band error (3 kHz band; measured 2.7e-4) and 1 % RMS (measured 3.4e-5)."""
    T0, ramp = 10.0, 2e-3
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")))
    ratio = float(md.analysis.steady.rigid_rotation(c, "carrier")[c.components["sun"].dofs["spin"]])  # sun turns per carrier turn
    step = lambda amp: {"ramp": {"slope": amp / ramp, "start": 0.0, "end": ramp}}  # noqa: E731
    case = write_case(tmp_path, name="torque_step", duration=0.05, output_rate_hz=20000, bandwidth_hz=3000,
                      integrator="rk4",  # phase-accurate: the comparison is of the model, not of Euler's phase error
                      inputs=[{"component": "sun", "torque": step(T0)},
                              {"component": "carrier", "torque": step(-T0 * ratio)}],
                      damping={"modal_ratio": 0.02, "at_hz": 1500.0})
    r = run(model_path("lin_parker_1999_n4"), case, tmp_path / "out")
    assert r.status == "completed"
    t, ch = load_run(tmp_path / "out")
    y = ch["mesh/s1_sun_planet1/force_N"]
    # the same system, linear: M q'' + beta K q' + K q = b T(t), solved mode by mode
    beta = 2 * 0.02 / (2 * np.pi * 1500.0)
    add_stiffness_proportional_damping(c, beta)
    lin = md.linearise(c)
    w2, phi = scipy.linalg.eigh(lin.K, lin.M)
    b = np.zeros(c.nv)
    b[c.components["sun"].dofs["spin"]] = 1.0
    b[c.components["carrier"].dofs["spin"]] = -ratio
    k = c.elements["s1_sun_planet1"].tendons[0]
    s = c.model.tendon_stiffness[k] * c.tendon_coefficients()[k]
    tt = np.linspace(0, 0.05, 200001)
    y_ref = np.zeros_like(tt)
    for i in range(len(w2)):
        if w2[i] <= 1e-6 * w2.max():
            assert abs(phi[:, i] @ b) < 1e-9  # the balanced pair does not drive the rigid-body rotation
            continue
        w = np.sqrt(w2[i])
        z = beta * w / 2
        assert z < 1.0  # every elastic mode underdamped (stiffness-proportional 2 % at 1500 Hz)
        # the mode's response to the ramp-and-hold load, exact: the unit-ramp response less itself delayed by the ramp
        # (what scipy.signal.lsim gives to 1e-12 with its linear interpolation of the load, in a Python loop per
        # sample: 20 modes x 200 001 samples, most of this test's time)
        eta = phi[:, i] @ b * T0 / ramp * (_ramp_response(w, z, tt) - _ramp_response(w, z, tt - ramp))
        y_ref += (s @ phi[:, i]) * (eta + beta * np.gradient(eta, tt))  # spring plus its damper beta k
    y_ref_s = np.interp(t, tt, y_ref)
    assert abs(y_ref_s[-1]) == pytest.approx(T0 / (4 * 0.0387), rel=1e-3)  # static: T / (N r_b,sun)
    err = np.sqrt(np.mean((y - y_ref_s) ** 2)) / np.sqrt(np.mean(y_ref_s**2))
    # and by the contract's metric: max |y - y_ref| in band over the mesh force's swing (no RMS, no floor)
    element, _ = element_error(t, y[:, None], t, y_ref_s[:, None], ["mesh/s1_sun_planet1/force_N"], 3000.0)
    print(f"RMS {err:.3g}, element-scaled in-band {element:.3g}")
    assert err < 0.01 and element < 1e-3, (err, element)


def test_undamped_free_vibration_energy_drift(tmp_path):
    """Release from a static deflection, no damping: total energy changes by < 1e-4 over 1 s."""
    case = write_case(tmp_path, name="release", duration=1.0, output_rate_hz=1000,
                      inputs=[{"component": "ring", "torque": {"sum": [{"constant": 50.0},
                                                                       {"ramp": {"slope": -50.0 / 1e-9, "start": 0.0, "end": 1e-9}}]}}])
    # one of MuJoCo's integrators, re-run below (the linear map keeps the energy exactly: tests/test_linear_map.py)
    r = run(model_path("lin_parker_1999_n4"), case, tmp_path / "out", integrator="implicitfast")
    assert r.status == "completed"
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")))
    m = c.model
    d = mujoco.MjData(m)
    q = pq.read_table(tmp_path / "out" / "states.parquet")
    Q = np.column_stack([q.column(lab).to_numpy() for lab in c.dof_labels])
    times = q.column("time_s").to_numpy()
    t, ch = load_run(tmp_path / "out")
    # energy from the recorded states: strain from the springs, kinetic from finite differences is too coarse,
    # so rerun the same dynamics and measure it directly
    K, _ = md.analysis.linear.analytic_matrices(c)
    E_pot = np.einsum("ni,ij,nj->n", Q, K, Q) / 2
    assert E_pot[0] > 0
    from mjdrive.transient import INTEGRATORS

    m.opt.integrator = INTEGRATORS[r.step.integrator]
    m.opt.timestep = r.step.dt
    d.qpos[:] = Q[0]
    M = np.zeros((m.nv, m.nv))
    energies = []
    n = int(round(1.0 / r.step.dt))
    for i in range(n):
        mujoco.mj_step(m, d)
        if i % 20 == 0:
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, M)
            energies.append(0.5 * d.qvel @ M @ d.qvel + 0.5 * d.qpos @ K @ d.qpos)
    e = np.array(energies)
    w = max(1, len(e) // 10)
    drift = abs(e[-w:].mean() - e[:w].mean()) / e[:w].mean()
    assert drift < 1e-4, drift
    assert times[-1] == pytest.approx(1.0)


def test_two_mass_mode_moves_to_free_fixed_with_slip_damping():
    """Seed appendix A: 10.7 Hz free, -> sqrt(K / I_rotor) / 2 pi = 5.38 Hz as the slip damping D grows."""
    c = md.build(md.load_model(model_path("seed_appendix_a_two_mass")))
    f_free = md.normal_modes(c).frequencies_hz[1]
    assert f_free == pytest.approx(10.7, abs=0.05)
    gen = c.components["generator"].dofs["spin"]
    lin = md.linearise(c)
    T = lin.T
    M, K = T.T @ lin.M @ T, T.T @ lin.K @ T
    f = []
    for D in (0.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6):
        C = np.zeros((c.nv, c.nv))
        C[gen, gen] = D
        Cr = T.T @ C @ T
        A = np.block([[np.zeros_like(M), np.eye(len(M))], [-np.linalg.solve(M, K), -np.linalg.solve(M, Cr)]])
        lam = scipy.linalg.eigvals(A)
        osc = lam[lam.imag > 1e-6]
        f.append(np.abs(osc).min() / (2 * np.pi) if len(osc) else np.nan)
    assert f[0] == pytest.approx(f_free, rel=1e-9)
    assert f[-1] == pytest.approx(np.sqrt(5e9 / 4.38e6) / (2 * np.pi), rel=0.01)
    assert np.sqrt(5e9 / 4.38e6) / (2 * np.pi) == pytest.approx(5.38, abs=0.005)


def test_slip_damper_generator_settles_at_sync_speed(tmp_path):
    """A slip damper pulls a free drive train to its synchronous speed with the two-mass time constant."""
    case = write_case(tmp_path, name="sync", duration=2.0, output_rate_hz=500, bandwidth_hz=50,
                      generator={"model": "slip_damper", "damping_Nms_per_rad": 1e4, "sync_speed_rad_s": 10.0})
    r = run(model_path("seed_appendix_a_two_mass"), case, tmp_path / "out")
    assert r.status == "completed"
    t, ch = load_run(tmp_path / "out")
    w = ch["body/generator/speed_rad_s"]
    J = 4.38e6 / 100**2 + 147.0 + 1e-2 / 100**2  # referred to the generator
    tau = J / 1e4
    np.testing.assert_allclose(w[-1], 10.0 * (1 - np.exp(-t[-1] / tau)), rtol=1e-2)


def test_interrupted_run_leaves_valid_files(tmp_path):
    r = run(model_path("lin_parker_1999_n4"), CASES / "carrier_spin_60rpm.yaml", tmp_path / "out", stop_after_s=0.5)
    assert r.status == "interrupted" and r.time_reached == pytest.approx(0.5)
    t, ch = load_run(tmp_path / "out")
    assert t[-1] == pytest.approx(0.5) and np.all(np.isfinite(ch["mesh/s1_sun_planet1/force_N"]))
    info = json.loads((tmp_path / "out" / "run.json").read_text())
    assert info["status"] == "interrupted" and info["time_reached_s"] == pytest.approx(0.5)
    assert not list((tmp_path / "out").glob(".*tmp"))


def test_induced_instability_stops_with_a_message_and_valid_files(tmp_path):
    case = write_case(tmp_path, name="unstable", duration=0.2, output_rate_hz=2000,
                      inputs=[{"component": "carrier", "torque": {"constant": 100.0}}])
    r = run(model_path("lin_parker_1999_n4"), case, tmp_path / "out", time_step=2e-4, unchecked=True,
            integrator="euler")
    assert r.status == "unstable"
    assert "t =" in r.message and "try a time step" in r.message
    t, ch = load_run(tmp_path / "out")
    assert len(t) >= 1 and t[-1] <= 0.2
    assert all(np.all(np.isfinite(v)) for v in ch.values())


def test_step_too_large_is_refused_naming_the_step_that_works(tmp_path):
    from mjdrive.transient import RunError

    case = write_case(tmp_path, name="big", duration=0.01, inputs=[])
    with pytest.raises(RunError, match="use at most"):
        run(model_path("lin_parker_1999_n4"), case, tmp_path / "out", time_step=1e-3)


def test_probe_measures_rk4_error_as_theory():
    """RK4 at omega dt: period error (omega dt)^4 / 120 and amplitude change per step -(omega dt)^6 / 144."""
    c = md.build(md.load_model(model_path("kahraman_helical_pair")), level="torsional")
    w = 2 * np.pi * 2955.43
    dt = 0.3 / w
    p = probe_step(c, dt, integrator="rk4")[0]
    assert p["omega_dt"] == pytest.approx(0.3, rel=1e-5)
    assert p["frequency_error"] == pytest.approx(-(0.3**4) / 120, rel=0.05)
    assert 1 - p["amplitude_growth_per_step"] == pytest.approx(0.3**6 / 144, rel=0.05)


def test_cli_simulate_writes_the_documented_files(tmp_path):
    from typer.testing import CliRunner

    from mjdrive.cli import app

    res = CliRunner().invoke(app, ["simulate", str(model_path("seed_two_stage_gearbox")), "--case",
                                   str(CASES / "seed_startup.yaml"), "--out", str(tmp_path / "o"), "--csv", "--quiet"])
    assert res.exit_code == 0, res.output
    for f in ("timeseries.parquet", "timeseries.csv", "states.parquet", "summary.json", "run.json"):
        assert (tmp_path / "o" / f).exists()
    run_info = json.loads((tmp_path / "o" / "run.json").read_text())
    for key in ("model_sha256", "case_sha256", "mjdrive_version", "mujoco_version", "integrator", "time_step_s",
                "time_step_choice", "wall_s", "cpu_s", "cpu_s_per_dof_per_sim_s"):
        assert key in run_info
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())["channels"]
    assert {"min", "max", "mean", "rms", "time_of_max_abs_s"} <= set(summary["mesh/hs_mesh/force_N"])
    assert summary["mesh/hs_mesh/force_N"]["dynamic_amplification"] is not None
    cols = pq.read_table(tmp_path / "o" / "timeseries.parquet").column_names
    assert cols[0] == "time_s"
    assert {"mesh/s1_sun_planet1/force_N", "bearing/pinion_bearings/Fy_N", "bearing/pinion_bearings/dz_m",
            "coupling/sun_pinion_link/torque_Nm", "body/pinion/speed_rad_s", "body/pinion/alpha_rad_s2"} <= set(cols)


def test_bad_case_file_is_rejected_naming_the_field(tmp_path):
    from typer.testing import CliRunner

    from mjdrive.cli import app

    case = write_case(tmp_path, name="bad", duration=-1.0)
    res = CliRunner().invoke(app, ["simulate", str(model_path("lin_parker_1999_n4")), "--case", str(case),
                                   "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "duration" in res.output
    case = write_case(tmp_path, name="bad2", duration=1.0, inputs=[{"component": "moon", "torque": {"constant": 1}}])
    res = CliRunner().invoke(app, ["simulate", str(model_path("lin_parker_1999_n4")), "--case", str(case),
                                   "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "inputs[0].component" in res.output


@pytest.mark.parametrize("model,pinion,pinion_torque", [
    ("seed_two_stage_gearbox", "pinion", "coupling/sun_pinion_link/torque_Nm"),
    ("mw_three_stage_drivetrain", "pinion3", "coupling/flexible_coupling/torque_Nm"),
])
def test_seed_startup_and_grid_fault_cases(tmp_path, model, pinion, pinion_torque):
    """Seed fig. 6.18 channels: pinion torque, angular acceleration and axial displacement; the grid
    fault raises every peak above the normal start-up's."""
    peaks = {}
    for case in ("seed_startup", "seed_grid_fault"):
        r = run(model_path(model), CASES / f"{case}.yaml", tmp_path / case)
        assert r.status == "completed", r.message
        t, ch = load_run(tmp_path / case)
        assert t[-1] == pytest.approx(1.0)
        peaks[case] = {k: np.abs(ch[k]).max() for k in (pinion_torque, f"body/{pinion}/alpha_rad_s2",
                                                          f"body/{pinion}/z_m")}
    for k in peaks["seed_startup"]:
        assert peaks["seed_grid_fault"][k] > 1.5 * peaks["seed_startup"][k], k
    if model == "mw_three_stage_drivetrain":
        # the start-up ramp reaches 1 kN m at the generator; the pinion carries it through the coupling
        assert peaks["seed_startup"][pinion_torque] == pytest.approx(1000.0, rel=0.1)


def test_mw_drive_train_ratio_is_the_nrel_gearbox():
    c = md.build(md.load_model(model_path("mw_three_stage_drivetrain")))
    mode = md.analysis.steady.rigid_rotation(c, "rotor")
    assert abs(mode[c.components["generator"].dofs["spin"]]) == pytest.approx(96.354, rel=1e-4)
    assert c.nv >= 70


def test_ctrl_c_on_the_cli_leaves_valid_files(tmp_path):
    import signal
    import os
    import subprocess
    import sys
    import threading
    import time

    data = yaml.safe_load((CASES / "carrier_spin_60rpm.yaml").read_text())
    data["duration"] = 120.0  # long enough that Ctrl-C arrives inside the time loop
    case = write_case(tmp_path, **data)
    out = tmp_path / "run"
    env = {**os.environ, "TTY_INTERACTIVE": "1", "FORCE_COLOR": "1"}  # the progress bar shows the time loop
    # MuJoCo's RK4 named: the default choice, the exact linear map from the balanced start (``loop._balanced``),
    # steps the 120 s in 0.36 s, before the Ctrl-C a second into the loop (it took generalized-alpha before, 200 s)
    proc = subprocess.Popen([sys.executable, "-m", "mjdrive.cli", "simulate", str(model_path("lin_parker_1999_n4")),
                             "--case", str(case), "--out", str(out), "--integrator", "rk4"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    buf = bytearray()
    reader = threading.Thread(target=lambda: [buf.extend(b) for b in iter(lambda: proc.stdout.read1(4096), b"")],
                              daemon=True)
    reader.start()
    t0 = time.perf_counter()  # wait for the time loop (the preparation's probes take long on a loaded machine)
    while b"simulating" not in buf and proc.poll() is None and time.perf_counter() - t0 < 240:
        time.sleep(0.1)
    time.sleep(1.0)  # inside the time loop, well before the end of the 120 s run
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=300)
    reader.join(timeout=60)
    stdout = stderr = buf.decode(errors="replace")
    assert proc.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted" and 0 < info["time_reached_s"] < 120
    t, ch = load_run(out)
    assert t[-1] == pytest.approx(info["time_reached_s"])
    assert all(np.all(np.isfinite(v)) for v in ch.values())
    assert not list(out.glob(".*tmp"))
