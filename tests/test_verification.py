"""Shadow windows (mjdrive.transient.verify): a finished run checked against MuJoCo's own converged stepping (RK4
below the stiffest mode's limit) restarted from the run's states, by the element-scaled in-band error."""

import json

import numpy as np
import pytest
from conftest import model_path

from mjdrive.transient import run
from mjdrive.transient.verify import VerificationError, load_events, mandatory_windows

MODEL = model_path("seed_two_stage_gearbox")
CASE = model_path("seed_two_stage_gearbox").parent / "cases" / "seed_grid_fault.yaml"  # fault at 0.5 s, 1 s long


def test_a_passing_run_lists_every_window_and_states_the_largest(tmp_path):
    r = run(MODEL, CASE, tmp_path / "run")
    rec = json.loads((tmp_path / "run" / "run.json").read_text())
    v = rec["verification"]
    assert r.status == rec["status"] == "completed" and v["enabled"]
    windows = v["windows"]
    assert len(windows) == len(r.verification.windows) >= 2
    assert {w["why"] for w in windows} >= {"start", "load change"}
    assert next(w for w in windows if w["why"] == "start")["start_s"] == 0.0  # the loads applied to the start state
    fault = next(w for w in windows if w["why"] == "load change")
    assert fault["start_s"] <= 0.5 < fault["start_s"] + fault["length_s"]  # the grid fault's start detected
    # the run's end: its own window, or inside the fault's, which lasts the in-band modes' memory after it
    end = max(windows, key=lambda w: w["start_s"] + w["length_s"])
    assert abs(end["start_s"] + end["length_s"] - rec["time_reached_s"]) < 1e-9
    errors = [w["error"] for w in windows]
    assert all(0 <= e <= v["bound"] for e in errors)
    assert rec["response_error"]["stated"] == max(errors) == v["max_error"] and rec["response_error"]["verified"]
    assert rec["response_error"]["probe"] == r.step.measured["response_error"]
    assert v["cpu_s"] > 0 and v["cpu_share"] == pytest.approx(v["cpu_s"] / rec["cpu_s"])


def test_a_too_large_unchecked_step_fails_naming_the_window(tmp_path):
    # the implicit midpoint rule at 2.5e-4 s: omega h = 2.4 at the 1500 Hz band edge, stable but far from accurate
    # the fault's window spans it (20 Hz, 2 periods: 0.1 s) and a window after it; MuJoCo's own equations: no memory
    # window (``verify.change_memory``)
    with pytest.raises(VerificationError, match=r"shadow window \[0\.497, 0\.63\] s \(load change\).*> the bound 0\.01") as e:
        run(MODEL, CASE, tmp_path / "bad", integrator="midpoint", time_step=2.5e-4, unchecked=True)
    assert e.value.window.error > 0.01 and e.value.window.worst_channel.startswith("mesh/")
    rec = json.loads((tmp_path / "bad" / "run.json").read_text())  # the files are written, claiming nothing more
    assert rec["status"] == "unverified" and "0.497" in rec["message"]
    assert rec["response_error"]["stated"] == max(w["error"] for w in rec["verification"]["windows"]) > 0.01


def test_verification_can_be_turned_off_and_run_json_says_so(tmp_path):
    r = run(MODEL, CASE, tmp_path / "off", verify=False)
    rec = json.loads((tmp_path / "off" / "run.json").read_text())
    assert r.status == "completed" and rec["verification"]["enabled"] is False and "turned off" in rec["verification"]["note"]
    stated = rec["response_error"]
    assert stated["stated"] == stated["probe"] == r.step.measured["response_error"] and stated["verified"] is False


def test_load_events_are_the_onsets_of_large_changes():
    steady = lambda t: np.ones((len(t), 3))  # noqa: E731
    assert load_events(steady, 2.0, 0.05) == []

    def fault(t):  # a slow ramp, then an oscillating fault at 0.8 s and a step at 1.5 s
        f = np.zeros((len(t), 2))
        f[:, 0] = 10 * t + np.where((t > 0.8) & (t < 0.9), 1e4 * np.sin(2 * np.pi * 20 * (t - 0.8)), 0.0)
        f[:, 1] = np.where(t > 1.5, 100.0, 0.0)  # a step of the size of the fault's change per instant
        return f

    ev = load_events(fault, 2.0, 0.05)
    assert len(ev) == 2 and abs(ev[0] - 0.8) < 1e-3 and abs(ev[1] - 1.5) < 1e-3


def test_a_load_change_longer_than_a_window_lies_inside_one_window():
    """A window restarts from the run's state, so it sees only the error made inside it: a 5 Hz grid fault of 2
    periods (0.4 s) on NREL at 100 Hz (windows of 0.1 s) drifted to 2.4e-3 against RK4 by the fault's end while its
    windows stated 1.58e-3 (``benchmarks.contract_audit long``). The load change's window now spans the change and a
    window after it; a step keeps one window; a change longer than MAX_CHANGE_WINDOWS windows is capped there."""
    fs, length = 2000.0, 0.1

    def fault(t):  # 5 Hz, 2 periods from 0.1 s, decaying over 0.2 s
        tau = t - 0.1
        on = (tau >= 0) & (tau <= 0.4)
        return np.where(on, -1.5e5 * np.exp(-np.clip(tau, 0, None) / 0.2) * np.sin(2 * np.pi * 5 * tau), 0.0)[:, None]

    ws = mandatory_windows(fault, 0.8, fs, length)
    assert [w[1] for w in ws] == ["start", "load change", "end"]
    k, _, n = ws[1]
    assert k / fs <= 0.1 and (k + n) / fs >= 0.5 + length  # the whole fault and a window after it
    assert ws[0][2] == ws[2][2] == round(length * fs) and ws[2][0] + ws[2][2] == round(0.8 * fs)

    step = lambda t: np.where(t > 0.3, 100.0, 0.0)[:, None]  # noqa: E731
    (_, _, n0), (k1, why, n1), _ = mandatory_windows(step, 0.8, fs, length)
    assert why == "load change" and abs(k1 / fs - 0.29) < 1e-3 and n1 == round(length * fs) + round(0.1 * length * fs)

    from mjdrive.transient.verify import MAX_CHANGE_WINDOWS

    # 8.5 periods of 3 Hz from 0.1 s (2.83 s of continuous change)
    wave = lambda t: np.where((t > 0.1) & (t < 0.1 + 8.5 / 3), np.sin(2 * np.pi * 3 * (t - 0.1)), 0.0)[:, None]  # noqa: E731
    k, _, n = mandatory_windows(wave, 3.0, fs, length)[1]
    assert n == round((MAX_CHANGE_WINDOWS + 1.1) * length * fs)


def test_the_largest_load_changes_window_lasts_the_modes_memory_after_it():
    """A drift of the equations that outlasts a short window (the 1.5 kHz NREL grid fault, ``benchmarks.contract_audit
    b1500_long``: its load change's window of 0.147 s read 2.8e-4, the run drifted to 1.3e-3 against RK4 by 0.45 s)
    must lie inside a window: the largest change's lasts the in-band modes' memory after it, at most
    MEMORY_WINDOW_MAX_S, ending by the run's end; a smaller change keeps its short window."""
    from mjdrive.transient.verify import MEMORY_WINDOW_MAX_S

    fs, length = 2000.0, 0.02

    def two(t):  # a step of 100 at 0.3 s, a smaller one of 30 at 1.6 s
        return (np.where(t > 0.3, 100.0, 0.0) + np.where(t > 1.6, 30.0, 0.0))[:, None]

    short = mandatory_windows(two, 2.0, fs, length)
    assert [w[1] for w in short] == ["start", "load change", "load change", "end"]
    ws = mandatory_windows(two, 2.0, fs, length, memory_s=0.5)
    (k1, n1), (k2, n2) = ws[1][::2], ws[2][::2]
    assert abs(k1 / fs - 0.298) < 1e-3 and abs((k1 + n1) / fs - 0.8) < 2e-3  # the step and 0.5 s after it
    assert (k2, n2) == short[2][::2]  # the smaller change: its short window
    k, _, n = mandatory_windows(two, 2.0, fs, length, memory_s=80.0)[1]  # a long memory: capped
    assert abs((k + n) / fs - (0.3 + MEMORY_WINDOW_MAX_S)) < 2e-3
    k, _, n = mandatory_windows(two, 0.9, fs, length, memory_s=5.0)[1]  # ... and by the run's end
    assert k + n == round(0.9 * fs)


def test_only_the_linearised_equations_without_the_speed_terms_take_the_memory_window():
    """The memory window is for a residual of the linearised equations against MuJoCo's that no smaller step refines:
    the frozen map's, whose velocity terms are the start speed's. The followed maps take the speed change's velocity
    and acceleration terms (``angle_follow.SpinSpeedTerms``; the 14 audit variants pass without the window), and a
    scheme stepping MuJoCo's own equations has only its step error, bounded a priori over the memory (the accumulated
    phase): their largest change keeps a short window; a gear run keeps the memory (its windows all last it)."""
    from mjdrive.transient import schemes
    from mjdrive.transient.verify import change_memory

    assert change_memory(schemes.get("linear", 1.0), False, 0.7) == 0.7
    for name in ("linear-followed", "linear-gauss", "linear-gauss-exp", "linear-local", "rk4", "implicitfast",
                 "midpoint"):
        assert change_memory(schemes.get(name, 1.0), False, 0.7) == 0.0, name
        assert change_memory(schemes.get(name, 1.0), True, 0.7) == 0.7, name


def test_a_second_load_change_near_the_end_keeps_its_own_window():
    """A change of 0.2 s from 0.56 s in a 0.8 s run (windows of 0.1 s) has its window moved back to end at the run's
    end (from 0.49 s); an earlier change, half a period of 20 Hz at 0.43 s, has its window from 0.42 s. The two are
    changes in their own right (0.105 s apart): the second once lost its window to the first's ([0.42, 0.555] s), and
    the end window ([0.7, 0.8] s) does not hold its onset: no window saw it."""
    fs, length = 2000.0, 0.1

    def burst(t, t0, t1):
        return np.where((t > t0) & (t < t1), 50.0 * np.sin(2 * np.pi * 20 * (t - t0)), 0.0)

    def loads(t):
        return (burst(t, 0.43, 0.455) + burst(t, 0.56, 0.76))[:, None]

    ws = mandatory_windows(loads, 0.8, fs, length)
    changes = [(k / fs, (k + n) / fs) for k, why, n in ws if why == "load change"]
    assert any(a <= 0.56 and b >= 0.76 for a, b in changes), ws  # the second change inside a window of its own
    assert any(a <= 0.43 and b >= 0.455 for a, b in changes), ws


def test_a_chosen_run_whose_window_fails_is_redone_at_a_smaller_step(tmp_path, monkeypatch):
    """The tool's own choice of scheme and step: a failed shadow window redoes the run — a stepped scheme at a step cut
    by sqrt(bound / 2 / error) (clipped to 0.1..0.5), the exact linear map (no step error) as the map that follows
    the carrier angles — recorded in run.json; a step the user gave is not redone (the test above)."""
    import importlib

    from mjdrive.transient.verify import Window

    run_mod = importlib.import_module("mjdrive.transient.run")  # the module (the package exports the function run)

    calls = {"n": 0}
    check = run_mod.check

    def first_fails(v):
        calls["n"] += 1
        if calls["n"] == 1:  # the first attempt's largest window made 8x the bound
            w = Window(0.5, 0.03, "load change", 8 * v.bound, "mesh/hs_mesh/force_N", 0.0)
            raise VerificationError("verification failed (made to fail by the test)", v, w)
        check(v)

    monkeypatch.setattr(run_mod, "check", first_fails)
    r = run(MODEL, CASE, tmp_path / "run")
    rec = json.loads((tmp_path / "run" / "run.json").read_text())
    first, *escalated = rec["verification"]["redone"]
    assert calls["n"] == 2 and r.status == rec["status"] == "completed"
    assert first["error"] == pytest.approx(8 * rec["verification"]["bound"])
    if first["scheme"] == "linear":  # the exact map has no step error: the redo follows the carrier angles
        followed = "the cheaper of linear-followed and linear-gauss"
        assert first["next"] == f"{followed} at its chosen step"
        # the Gauss rule (order 4) passes the accumulated phase of the 1466 Hz mode at a step the trapezoidal rule
        # cannot take (below 1 / omega_max), so the redo takes it; were neither to pass, the next scheme, up to RK4
        assert not escalated and rec["integrator"] == "linear-gauss", escalated
        assert "carrier angles followed" in rec["time_step_choice"]
    else:  # a stepped scheme: the same scheme at a quarter of the step (sqrt(0.5 / 8))
        assert first["next"] == f"{first['scheme']} at 0.25 x the step" and rec["integrator"] == first["scheme"]
        assert rec["time_step_s"] <= 0.25 * first["time_step_s"] * (1 + 1e-9)


def _lightly_damped_case(tmp_path):
    """The seed grid fault with light damping (2 per mille at 1500 Hz, no mesh damping): the 1466 Hz mode rings with
    zeta 9.8e-4, a memory of 0.11 s."""
    import yaml

    case = yaml.safe_load(CASE.read_text())
    case["damping"] = {"modal_ratio": 0.001, "at_hz": 1500.0}
    p = tmp_path / "lightly_damped.yaml"
    p.write_text(yaml.safe_dump(case))
    return p


def _slow_carrier_case(tmp_path, rpm):
    """Lin & Parker (rigid) with its carrier held at ``rpm`` under a ground-fixed 2000 N side force on it: the
    planets' shares follow the carrier angle (the turning coefficients, refreshed as the carrier turns)."""
    import yaml

    case = yaml.safe_load(CASE.read_text())
    case.update(level="rigid", duration=0.08, output_rate_hz=2000, bandwidth_hz=1500)
    case["generator"]["torque_signal"] = {"constant": -5.0}
    case["loads"] = [{"component": "carrier", "force": [{"constant": 2000.0}, None, None]}]
    case["initial"] = {"component": "@input", "speed_rpm": rpm}
    case["rotor"] = {"component": "@input", "speed_rpm": rpm}
    p = tmp_path / f"slow_{rpm:g}.yaml"
    p.write_text(yaml.safe_dump(case))
    return p


def test_a_lightly_damped_modes_phase_drift_is_refused_a_priori(tmp_path):
    """The trapezoidal rule (the map with the angles followed) at the step the per-mode (0.5 %) and 20 ms response
    bounds took before: the 1466 Hz mode's 0.44 % frequency error reaches 2 pi f delta / (e 2 pi f zeta) = 1.65 of its
    ring's amplitude at its memory's end, and the run does drift: 1.9e-2 of an element's swing against RK4 over the
    run, while the response probe read 7e-4. The step choice now refuses that step (given by the user: a named error)
    and takes one whose accumulated phase is within the bound; its run reads 5.2e-4 against the same RK4."""
    import pyarrow.parquet as pq

    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model
    from mjdrive.transient.probes import element_error
    from mjdrive.transient.run import RunError, prepare
    from mjdrive.transient.stepping import accumulated_phase

    path = _lightly_damped_case(tmp_path)
    case, cdir = load_case(path)
    p = prepare(load_model(MODEL), case.with_options(integrator="linear-followed"), cdir)
    m = p.step.measured
    refused = next(x for x in p.step.tried if "accumulates a phase error" in x["failed"])
    old = refused["time_step_s"]  # the former choice (it passed the per-mode and the response probes)
    assert old == pytest.approx(2.5e-5) and "1466 Hz mode" in refused["failed"]
    assert m["phase_error_over_memory"] <= m["a_priori_error"] <= 0.01 and p.step.dt < old / 4
    with pytest.raises(RunError, match="accumulates a phase error"):  # the old step, given: refused
        prepare(load_model(MODEL), case.with_options(integrator="linear-followed", time_step=old), cdir)
    # the drift is real: the old step run unchecked against RK4 well inside its stability limit, over the whole run
    assert accumulated_phase([{"frequency_hz": 1465.8, "damping_ratio": 9.77e-4, "frequency_error": 4.38e-3}],
                             case.duration)["phase_error_over_memory"] == pytest.approx(4.48 / np.e, rel=1e-2)
    run(MODEL, path, tmp_path / "old", integrator="linear-followed", time_step=old, unchecked=True, verify=False)
    run(MODEL, path, tmp_path / "rk4", integrator="rk4", time_step=1e-5, unchecked=True, verify=False)
    a, b = (pq.read_table(tmp_path / d / "timeseries.parquet") for d in ("old", "rk4"))
    names = [n for n in a.column_names if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]
    t = a.column("time_s").to_numpy()
    Y, Yr = (np.column_stack([x.column(n).to_numpy() for n in names]) for x in (a, b))
    assert element_error(t, Y, t, Yr, names, case.bandwidth_hz)[0] > 0.01
@pytest.mark.parametrize("rpm", [1.0, 60.0])
def test_a_shadow_at_the_runs_own_step_reproduces_the_run(tmp_path, monkeypatch, rpm):
    """The shadow's stepping is the run's: at the run's own step (RK4, the run's coefficients refreshed every step)
    a window restarted from the run's states reproduces the run to roundoff, the carrier slow or fast. Before the
    fix the shadow refreshed the turning coefficients only every 2e-4 rad of carrier angle (``REFRESH_ANGLE_RAD``,
    no cap in steps): at 1 rpm every 381 steps, a lag the run (refreshed every step) does not have; the acceptance
    case of issue 26 read 0.0163 in its end window [15.7, 16] s, where the rotor stops, at any step."""
    import importlib

    verify_mod = importlib.import_module("mjdrive.transient.verify")
    h = 5e-6
    monkeypatch.setattr(verify_mod, "reference_step", lambda h_run, interval, stiffest: h_run)
    model = model_path("lin_parker_1999_n4")
    r = run(model, _slow_carrier_case(tmp_path, rpm), tmp_path / "run", integrator="rk4", time_step=h,
            refresh_every=1)
    assert r.status == "completed" and r.step.dt == h
    assert r.verification.windows and max(w.error for w in r.verification.windows) < 1e-9


def _above_band_case(tmp_path, in_band_nm: float = 5.0, output_rate_hz: float = 500.0, name: str = "above_band"):
    """Lin & Parker (rigid), the carrier at 60 rpm, 200 Hz band, output at 500 Hz, the output torque with a 650 Hz
    ripple (a mesh-frequency stand-in): 650 Hz sampled at 500 Hz folds to 150 Hz, inside the band; and an in-band
    40 Hz torque of ``in_band_nm`` (without it the meshes swing 0.0066 N in band over the run against 75 N of the
    folded ripple on the samples)."""
    import yaml

    case = yaml.safe_load((MODEL.parent / "cases" / "carrier_spin_60rpm.yaml").read_text())
    case.update(duration=0.2, output_rate_hz=output_rate_hz, bandwidth_hz=200, level="rigid",
                damping={"modal_ratio": 0.02, "at_hz": 1500})
    torque = [{"constant": -24.07}, {"sine": {"amplitude": 5.0, "frequency_hz": 650.0}}]
    if in_band_nm:
        torque.append({"sine": {"amplitude": in_band_nm, "frequency_hz": 40.0}})
    case["generator"]["torque_signal"] = {"sum": torque}
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(case))
    return p


def test_a_window_judges_the_band_not_what_the_output_sampling_folds_into_it(tmp_path):
    """Both sides of a window are low-passed at a rate that resolves the model's modes (the shadow at every RK4 step,
    the run stepped again by its own scheme from its sample at every step, ``verify.replay``), not at the output's:
    there the response above the band, which a step that resolves the band gets wrong in phase, folds into the band.
    The start window of the 600 s fatigue case read 0.0373 (8e-4 s) and 0.0200 (4e-4 s), first order in h, where the
    Gauss rule is h^4; here, before the fix, the start window read 0.083 at 4e-4 s and 0.035 at 2e-4 s (2.4x per
    halving); then it fell at the rule's order (1.7e-3 and 5.5e-5, scaled by the output samples' swings, which the
    folded ripple inflated 1e4-fold: ``test_aliased_output_samples_do_not_inflate_the_swings``). With the in-band
    swings (``verify.run_swings``) and a 40 Hz torque that makes the elements swing in band: 2.56e-3 and 3.98e-4, 6.4x
    per halving (the in-band forced response, which the loads' treatment within a step takes at a lower order)."""
    case = _above_band_case(tmp_path)
    model = model_path("lin_parker_1999_n4")
    start = {}
    for h in (4e-4, 2e-4):
        r = run(model, case, tmp_path / f"h{h:g}", integrator="linear-gauss", time_step=h, unchecked=True)
        assert r.status == "completed"
        ws = r.verification.windows
        first = next(w for w in ws if w.why.startswith("start"))  # "start + load change": the ripple never stops
        assert first.replay_error == 0.0  # the replay from the run's first sample is the run
        assert all(w.replay_error < 1e-6 for w in ws)  # and from a later one, to round-off (refresh timing)
        start[h] = first.error
    assert start[4e-4] < 5e-3 and start[2e-4] < 1e-3
    assert start[4e-4] / start[2e-4] > 4.0  # faster than the folded samples' 2.4x per halving


def test_a_replay_that_reads_not_a_number_at_a_sample_fails_its_window(tmp_path, monkeypatch):
    """The replay gap (|run - its replay| at the run's samples, added to a window's error) took ``np.nanmax``: a sample
    the replay left as not a number was skipped, and a window whose replay never matched the run there passed with
    the gap of the other samples. Now it is an infinite gap (``verify.replay_gap``): the run fails naming the window.
    The same run with the replay untouched passes (``test_a_window_judges_the_band_not_what_the_output_sampling_folds
    _into_it``: start window 2.56e-3, replay gap 0)."""
    import importlib

    verify_mod = importlib.import_module("mjdrive.transient.verify")
    assert np.array_equal(verify_mod.replay_gap(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([[1.5, 2.0], [3.0, 3.0]])),
                          [0.5, 1.0])
    assert verify_mod.replay_gap(np.zeros((3, 2)), np.array([[0, 0], [np.nan, 0], [0, 1e-3]])).tolist() == [np.inf, 1e-3]
    original = verify_mod.replay

    def one_sample_lost(*args, **kwargs):
        t, Y, at_samples = original(*args, **kwargs)
        at_samples = at_samples.copy()
        at_samples[len(at_samples) // 2, 0] = np.nan
        return t, Y, at_samples

    monkeypatch.setattr(verify_mod, "replay", one_sample_lost)
    with pytest.raises(VerificationError, match=r"shadow window \[0, 0\.2\] s \(start") as e:
        run(model_path("lin_parker_1999_n4"), _above_band_case(tmp_path), tmp_path / "run", integrator="linear-gauss",
            time_step=4e-4, unchecked=True)
    assert e.value.window.replay_error == np.inf and e.value.window.error == np.inf
    assert e.value.window.worst_channel == "(the run's replay was not a number at a sample)", e.value.window


def test_aliased_output_samples_do_not_inflate_the_swings(tmp_path):
    """Issue 24's aliased swings: each element's error is scaled by its in-band swing over the whole run. Taken from
    the run's output samples (500 Hz, low-passed at the 200 Hz band edge), a 650 Hz torque ripple folds to 150 Hz and
    the meshes seemed to swing 74 N where in band they swing 1.3 N (a 0.1 N m torque at 40 Hz; MuJoCo's RK4 at 40 kHz
    output, low-passed): the windows stated 1.76e-3 for a start window whose in-band error is 0.100 of the true swing. Now the windows' swings
    (``verify.run_swings``: the shadow's in-band range over the windows, or the samples' swing less twice what they
    fold in) are within the true one, and the run fails naming its start window, stating at least its true error."""
    from mjdrive.transient import load_run
    from mjdrive.transient.probes import ZERO_SWING, element_swings, force_elements, lowpass

    model = model_path("lin_parker_1999_n4")
    with pytest.raises(VerificationError, match=r"shadow window \[0, 0\.2\] s \(start") as e:
        run(model, _above_band_case(tmp_path, 0.1), tmp_path / "run", integrator="linear-gauss", time_step=4e-4,
            unchecked=True)
    v, w = e.value.verification, e.value.window
    from mjdrive.transient.probes import element_scaled  # the windows' scaling of their deviations (after the fix)

    resolved = _above_band_case(tmp_path, 0.1, 40000.0, "resolved")
    rk4 = run(model, resolved, tmp_path / "rk4", integrator="rk4", time_step=2.5e-5, unchecked=True, verify=False)
    assert rk4.status == "completed"
    _, ch = load_run(tmp_path / "rk4")
    _, ch_run = load_run(tmp_path / "run")
    names = [n for c in force_elements(list(ch)).values() for n in (list(ch)[k] for k in c)]
    names = [n for n in ch if n in set(names)]  # the recorder's order, the windows' columns
    assert len(names) == len(w.sides.dev)
    inner = slice(int(2 / 200 * 40000), -int(2 / 200 * 40000))  # the metric's span: the low-pass's ends left out
    true = element_swings(lowpass(np.column_stack([ch[n] for n in names]), 40000.0, 200.0)[inner], names)
    sampled = element_swings(lowpass(np.column_stack([ch_run[n] for n in names]), 500.0, 200.0)[5:-5], names)
    assert max(sampled[el] / true[el] for el in true if true[el] > 1e-3) > 30  # the folded ripple on the samples
    level = max(float(np.abs(ch_run[n]).max()) for n in names)
    judged = [el for el in v.swings if true[el] > ZERO_SWING * level]  # the metric's numerical zeros skipped (the
    assert len(judged) >= 4, judged  # balanced sun bearing: 4e-10 N); the meshes and planet bearings judged
    for el in judged:  # every swing the windows took is within the true in-band one (their RK4's own)
        d = v.swings[el]
        assert d["in_band"] <= 1.05 * true[el] + 1e-6 * d["output_samples"], el
    truly, before = (element_scaled(w.sides.dev, names, sw, level)[0] for sw in (true, sampled))
    # the old scale passed it (1.76e-3); now the run fails, stating the true error (0.1003; RK4's own step: 1e-3)
    assert before < 1e-2 < truly <= (w.error + v.accumulated) * (1 + 1e-3)


def test_a_decimated_side_reads_the_full_rate_error_and_holds_a_fraction_of_the_samples():
    """`probes.Decimated` (a long window's sides streamed through one causal anti-alias filter, 36x the band edge,
    kept at 160x it or more, its delay taken off): with both sides decimated at one rate, a run differing from its
    reference by a small in-band term, both ringing 300x that at 710 Hz at the start (the fatigue case's) and carrying
    an 11.3 kHz mode, reads the full-rate element-scaled error to 1e-3, pushed in chunks, holding a quarter of the
    samples; one side filtered against one that is not, or the two filtered at different rates, read more where a mode
    rings at the start (the reason ``held_decimated`` asks one rate of both sides)."""
    from mjdrive.transient.probes import Decimated, element_error, held_decimated

    fs, band = 72000.0, 100.0
    t = np.arange(int(0.5 * fs) + 1) / fs
    base = (np.sin(2 * np.pi * 13 * t) + 0.3 * np.sin(2 * np.pi * 87 * t + 1)
            + 300 * np.exp(-t / 0.02) * np.sin(2 * np.pi * 710 * t) + 30 * np.sin(2 * np.pi * 11300 * t))
    names = ["bearing/b/Fx_N", "bearing/b/Fy_N"]
    ref = np.column_stack([base, 0.5 * base])
    runs = ref + np.column_stack([1e-3 * np.sin(2 * np.pi * 40 * t), 2e-3 * np.sin(2 * np.pi * 60 * t + 0.3)])
    swings = {"bearing/b": 2.6}
    full, _ = element_error(t, runs, t, ref, names, band, swings=swings)
    assert full == pytest.approx(2e-3 / (1 + 0.6 ** 8) / 2.6, rel=1e-2)  # 60 Hz through the band's zero-phase filter

    def decimated(Y, every=1):
        d = Decimated(fs / every, band, 0.0)
        for i in range(0, len(Y), 4000):
            d.push(Y[i:i + 4000])
        return d, d.result()

    d, reference = decimated(ref)
    assert d.D == 4 and abs(len(reference[0]) - len(t) / 4) < 10 and abs(reference[0][0]) < 0.5 / fs
    _, side = decimated(runs)
    both, _ = element_error(*side, *reference, names, band, swings=swings)
    assert both == pytest.approx(full, rel=1e-3)
    mixed, _ = element_error(t, runs, *reference, names, band, swings=swings)
    _, slower = decimated(runs[::2], 2)  # the run side filtered at 36 kHz
    apart, _ = element_error(*slower, *reference, names, band, swings=swings)
    assert mixed > 1.5 * full and apart > 1.5 * full  # why held_decimated asks one rate of both sides
    kept = Decimated(fs, band, 0.0, decimate=False)
    kept.push(ref)
    assert kept.D == 1 and np.array_equal(kept.result()[1], ref)  # a short side: every sample, as it was
    assert not held_decimated(7200, 183, (fs, fs), band) and held_decimated(258_000, 183, (fs, fs), band)
    assert not held_decimated(258_000, 183, (fs, 42000.0), band)  # sides at two rates: both kept whole


def test_a_load_changes_window_judges_its_onset():
    """A window judges nothing in its first 2 / band (the low-pass's end, ``probes.element_error``), so a load change's
    window starts at least that and a sample before the onset (``verify.onset_lead``). With a tenth of a window alone
    the seed grid fault at a 300 Hz band (windows of 33.5 ms) began judging 3.3 ms after the fault's onset, where the
    trapezoidal followed map differs most from RK4: it stated 4.5e-4 against 2.40e-3 read over the run."""
    from mjdrive.transient.verify import onset_lead, window_length

    fs, band = 2000.0, 300.0
    length = window_length(band, fs, 1.0)
    step = lambda t: np.where(t > 0.5, 100.0, 0.0)[:, None]  # noqa: E731
    old = mandatory_windows(step, 1.0, fs, length)[1]
    new = mandatory_windows(step, 1.0, fs, length, lead_s=onset_lead(band, fs))[1]
    assert old[1] == new[1] == "load change"
    assert old[0] / fs + 2 / band > 0.5  # the old window judged from after the onset
    assert new[0] / fs + 2 / band < 0.5 and (new[0] + new[2]) / fs >= 0.5 + length  # the onset judged, a window after
    # where a tenth of a window is longer (NREL at 1.5 kHz: 2 ms against 1.5 ms), the windows do not move
    length = window_length(1500.0, 6000.0, 1.0)
    assert mandatory_windows(step, 1.0, 6000.0, length) == mandatory_windows(step, 1.0, 6000.0, length,
                                                                             lead_s=onset_lead(1500.0, 6000.0))


def test_the_windows_state_what_the_output_files_read_where_the_samples_fold(tmp_path):
    """The seed gearbox's grid fault at a 300 Hz band, 2 kHz output, the midpoint rule at 1.25e-4 s: compared sample by
    sample with MuJoCo's RK4 (both low-passed at the band edge, ``probes.element_error``) the output files read 3.8e-4
    where the windows state 1.13e-4 (docs/transient.md listed it as a window that understates at the fault's onset).
    It is the samples folding the modes above 1 kHz into the band: RK4's own 2 kHz samples read 7.75e-4 against its
    40 kHz ones, and the same run with an 8 kHz output reads its stated in-band error against those (1.12e-4, stated
    1.11e-4). The windows now state the output files' figure apart (``response_error.output_samples``: the run's
    samples against their shadow's at the same instants), within 10 % of what the files read, and warn that it exceeds
    the in-band error."""
    import yaml
    from mjdrive.transient import load_run
    from mjdrive.transient.probes import element_error

    case = yaml.safe_load(CASE.read_text())

    def case_at(rate: float):
        p = tmp_path / f"case_{rate:g}.yaml"
        p.write_text(yaml.safe_dump(dict(case, bandwidth_hz=300.0, output_rate_hz=rate)))
        return p

    runs = {tag: run(MODEL, case_at(rate), tmp_path / tag, integrator="midpoint", time_step=1.25e-4, unchecked=True)
            for tag, rate in (("run", 2000.0), ("run_8k", 8000.0))}
    for tag, rate in (("rk4", 2000.0), ("resolved", 40000.0)):
        run(MODEL, case_at(rate), tmp_path / tag, integrator="rk4", time_step=2.5e-5, unchecked=True, verify=False)

    def forces(tag):
        t, ch = load_run(tmp_path / tag)
        names = [k for k in ch if k.startswith(("mesh/", "bearing/")) and k.endswith("_N")]
        return t, np.column_stack([ch[k] for k in names]), names

    def stated(tag):
        r = json.loads((tmp_path / tag / "run.json").read_text())["response_error"]
        return r["stated"], r["output_samples"]

    t, Y, names = forces("run")
    files = element_error(t, Y, *forces("rk4")[:2], names, 300.0)[0]  # what comparing the files reads
    t8, Y8, _ = forces("run_8k")
    resolved = element_error(t8, Y8, *forces("resolved")[:2], names, 300.0)[0]
    (in_band, samples), (in_band_8k, _) = stated("run"), stated("run_8k")
    assert files > 2.5 * in_band  # the files fold: 3.8e-4 against 1.13e-4
    assert resolved <= 1.1 * in_band_8k  # in band the windows' claim holds (1.12e-4 against 1.11e-4)
    assert 0.9 * files <= samples <= 1.1 * files  # the files' figure, stated (3.78e-4)
    assert any("fold modes above the band" in w for w in runs["run"].warnings), runs["run"].warnings
