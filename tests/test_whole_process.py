"""The step choice counts the whole process (``stepping.WholeProcess``): a probed scheme costs its loop plus its
mandatory shadow windows, MuJoCo's converged stepping over the whole run (the windows' reference itself) costs its
steps and the windows that measure its own step error (RK4 at half its step). A short case now keeps a probed scheme;
a converged run states its own step error (covering RK4 at a quarter step) and a failed window of it is redone; a
long one keeps the linear map and every window it had."""

import json

import numpy as np
import pytest
import yaml
from conftest import model_path

from mjdrive.transient import load_run, run, schemes

MODEL = model_path("seed_two_stage_gearbox")
CASE = MODEL.parent / "cases" / "seed_grid_fault.yaml"  # 1 s, a grid fault at 0.5 s, band 1500 Hz


def _short(tmp_path, duration=0.06):
    """The seed grid fault cut to ``duration`` s, its fault at half of it: the start, fault and end windows (30 ms
    each) and the probes' 20 ms RK4 reference step as long as the run."""
    case = yaml.safe_load(CASE.read_text())
    case["duration"] = duration
    case["generator"]["torque_signal"]["sum"][1]["grid_fault"]["start"] = duration / 2
    p = tmp_path / f"short_{duration:g}.yaml"
    p.write_text(yaml.safe_dump(case))
    return p


def test_a_short_case_counts_the_converged_stepping_with_its_own_windows(tmp_path):
    """The converged stepping's price includes the windows that measure its own step error (RK4 at half its step
    and the run replayed at its own, over the mandatory windows): on the short seed grid fault, whose mandatory
    windows (90 ms, overlapping) cover the run, that is 5.5 times the run's RK4, and the linear map with its windows is
    cheaper."""
    r = run(MODEL, _short(tmp_path), tmp_path / "run")
    rec = json.loads((tmp_path / "run" / "run.json").read_text())
    step = rec["step_choice"]
    wp = step["whole_process"]
    h = wp["mujoco_converged_s"]
    loop = wp["mujoco_converged_loop"]
    assert loop == pytest.approx(0.06 / h * schemes.reference().cost_per_step)
    # over the mandatory windows (start, fault, end: 30 ms each) RK4 at h/2 (2x) and the run replayed at h (1x)
    assert wp["mujoco_converged_verification"] == pytest.approx(3 * loop * wp["mandatory_window_s"] / 0.06)
    assert wp["mujoco_converged"] == pytest.approx(loop + wp["mujoco_converged_verification"])
    assert wp["total"] < wp["mujoco_converged"]
    assert r.status == "completed" and not r.step.reference_run and wp["chosen"] == step["scheme"] != "rk4"
    assert "its own windows" in wp["why"]


def _backlash_pair(tmp_path):
    """A spur pair with a 100 um dead band (mesh mode 250 Hz, zeta ~ 2 %) whose 10 N m load a 20 Hz period of
    -40 N m reverses at 0.02 s (the flanks separate and strike back), 80 ms, band 1000 Hz, 5 kHz output."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from test_excitation import pair_data

    from mjdrive.description.case import load_case
    from mjdrive.description.loader import parse_model

    fault = {"sum": [{"constant": 10.0}, {"grid_fault": {"start": 0.02, "frequency_hz": 20.0, "periods": 1,
                                                         "peak": -40.0}}]}
    case = {"name": "reversal", "duration": 0.08, "output_rate_hz": 5000, "bandwidth_hz": 1000,
            "initial": {"component": "pinion", "speed_rpm": 0.0},
            "inputs": [{"component": "pinion", "torque": fault}, {"component": "wheel", "torque": {"constant": 10.0}}]}
    p = tmp_path / "reversal.yaml"
    p.write_text(yaml.safe_dump(case))
    c, d = load_case(p)
    return parse_model(pair_data({"stiffness": 2.0e6, "damping": 50.0, "backlash_um": 100.0})), c, d


def _first_window_fails(monkeypatch, end_s: float) -> list:
    """``run.prepare`` spied (the list returned collects each call's ``priced``) and ``run.check`` made to fail the first
    attempt's verification with a start window [0, end_s] s at 4x the bound, the later attempts checked as they are."""
    import importlib

    from mjdrive.transient.verify import VerificationError, Window

    run_mod = importlib.import_module("mjdrive.transient.run")
    check, prepared, seen = run_mod.check, run_mod.prepare, []

    def spied(*args, **kw):
        seen.append(kw.get("priced"))
        return prepared(*args, **kw)

    def fails_first(v):
        if len(seen) == 1:
            raise VerificationError("made to fail by the test", v, Window(0.0, end_s, "start", 4.0 * v.bound, "x", 0.0))
        check(v)

    monkeypatch.setattr(run_mod, "prepare", spied)
    monkeypatch.setattr(run_mod, "check", fails_first)
    return seen


def test_a_named_escalation_is_priced_like_a_smaller_step(tmp_path, monkeypatch):
    """The other redo ``run.run_case`` names: the exact linear map has no step error, so its failed window moves to its
    escalation (``Scheme.escalation``: the cheaper of the followed maps that passes its probes), whose preparation is
    priced too (``prepare(..., priced=True)``): the escalated choice records its whole-process prediction, marked not
    compared, and the summary does not say it was chosen over MuJoCo's converged stepping. On the short seed grid fault
    (the linear map chosen at 5e-4 s), its start window made to fail."""
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.run import run_case

    seen = _first_window_fails(monkeypatch, 0.03)
    case, cdir = load_case(_short(tmp_path))
    r = run_case(load_model(MODEL), case, case_dir=cdir, out_dir=tmp_path / "escalated")
    rec = json.loads((tmp_path / "escalated" / "run.json").read_text())
    redone, wp = rec["verification"]["redone"], rec["step_choice"]["whole_process"]
    assert seen == [False, True], seen
    assert len(redone) == 1 and redone[0]["scheme"] == "linear", redone
    assert redone[0]["next"] == "the cheaper of linear-followed and linear-gauss at its chosen step", redone
    assert rec["integrator"] in ("linear-followed", "linear-gauss") and r.status == "completed"
    assert wp["chosen"] == rec["integrator"] and wp["compared"] is False
    assert wp["why"].startswith("a redo's scheme and step, kept as named (its next failed window weighs them)")
    assert wp["mujoco_converged"] > 0 and wp["loop"] > 0
    assert "chosen over" not in r.verification.summary()


def _forced_converged(monkeypatch):
    """The whole-process choice made to take MuJoCo's converged stepping after the search."""
    import importlib

    stepping = importlib.import_module("mjdrive.transient.stepping")
    monkeypatch.setattr(stepping.WholeProcess, "decide", lambda self, s: self.choice(s) or s)


def _forces(ch):
    names = [n for n in ch if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]
    return names, np.column_stack([ch[n] for n in names])


def test_a_converged_run_states_its_own_step_error_covering_a_finer_rk4(tmp_path, monkeypatch):
    """A run that is MuJoCo's converged stepping (RK4 through a dead band's contact losses and strikes) measures its
    own step error with windows of RK4 at half its step: the stated error (twice the difference, plus the accumulated
    phase) covers the run's element-scaled in-band error against RK4 at a quarter of its step over the whole run, which
    its accumulated phase alone (what it stated before) did not."""
    from mjdrive.transient.probes import element_error
    from mjdrive.transient.run import run_case

    _forced_converged(monkeypatch)
    model, case, cdir = _backlash_pair(tmp_path)
    r = run_case(model, case, case_dir=cdir, out_dir=tmp_path / "own")
    rec = json.loads((tmp_path / "own" / "run.json").read_text())
    v, stated = rec["verification"], rec["response_error"]
    assert r.status == "completed" and r.step.reference_run and r.step.integrator == "rk4"
    assert v["windows"] and v["by_construction"] and v["self_check_factor"] == 2.0 and v["cpu_s"] > 0
    assert v["reference"].startswith(f"rk4 at {r.step.dt / 2:.4g} s")
    # the start's window and the reversal's, which spans the change and so the run's end (``verify.load_changes``)
    assert {"start", "load change"} <= {w["why"] for w in v["windows"]}
    assert max(w["start_s"] + w["length_s"] for w in v["windows"]) == pytest.approx(rec["time_reached_s"])
    for w in v["windows"]:
        assert w["error"] == pytest.approx(2.0 * w["difference_to_half_step"] + w["replay_error"])
    assert stated["verified"] and stated["stated"] == pytest.approx(v["max_error"])
    assert stated["stated"] == pytest.approx(max(w["error"] for w in v["windows"]) + v["accumulated_phase_error"])
    assert "its own step error measured by" in r.verification.summary()
    run_case(model, case, case_dir=cdir, out_dir=tmp_path / "fine", integrator="rk4", time_step=r.step.dt / 4,
             unchecked=True, verify=False)
    (t, a), (tf, b) = load_run(tmp_path / "own"), load_run(tmp_path / "fine")
    names, Y = _forces(a)
    err, _ = element_error(t, Y, tf, _forces(b)[1], names, case.bandwidth_hz)
    assert err > 10 * v["accumulated_phase_error"]  # the old statement: its accumulated phase alone
    assert err <= stated["stated"] <= stated["bound"]


def test_a_converged_run_whose_own_window_fails_is_redone_at_a_smaller_step(tmp_path, monkeypatch):
    """A window of the converged stepping beyond the bound (here its factor made 1e4) redoes the run as a failed window
    of any chosen scheme does (with a dead band: the gear scheme, ``run.run_case``), then verified by its shadow
    windows; the failed attempt is listed."""
    import importlib

    from mjdrive.transient.run import run_case

    verify_mod = importlib.import_module("mjdrive.transient.verify")
    _forced_converged(monkeypatch)
    monkeypatch.setattr(verify_mod, "SELF_CHECK_FACTOR", 1e4)
    model, case, cdir = _backlash_pair(tmp_path)
    r = run_case(model, case, case_dir=cdir, out_dir=tmp_path / "redo")
    rec = json.loads((tmp_path / "redo" / "run.json").read_text())
    redone = rec["verification"]["redone"]
    assert len(redone) == 1 and redone[0]["scheme"] == "rk4" and redone[0]["error"] > rec["verification"]["bound"]
    assert redone[0]["why"] in {"start", "load change", "end", "interval"}
    assert r.status == "completed" and not r.step.reference_run and r.step.integrator == "linear-local"
    assert rec["verification"]["windows"] and "by_construction" not in rec["verification"]
    assert rec["response_error"]["stated"] <= rec["verification"]["bound"]


def _slow_carrier(tmp_path):
    """Lin & Parker (rigid), carrier at 1 rpm under a 2000 N ground-fixed side force, 80 ms: turning coefficients."""
    case = yaml.safe_load(CASE.read_text())
    case.update(level="rigid", duration=0.08, output_rate_hz=2000, bandwidth_hz=1500)
    case["generator"]["torque_signal"] = {"constant": -5.0}
    case["loads"] = [{"component": "carrier", "force": [{"constant": 2000.0}, None, None]}]
    case["initial"] = {"component": "@input", "speed_rpm": 1.0}
    case["rotor"] = {"component": "@input", "speed_rpm": 1.0}
    p = tmp_path / "slow.yaml"
    p.write_text(yaml.safe_dump(case))
    return p


def test_the_chosen_converged_stepping_is_what_a_shadow_window_steps(tmp_path, monkeypatch):
    """The converged stepping (the choice made to take it), checked: on a turning model the RK4 run equals a run at
    the same step with the coefficients refreshed every step, whose shadow windows at its own step reproduce it to
    roundoff."""
    import importlib

    verify_mod = importlib.import_module("mjdrive.transient.verify")
    model = model_path("lin_parker_1999_n4")
    case = _slow_carrier(tmp_path)
    _forced_converged(monkeypatch)
    r = run(model, case, tmp_path / "judge", verify=False)  # (its own windows: the tests above)
    assert r.step.reference_run
    monkeypatch.setattr(verify_mod, "reference_step", lambda h_run, interval, stiffest: h_run)
    s = run(model, case, tmp_path / "shadowed", integrator="rk4", time_step=r.step.dt, refresh_every=1)
    assert not s.step.reference_run and s.verification.windows
    assert max(w.error for w in s.verification.windows) < 1e-9  # a shadow at this step is this run
    (t, a), (_, b) = load_run(r.out_dir), load_run(s.out_dir)
    names = [n for n in r.channels if n.startswith(("mesh/", "bearing/"))]
    for n in names:
        assert np.array_equal(a[n], b[n]), n


def test_a_long_case_keeps_the_linear_map_its_windows_and_says_why(tmp_path):
    r = run(MODEL, CASE, tmp_path / "run")
    rec = json.loads((tmp_path / "run" / "run.json").read_text())
    wp = rec["step_choice"]["whole_process"]
    assert rec["integrator"] == "linear" and not r.step.reference_run and wp["chosen"] == "linear"
    assert wp["total"] == pytest.approx(wp["loop"] + wp["verification"]) and wp["total"] < wp["mujoco_converged"]
    assert wp["verification_share"] == pytest.approx(wp["verification"] / wp["loop"])
    v = rec["verification"]
    assert {w["why"] for w in v["windows"]} >= {"start", "load change"}  # every mandatory window still taken
    # the end: its own window, or inside the fault's, over the in-band modes' memory after it
    assert max(w["start_s"] + w["length_s"] for w in v["windows"]) == pytest.approx(rec["time_reached_s"], abs=1e-9)
    assert v["choice"] == wp["why"] and "chosen over MuJoCo's converged stepping" in r.verification.summary()


def test_a_chosen_scheme_predicted_dearer_than_the_converged_stepping_gives_way(tmp_path, monkeypatch):
    """After the search: a chosen scheme whose loop and windows are predicted to cost more than RK4 over the whole run
    (here the search made to return the midpoint rule at 1e-6 s) gives way to MuJoCo's converged stepping; a step the
    user named is never replaced."""
    import importlib

    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.run import prepare

    stepping = importlib.import_module("mjdrive.transient.stepping")
    search = stepping._search

    def dear(queue, prover, band, **kw):
        c = search(queue, prover, band, **kw)
        return stepping.StepChoice(1e-6, "midpoint", "made dear by the test", c.bandwidth_hz, [], 1.0, c.bounds,
                                   {"response_error": 1e-4}, c.tried)

    monkeypatch.setattr(stepping, "_search", dear)
    case, cdir = load_case(_short(tmp_path, 0.2))
    p = prepare(load_model(MODEL), case, cdir)
    wp = p.step.whole_process
    assert p.step.reference_run and p.step.integrator == "rk4" and wp["chosen"] == "mujoco_converged"
    assert wp["scheme"] == "midpoint" and wp["mujoco_converged"] < wp["total"] and "midpoint at 1e-06 s" in wp["why"]
    given = prepare(load_model(MODEL), case.with_options(integrator="linear"), cdir)
    assert not given.step.reference_run and given.step.whole_process == {}


def test_a_rigid_basis_of_another_pose_is_reused_only_where_it_is_still_the_null_space(monkeypatch):
    """The summary's quasi-static reference at each channel peak's pose (``run._summary``) takes the rigid-body basis
    of the first pose where it still spans K's null space: the same deflection as solving the pose's own (M, K)
    eigenproblem; a basis that is not (here: of another model size, or a strained direction) is not taken."""
    from types import SimpleNamespace

    from mjdrive import build
    from mjdrive.analysis import steady
    from mjdrive.analysis.linear import mass_matrix
    from mjdrive.description.loader import load_model

    cdt = build(load_model(model_path("lin_parker_1999_n4")), level="rigid")
    f = np.zeros(cdt.nv)
    f[cdt.components["sun"].dofs["spin"]] = 10.0
    rigid: list = []
    calls = []
    eigenproblem = steady.rigid_body_modes
    monkeypatch.setattr(steady, "rigid_body_modes", lambda *a: calls.append(1) or eigenproblem(*a))
    for a in (0.0, 0.4, 2.1):
        q = np.zeros(cdt.model.nq)
        q[cdt.turning_angles()] = a
        cdt.refresh(SimpleNamespace(qpos=q))
        M = mass_matrix(cdt, q)
        own = steady.quasi_static_state(cdt, f, M=M)
        steady._SOLVERS.clear()  # not the cached solver of the same matrices
        reused = steady.quasi_static_state(cdt, f, M=M, rigid=rigid)
        steady._SOLVERS.clear()
        assert len(rigid) == 1 and np.allclose(reused, own, rtol=0, atol=1e-9 * np.abs(own).max())
    assert len(calls) == 3 + 1  # each pose's own solve, and the reusing solves' first pose only
    K = steady.analytic_matrices(cdt)[0]
    strained = np.linalg.eigh(K)[1][:, -1:]  # the stiffest direction: not a zero-strain motion
    solver = steady._StaticSolver(cdt, M, K, strained)
    assert np.abs(K @ (solver.T @ solver.Z)).max() < 1e-6 * np.abs(K).max()  # its own rigid modes instead


def test_a_failed_window_is_redone_by_the_converged_stepping_where_a_smaller_step_is_dearer():
    """A chosen run's failed window: the redo at the smaller step is priced as the choice priced the run (its loop and
    replay as 1 / ratio, its windows' RK4 at the smaller step's window step); dearer than MuJoCo's converged stepping
    with its own windows, the redo takes that stepping. The numbers of the excited NREL grid fault (linear-local at
    2.63e-5 s, windows over the run, 0.123 > 0.01: ratio 0.199)."""
    from mjdrive.transient.run import _converged_redo
    from mjdrive.transient.stepping import redo_cost

    dt, h_s, interval = 0.0005 / 19, 0.0005 / 76, 0.0005
    wp = {"loop": 12160.0, "verification": 170240.0, "window_rk4": 158080.0, "time_step_s": dt, "shadow_s": h_s,
          "output_interval_s": interval, "stiffest_hz": 22629.6, "mujoco_converged": 632320.0,
          "mujoco_converged_s": h_s}
    h = interval / 96  # 0.199 dt, a whole number of steps per sample
    shadow = interval / 384  # a quarter of it (below 2 / omega_max)
    expected = (12160.0 + 12160.0) * dt / h + 158080.0 * h_s / shadow
    assert redo_cost(wp, 0.199) == pytest.approx(expected) and expected > wp["mujoco_converged"]
    step, why = _converged_redo({"scheme": "linear-local", "whole_process": wp, "reference_run": False}, 0.199)
    assert step == h_s and "converged stepping" in why
    assert _converged_redo({"scheme": "linear-local", "whole_process": wp, "reference_run": False}, 0.9) is None
    assert _converged_redo({"scheme": "rk4", "whole_process": {}, "reference_run": False}, 0.199) is None


def test_a_gear_runs_converged_stepping_stays_where_its_half_step_check_holds():
    """MuJoCo's converged stepping on a run with gear excitation is at most omega h = ``GEAR_CONVERGED_WH`` at the
    stiffest mode, before the search and for a probed scheme whose windows' step would be 2 / omega_max: on the excited
    NREL grid fault RK4 at omega h = 1.97 stated 3.99e-3 by its half-step check while its error over the run was
    6.8e-3 (``stepping.GEAR_CONVERGED_WH``). A finer windows' step of the choice stands; a run without gear excitation
    keeps 2 / omega_max."""
    from types import SimpleNamespace

    from mjdrive.transient.stepping import GEAR_CONVERGED_WH, WholeProcess
    from mjdrive.transient.verify import reference_step

    interval, stiffest = 0.0005, 22629.6  # the excited NREL grid fault's output interval and stiffest mode
    wmax = 2 * np.pi * stiffest
    wp = object.__new__(WholeProcess)
    wp.band, wp.stiffest_hz, wp.long = SimpleNamespace(output_interval=interval, wmax=wmax), stiffest, True
    wp.h_ref = reference_step(interval, interval, stiffest)
    assert wmax * wp.h_ref == pytest.approx(1.97, abs=0.01)
    coarse = SimpleNamespace(dt=interval / 5)  # its windows' step: 2 / omega_max
    for choice in (None, coarse):
        h = wp.converged_step(choice)
        n = interval / h
        assert wmax * h <= GEAR_CONVERGED_WH and wmax * h > 0.95 * GEAR_CONVERGED_WH and n == pytest.approx(round(n))
    fine = SimpleNamespace(dt=interval / 19)  # linear-local at 2.63e-5 s: its windows at 6.58e-6 s
    assert wp.converged_step(fine) == pytest.approx(interval / 76)
    wp.long = False
    assert wp.converged_step(coarse) == wp.converged_step(None) == wp.h_ref


def test_a_redo_carries_its_whole_process_prediction_so_that_its_next_failure_is_priced(tmp_path, monkeypatch):
    """A redo's scheme or step, named by ``run.run_case`` (``prepare(..., priced=True)``), keeps its choice and records
    its whole-process prediction against MuJoCo's converged stepping, so that a failed window of it weighs that
    stepping against its next smaller step (``run._converged_redo``, stubbed here: the flag's wiring is what is
    tested, on the smaller-step redo this pair takes). Before, only the first choice had one: on the excited NREL grid
    fault linear-local, named after generalized-alpha's failed window, stepped down to 1.152e-6 s until the redos ran
    out (686 CPU-s, unverified). ``prepare`` without the flag (a scheme the user names) records none, as before."""
    import importlib

    from mjdrive.transient.run import prepare, run_case

    model, case, cdir = _backlash_pair(tmp_path)
    named = case.with_options(integrator="linear-local")
    p = prepare(model, named, cdir, priced=True)
    wp = p.step.whole_process
    assert p.step.integrator == "linear-local" and not p.step.reference_run
    assert wp["chosen"] == "linear-local" and wp["compared"] is False
    assert wp["why"].startswith("a redo's scheme and step, kept as named (its next failed window weighs them): predicted")
    assert wp["mujoco_converged"] > 0 and wp["loop"] > 0 and "window_rk4" in wp
    assert prepare(model, named, cdir).step.whole_process == {}
    # the wiring: the first attempt's window made to fail, the redo's preparation is priced and records it
    run_mod = importlib.import_module("mjdrive.transient.run")
    seen = _first_window_fails(monkeypatch, 0.08)
    monkeypatch.setattr(run_mod, "_converged_redo", lambda choice, ratio: None)  # the same scheme's smaller step
    r = run_case(model, case, case_dir=cdir, out_dir=tmp_path / "redo")
    rec = json.loads((tmp_path / "redo" / "run.json").read_text())
    redone = rec["verification"]["redone"]
    assert seen == [False, True], seen
    assert len(redone) == 1 and rec["step_choice"]["whole_process"]["chosen"] == rec["integrator"], redone
    # the path this pair takes: linear-local first, its smaller step redone (a named escalation: the next test)
    assert redone[0]["scheme"] == rec["integrator"] == "linear-local" and "x the step" in redone[0]["next"], redone
    assert "chosen over" not in r.verification.summary()  # a redo kept as named was not compared
    # a converged redo is not offered at a step whose RK4 run already failed its window
    assert run_mod._stepped_finer(1e-5, [{"scheme": "rk4", "time_step_s": 1e-5}])
    assert not run_mod._stepped_finer(1e-5, [{"scheme": "rk4", "time_step_s": 2e-5}, {"scheme": "linear-local",
                                                                                    "time_step_s": 5e-6}])
