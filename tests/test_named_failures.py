"""Issue 16, the last items: inputs at the edge of double precision or of what MuJoCo simulates fail with a
named physical reason (or give the right answer), never a traceback or a silent wrong number; the dynamic
amplification of a run with turning coefficients is taken in the pose of the peak; simulate warns."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import mjdrive as md
from benchmarks.bad_inputs import _openfast_with_nan
from conftest import MODELS, model_path, write_imported_tube
from mjdrive.analysis import flex_check
from mjdrive.analysis.linear import LinearisationError, linearise, reduced_modes
from mjdrive.cli import app
from mjdrive.description.case import load_case
from mjdrive.description.loader import ModelError, parse_model
from mjdrive.io.yaml import read_yaml_file
from mjdrive.transient import read_states, run
from mjdrive.transient.limits import ACCELERATION_LIMIT, excessive_loads

runner = CliRunner()


# --- double precision: huge inertias -----------------------------------------------------------------
@pytest.mark.parametrize("J_rotor", [4.38e24, 1e30])
def test_huge_rotor_inertia_beside_a_tied_shaft_gives_the_two_mass_frequency(J_rotor):
    """seed_appendix_a_two_mass with a rotor of 4.38e24 / 1e30 kg m^2 (the fuzz regressions): the rotor stands
    still, the shaft and generator (tied, ratio 100) swing on the 5 GN m/rad spring: f = sqrt(k (1/J1 + 1/J2)) / 2 pi
    with J2 = J_shaft + ratio^2 J_gen. Before: LinAlgError (T^T M T indefinite by cancellation)."""
    d = read_yaml_file(model_path("seed_appendix_a_two_mass"))
    d["components"][0]["inertia"] = {"polar": J_rotor}
    f = md.normal_modes(md.build(parse_model(d))).frequencies_hz
    J = {c["name"]: c["inertia"]["polar"] for c in d["components"]}
    k = next(c["torsional"] for c in d["couplings"] if c["kind"] == "torsional")
    J2 = J["low_speed_shaft"] + 100.0**2 * J["generator"]
    assert f[0] == 0.0
    assert f[1] == pytest.approx(np.sqrt(k * (1 / J_rotor + 1 / J2)) / (2 * np.pi), rel=1e-9)


def test_an_indefinite_mass_matrix_is_named_with_its_inertias():
    M = np.array([[1e24, 1e12 + 1.0], [1e12 + 1.0, 1.0]])  # det < 0 in double precision
    with pytest.raises(LinearisationError, match=r"not positive definite .* 1e\+24 \(rotor:spin\) to 1 \(shaft:spin\)"):
        reduced_modes(M, np.eye(2), labels=("rotor:spin", "shaft:spin"))
    with pytest.raises(LinearisationError, match=r"mass matrix has non-finite entries \(at DOF 1\)"):
        reduced_modes(np.diag([1.0, np.nan]), np.eye(2))


# --- Craig-Bampton bodies from imported matrices -------------------------------------------------------
@pytest.fixture(scope="module")
def tube_body():
    return md.build(md.parse_model(flex_check.verification_model())).flexible["tube"]


def _imported(folder: Path, body, M, K) -> Path:
    return write_imported_tube(folder, body, M, K)


@pytest.mark.parametrize("which,value,words", [
    ("M", np.nan, r"matrices.mass: entry \(14, 14\) of .*M.mtx' is nan .*must be finite"),
    ("K", np.inf, r"matrices.stiffness: entry \(14, 14\) of .*K.mtx' is inf"),
    ("K", -np.inf, r"matrices.stiffness: entry \(14, 14\) of .*K.mtx' is -inf"),
    ("M", 1e300, r"matrices.mass: an entry of 1e\+300 .* out of range"),
    ("M", 1e90, r"modes: the reduced mass matrix is not positive definite"),
])
def test_imported_matrices_with_non_finite_or_absurd_entries_are_named(tmp_path, tube_body, which, value, words):
    M, K = tube_body.reduced_M.copy(), tube_body.reduced_K.copy()
    (M if which == "M" else K)[14, 14] = value
    with pytest.raises(md.BuildError, match=r"^flexible_bodies\[0\]\." + words):
        md.build(md.load_model(_imported(tmp_path, tube_body, M, K)))


def test_an_imported_matrix_rewritten_between_builds_is_read_again(tmp_path, tube_body):
    """The reduction is cached on the description; the file's size and time are part of the key."""
    path = _imported(tmp_path, tube_body, tube_body.reduced_M, tube_body.reduced_K)
    f1 = md.build(md.load_model(path)).flexible["tube"].elastic_hz
    _imported(tmp_path, tube_body, tube_body.reduced_M, 4.0 * tube_body.reduced_K)
    f2 = md.build(md.load_model(path)).flexible["tube"].elastic_hz
    np.testing.assert_allclose(f2, 2.0 * f1, rtol=1e-8)  # four times stiffer: twice the frequencies


# --- MuJoCo's own errors and the names it reserves --------------------------------------------------
def test_a_mujoco_error_in_the_build_is_a_build_error_naming_it():
    """pydantic's model_copy(update=...) skips validation (a script changing a description): MuJoCo's
    compile error then comes as a BuildError naming the model, the phase and MuJoCo's element."""
    dt = md.load_model(model_path("kahraman_helical_pair"))
    bad = dt.components[0].model_copy(update={"mass": 0.0, "inertia": dt.components[0].inertia.model_copy(
        update={"polar": 0.0, "transverse": 0.0})})
    dt = dt.model_copy(update={"components": [bad, *dt.components[1:]]})
    with pytest.raises(md.BuildError, match=r"^model 'kahraman_helical_pair': MuJoCo cannot build its bodies and "
                                            r"joints: .*Element name 'pinion'"):
        md.build(dt)


def _renamed(name: str) -> dict:
    d = read_yaml_file(model_path("kahraman_helical_pair"))
    d["components"][0]["name"] = name
    d["bearings"][0]["component"] = d["parallel_stages"][0]["pinion"] = d["drive"]["input"] = name
    return d


@pytest.mark.parametrize("name,words", [
    ("world", "'world' is MuJoCo's name of the ground body"),
    ("a\x00b", "contains the control character '\\x00'"),
])
def test_names_mujoco_cannot_take_are_errors_naming_the_field(name, words):
    with pytest.raises(ModelError) as exc:
        parse_model(_renamed(name))
    assert str(exc.value).splitlines()[1].startswith("components[0].name: ") and words in str(exc.value)


def test_names_the_builder_gives_its_own_bodies_are_taken():
    d = read_yaml_file(model_path("helical_stage_flexible_shafts"))
    d["components"].append({"name": "pinion_shaft_e1", "mass": 1.0, "inertia": {"polar": 1.0, "transverse": 1.0},
                            "position": [0, 0, 2.0]})
    with pytest.raises(ModelError, match=r"components\[3\].name: name 'pinion_shaft_e1' is the name mjdrive gives "
                                         r"an element of beam shaft 'pinion_shaft'"):
        parse_model(d)
    d = flex_check.verification_model()
    d["components"] = [{"name": "tube_modes0", "mass": 1.0, "inertia": {"polar": 1.0, "transverse": 1.0},
                        "position": [0, 0, 2.0]}]
    with pytest.raises(ModelError, match="a modal body of flexible body 'tube'"):
        parse_model(d)


def test_cli_reports_a_reserved_name_without_a_traceback(tmp_path):
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(_renamed("world")))
    r = runner.invoke(app, ["modes", str(tmp_path / "m.yaml")])
    assert r.exit_code == 2 and "Traceback" not in r.output and "components[0].name" in r.output, r.output


# --- dynamic amplification with turning coefficients --------------------------------------------------
def test_dynamic_amplification_of_a_spinning_carrier_uses_the_pose_of_the_peak(tmp_path):
    """Lin & Parker N = 3, carrier held at 60 rpm for 1.25 revolutions, a constant 10 kN force on the sun along
    x: each sun-planet mesh force follows the carrier angle. The quasi-static reference at the peak of
    planet 1's mesh force must be that of the carrier angle at the peak: an independent solve there (MuJoCo's
    stiffness at that carrier angle by finite differences, K u = f, the mesh force read from MuJoCo's tendon
    length) gives the same value, and the peak is quasi-static (1 Hz against modes above 500 Hz): amplification
    1. Before: the final state's coefficients, 40 kN against a peak of 857 N (amplification 0.02)."""
    F = 1.0e4
    case = {"name": "spin_lateral", "duration": 1.25, "output_rate_hz": 200,
            "initial": {"component": "@input", "speed_rpm": 60}, "rotor": {"component": "@input", "speed_rpm": 60},
            "loads": [{"component": "sun", "force": [{"constant": F}, None, None]}]}
    (tmp_path / "case.yaml").write_text(yaml.safe_dump(case))
    r = run(model_path("lin_parker_1999_n3"), tmp_path / "case.yaml", tmp_path / "out")
    assert r.status == "completed"
    s = json.loads((tmp_path / "out" / "summary.json").read_text())["channels"]["mesh/s1_sun_planet1/force_N"]

    cdt = md.build(md.load_model(model_path("lin_parker_1999_n3")))
    t, Q = read_states(tmp_path / "out", cdt)[:2]
    k = int(np.argmin(np.abs(t - s["time_of_max_abs_s"])))
    spin = cdt.components["carrier"].dofs["spin"]
    theta = float(Q[k][spin])
    assert abs((theta - Q[-1][spin] + np.pi) % (2 * np.pi) - np.pi) > 0.3  # not the final pose
    lin = linearise(cdt, carrier_angles={"s1": theta})
    f = np.zeros(cdt.nv)
    f[cdt.components["sun"].dofs["x"]] = F
    Kr = lin.T.T @ lin.K @ lin.T
    u = lin.T @ np.linalg.lstsq(Kr, lin.T.T @ f, rcond=1e-12)[0]
    d = mujoco.MjData(cdt.model)
    d.qpos[:] = lin.qpos + u
    cdt.refresh(d)
    mujoco.mj_forward(cdt.model, d)
    ch = md.analysis.channels.catalogue(cdt)["mesh/s1_sun_planet1/force_N"]
    tendon, stiffness, _ = ch.tendon
    independent = stiffness * d.ten_length[tendon]
    assert s["static_at_time_of_max"] == pytest.approx(independent, rel=1e-6)
    # the model is undamped: the start's transient (the quasi-static state lacks the pattern's turning speed, a free
    # vibration of about Omega / omega of the static force) stays; the linear scheme with the angles followed keeps
    # it undamped (0.35 %), RK4 at its stability step damps its stiff part (0.03 %)
    assert s["dynamic_amplification"] == pytest.approx(1.0, abs=5e-3)


# --- loads that are not finite or beyond simulation ---------------------------------------------------
def _grid_loss_with_nan(tmp_path: Path) -> Path:
    """openfast_grid_loss with GenTq NaN at file time 62.3 s (run time 7.3 s, inside the run)."""
    (tmp_path / "x.out").write_text(_openfast_with_nan(), encoding="latin-1")  # the one NaN-file maker
    text = (MODELS / "cases" / "openfast_grid_loss.yaml").read_text().replace("../inputs/DLC2.3_1.out", "x.out")
    (tmp_path / "case.yaml").write_text(text)
    return tmp_path / "case.yaml"


def test_a_nan_inside_an_openfast_channel_is_named_before_the_run(tmp_path):
    with pytest.raises(ModelError, match=r"generator.torque_signal: the value at t = 7.3 s \(file time 62.3 s\) is "
                                         r"nan, not a finite number"):
        load_case(_grid_loss_with_nan(tmp_path))


def test_a_signal_beyond_any_physical_value_inside_the_run_is_named(tmp_path):
    (tmp_path / "t.csv").write_text("time_s,value\n0,1\n0.5,1e300\n1,1\n")
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"name": "c", "duration": 1.0, "inputs": [
        {"component": "@input", "torque": {"sum": [{"constant": 1.0}, {"table": {"file": "t.csv"}}]}}]}))
    with pytest.raises(ModelError, match=r"inputs\[0\].torque.sum\[1\]: the value at t = 0.5 s is 1e\+300, beyond "
                                         r"any physical value"):
        load_case(tmp_path / "c.yaml")


def test_loads_beyond_what_mujoco_simulates_are_an_error_before_the_run_not_step_advice(tmp_path):
    """1e12 N m on the Lin & Parker sun (5.84e-4 kg m^2): 1.7e15 rad/s^2, beyond MuJoCo's 1e10. Before: the
    step probe failed with scipy's "`y` must contain only finite values" (or, unchecked, "try a time step")."""
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"name": "absurd", "duration": 0.05, "output_rate_hz": 2000,
                                                     "inputs": [{"component": "sun", "torque": {"constant": 1e12}}]}))
    r = runner.invoke(app, ["simulate", str(model_path("lin_parker_1999_n3")), "--case", str(tmp_path / "c.yaml"),
                            "--out", str(tmp_path / "out"), "--quiet"])
    assert r.exit_code == 2 and "Traceback" not in r.output, r.output
    text = " ".join(r.output.split())
    assert "the loads alone accelerate 'sun:spin' at 1.71e+15 rad/s^2" in text and "time step does not help" in text


def test_excessive_loads_names_the_dof_and_the_time():
    M, t, labels = np.diag([2.0, 1e-3]), np.array([0.0, 1.0]), ("a:x", "b:spin")
    assert ACCELERATION_LIMIT == 1e10
    assert excessive_loads(M, np.array([[1.0, 1.0], [1e6, 1e6]]), t, labels) is None  # 1e9 rad/s^2 at most
    msg = excessive_loads(M, np.array([[1.0, 1.0], [1e6, 2e8]]), t, labels)
    assert msg.startswith("the loads alone accelerate 'b:spin' at 2e+11 rad/s^2 at t = 1 s (largest load there 2e+08")
    assert excessive_loads(M, np.array([[np.nan, 0.0]]), t[:1], labels).startswith("the loads are not finite")


# --- simulate prints the case's warnings --------------------------------------------------------------
def test_simulate_warns_of_a_grid_fault_after_the_end_of_the_run(tmp_path):
    fault = {"grid_fault": {"start": 1.5, "frequency_hz": 20.0, "peak": -10.0}}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"name": "late", "duration": 0.01, "output_rate_hz": 1000,
                                                     "generator": {"model": "torque", "torque_signal": fault}}))
    r = runner.invoke(app, ["simulate", str(model_path("seed_appendix_a_two_mass")), "--case", str(tmp_path / "c.yaml"),
                            "--out", str(tmp_path / "out"), "--quiet"])
    assert r.exit_code == 0, r.output
    text = " ".join(r.output.split())
    assert ("warning: generator.torque_signal.grid_fault.start: the grid fault starts at 1.5 s, at or after the end "
            "of the run (0.01 s): it never happens") in text


def test_a_blow_up_under_loads_beyond_simulation_says_the_loads_not_the_step():
    """The time loop's blow-up messages (NaN/Inf, energy) end with the loads when they alone exceed MuJoCo's
    limit at the samples up to the blow-up, else with the step advice."""
    from types import SimpleNamespace

    from mjdrive.transient.loop import TimeLoop

    def loop(torque):
        return SimpleNamespace(M=np.diag([1e-3]), h=1e-4, times=np.array([0.0, 0.1]), cdt=SimpleNamespace(
            dof_labels=("sun:spin",)), loads=lambda t: np.full((len(t), 1), torque))

    assert TimeLoop._advice(loop(1e300), np.array([0, 1])).startswith(
        "the loads alone accelerate 'sun:spin' at 1e+303 rad/s^2 at t = 0 s")
    assert TimeLoop._advice(loop(10.0), np.array([0, 1])) == "try a time step of 5e-05 s"


def test_loads_that_blow_up_even_the_reference_are_named_not_a_scipy_error(tmp_path):
    """5e6 N m on the Lin & Parker N = 3 sun (below MuJoCo's 1e10 acceleration limit, so `limits` passes it): the
    step probe's converged RK4 reference turns non-finite; that is the case's loads, said as such (it was scipy's
    "`y` must contain only finite values")."""
    import yaml

    from mjdrive.transient.run import run
    from mjdrive.transient.stepping import RunError

    case = {"name": "big", "duration": 0.05, "output_rate_hz": 2000,
            "inputs": [{"component": "sun", "torque": {"constant": 5e6}}]}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(case))
    with pytest.raises(RunError, match="non-finite state .* even with RK4"):
        run(MODELS / "lin_parker_1999_n3.yaml", tmp_path / "c.yaml", tmp_path / "o")
    assert not (tmp_path / "o").exists()
