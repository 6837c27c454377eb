"""Excited meshes and dead bands as local piecewise-linear forces on the linear bulk (issue 24, item 5; scheme
``linear-local``, ``transient/local_forces.py``, ``angle_follow._steps``).

Reference: MuJoCo's own RK4 of the same excited model (the time loop's ``MeshExcitation`` hook, its dead bands as
MuJoCo's two-valued ``springlength``) at a step 2-5x below the local scheme's, on a spur pair (250 Hz mesh mode,
100 um backlash) spinning at 600 rpm with a varying mesh stiffness (mesh frequency 300 Hz) through a torque
reversal that opens the backlash and strikes the back flank."""

import json

import numpy as np
import yaml
from test_excitation import pair_data
from test_excitation_runs import B_UM, C, K

from mjdrive.description.case import load_case
from mjdrive.description.loader import parse_model
from mjdrive.transient import load_run
from mjdrive.transient.angle_follow import _wave_cover
from mjdrive.transient.probes import element_error, force_elements
from mjdrive.transient.run import run_case

FS = 5000.0  # output rate: one sample = 0.2 ms
FAULT = {"sum": [{"constant": 10.0}, {"grid_fault": {"start": 0.02, "frequency_hz": 20.0, "periods": 1, "peak": -40.0}}]}
MESH = {"stiffness": K, "damping": C, "backlash_um": B_UM, "variation": {"harmonics": [[0.2, 0.0]]}}


def _run(tmp_path, name, mesh, verify=True, **opts):
    case = {"name": name, "duration": 0.08, "output_rate_hz": FS, "bandwidth_hz": 1000,
            "initial": {"component": "pinion", "speed_rpm": 600.0},
            "inputs": [{"component": "pinion", "torque": FAULT}, {"component": "wheel", "torque": {"constant": 10.0}}]}
    case.update(opts)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(case))
    c, d = load_case(p)
    r = run_case(parse_model(pair_data(mesh)), c, case_dir=d, out_dir=tmp_path / name, unchecked="time_step" in opts,
                 verify=verify)
    assert r.status == "completed", r.message
    t, ch = load_run(tmp_path / name)
    out = tmp_path / name
    return t, ch, json.loads((out / "summary.json").read_text()), json.loads((out / "run.json").read_text())


def _forces(ch):
    names = [k for k in ch if k.startswith(("mesh/", "bearing/")) and k.endswith("_N")]
    return names, np.column_stack([ch[k] for k in names])


def test_local_forces_match_mujoco_rk4_and_locate_the_contact_events(tmp_path):
    """At 2e-5 s the local-force map's mesh and bearing forces are within 1e-2 of RK4's at 5e-6 s (element-scaled,
    in band at 1 kHz; measured 7.3e-4 with either swing, its shadow windows 6.3e-4), and every contact loss and regain
    (14) is the same change within one output sample of RK4's (measured: in the same sample)."""
    t, ch, s, rj = _run(tmp_path, "local", MESH, integrator="linear-local", time_step=2e-5)
    tr, chr_, sr, _ = _run(tmp_path, "rk4", MESH, verify=False, integrator="rk4", time_step=5e-6)
    assert rj["integrator"] == "linear-local"
    names, Y = _forces(ch)
    _, Yr = _forces(chr_)
    err, worst = element_error(t, Y, tr, Yr, names, 1000.0)
    groups = force_elements(names)  # the peak-to-peak swing variant (the metric being settled)
    p2p = {e: float(max(np.ptp(Yr[:, c]) for c in cs)) for e, cs in groups.items()}
    err_p2p, _ = element_error(t, Y, tr, Yr, names, 1000.0, swings=p2p)
    assert err <= 1e-2 and err_p2p <= 1e-2, (err, err_p2p, worst)
    ev, ev_ref = s["contact_events"], sr["contact_events"]
    assert sum(1 for e in ev_ref if e["to"] == 0) >= 2 and any(e["to"] == -1 for e in ev_ref)  # losses, back flank
    assert [(e["from"], e["to"]) for e in ev] == [(e["from"], e["to"]) for e in ev_ref]
    assert max(abs(a["time_s"] - b["time_s"]) for a, b in zip(ev, ev_ref)) <= 1.0 / FS + 1e-12
    v = rj["verification"]  # its own shadow windows, enforced
    assert v["enforced"] is True and v["max_error"] <= 1e-2


def test_the_chooser_brings_in_the_local_forces_for_a_backlash_run(tmp_path, monkeypatch):
    """Without a scheme or step given, the torque reversal on the standing pair (backlash, constant stiffness): the
    frozen map refuses the dead band (not linear), which brings in ``linear-local``; its step is then held to the
    accumulated phase of the 250 Hz mesh mode (zeta 0.02, which the reversal excites fully: its share 1), and the
    cheapest scheme passing every probe runs, its shadow windows enforced and passing. Asked for by name,
    ``linear-local`` runs with its step chosen and verified."""
    import importlib

    mesh = {"stiffness": K, "damping": C, "backlash_um": B_UM}
    # the scheme search itself: on this 80 ms case the whole-process comparison would take MuJoCo's converged stepping
    # (its mandatory windows and probe reference step as long as the run: tests/test_whole_process.py)
    monkeypatch.setattr(importlib.import_module("mjdrive.transient.stepping"), "WHOLE_PROCESS", False)
    _, ch, s, rj = _run(tmp_path, "chosen", mesh, initial={"component": "pinion", "speed_rpm": 0.0})
    tried = rj["step_choice"]["tried"]
    assert "not linear" in tried[0]["failed"] and tried[1]["scheme"] == "linear-local", tried
    assert any("accumulates a phase error" in x["failed"] and "share 1)" in x["failed"] for x in tried), tried
    assert rj["verification"]["enforced"] is True and rj["verification"]["max_error"] <= 1e-2
    _, _, _, rl = _run(tmp_path, "local", mesh, initial={"component": "pinion", "speed_rpm": 0.0},
                       integrator="linear-local")
    assert rl["integrator"] == "linear-local"
    assert rl["step_choice"]["measured"]["phase_error_over_memory"] <= 1e-2
    assert rl["verification"]["enforced"] is True and rl["verification"]["max_error"] <= 1e-2


def test_wave_cover_is_the_share_of_the_high_level():
    """The rectangular wave's share of high stiffness between two mesh angles (either direction, across cycles)."""
    assert _wave_cover(0.1, 0.3, 0.6) == 1.0
    assert abs(_wave_cover(0.5, 0.7, 0.6) - 0.5) < 1e-12
    assert abs(_wave_cover(0.7, 0.5, 0.6) - 0.5) < 1e-12
    assert abs(_wave_cover(0.0, 2.0, 0.6) - 0.6) < 1e-12
    assert _wave_cover(0.65, 0.65, 0.6) == 0.0


def test_mujoco_steppers_hold_the_wave_mean_over_the_step():
    """``excitation.wave_mean`` (what MuJoCo's steppers hold over a step, ``MeshExcitation.update(span=h)``) is the
    share of the high level times (hi - lo) plus lo, the same share as the local force's ``_wave_cover``."""
    from mjdrive.transient.excitation import wave_mean

    a, b = np.array([0.5, 0.7, 0.1, 0.0]), np.array([0.7, 0.5, 0.3, 2.0])
    f, lo, hi = np.full(4, 0.6), np.full(4, 0.8), np.full(4, 1.2)
    got = wave_mean(a, b, f, lo, hi)
    want = [0.8 + 0.4 * _wave_cover(x, y, 0.6) for x, y in zip(a, b)]
    assert np.allclose(got, want, rtol=0, atol=1e-12) and np.allclose(got, [1.0, 1.0, 1.2, 0.8 + 0.4 * 0.6])


def test_a_gear_runs_windows_cover_the_run_and_state_no_less_than_its_error(tmp_path):
    """The accuracy contract (issue 24): a shadow window restarts from the run's state, so it sees the error the run
    makes inside it, not the drift before it, and on a gear run (contact losses and regains, the mesh stiffness's
    parametric forcing) that drift is not in the a-priori accumulated-phase bound either. So a gear run's windows last
    its modes' memory (here the whole run: a given step has no probe to give it), and the error the run states is at
    least the error of the whole run against MuJoCo's RK4 at the windows' step, each element scaled by its in-band
    swing (measured: one window [0, 0.08] s, 7.31e-4 stated, 7.31e-4 over the run; before: windows [0, 0.02],
    [0.018, 0.038], [0.06, 0.08] s, 6.35e-4 stated against 7.31e-4)."""
    from mjdrive.transient.probes import lowpass

    t, ch, _, rj = _run(tmp_path, "local", MESH, integrator="linear-local", time_step=2e-5)
    v = rj["verification"]
    windows = sorted((w["start_s"], w["start_s"] + w["length_s"]) for w in v["windows"])
    assert windows[0][0] == 0.0 and abs(windows[-1][1] - t[-1]) < 1e-9, windows
    assert all(b[0] <= a[1] + 1e-12 for a, b in zip(windows, windows[1:])), windows  # no gap between windows
    h_ref = float(v["reference"].split()[2])  # "rk4 at H s"
    tr, chr_, _, _ = _run(tmp_path, "rk4", MESH, verify=False, integrator="rk4", time_step=h_ref)
    names, Y = _forces(ch)
    _, Yr = _forces(chr_)
    err, _ = element_error(t, Y, tr, Yr, names, 1000.0)  # the reference's in-band swing
    own = {e: float(max(np.ptp(lowpass(Y[:, c], FS, 1000.0), axis=0))) for e, c in force_elements(names).items()}
    err_own, _ = element_error(t, Y, tr, Yr, names, 1000.0, swings=own)  # the run's in-band swing (the windows')
    stated = rj["response_error"]["stated"]
    # the window's swing is the run's, the benchmarks' the reference's (in band both): 1.3e-5 apart here
    assert stated >= err_own * (1 - 1e-6) and stated >= err * (1 - 1e-4), (stated, err_own, err)
    assert stated <= 1e-2


def test_a_linear_local_redo_that_does_not_halve_the_error_moves_to_rk4(tmp_path, monkeypatch):
    """linear-local ``stalls`` (issue 24): a chosen run whose window fails is redone at a smaller step, and when that
    window's error is not below half the first one's, the run moves to MuJoCo's own RK4 of the excited model at its
    chosen step (on the excited NREL grid fault linear-local's windows over the run read 0.103 and 0.058 at 2.63e-5 and
    5.68e-6 s; before, it stepped on down). The first attempt's windows and every linear-local attempt's fail, made to
    by the test (8 times the bound, then 6 for the second linear-local): whichever scheme the chooser takes first (rk4:
    a failure moves it to linear-local; or linear-local itself), two linear-local attempts fail in a row and the second
    moves the run to rk4, which passes. The redo's price against MuJoCo's converged stepping is left out
    (``run._converged_redo``: on this pair it would take RK4 at once, before the stall the test is about)."""
    import importlib

    from mjdrive.transient.verify import VerificationError, Window

    run_mod = importlib.import_module("mjdrive.transient.run")  # the module (the package exports the function run)
    check, verify, schemes_run = run_mod.check, run_mod._verify, []

    def spied(p, *args):  # which scheme each attempt ran
        schemes_run.append(p.step.integrator)
        return verify(p, *args)

    def fails(v):
        local = schemes_run.count("linear-local")
        if len(schemes_run) == 1 or schemes_run[-1] == "linear-local":
            w = Window(0.0, 0.08, "start", (6.0 if local == 2 else 8.0) * v.bound, "mesh/pair/force_N", 0.0)
            raise VerificationError("verification failed (made to fail by the test)", v, w)
        check(v)

    monkeypatch.setattr(run_mod, "_verify", spied)
    monkeypatch.setattr(run_mod, "check", fails)
    monkeypatch.setattr(run_mod, "_converged_redo", lambda choice, ratio: None)
    mesh = {"stiffness": K, "damping": C, "backlash_um": B_UM}
    _, _, _, rj = _run(tmp_path, "stall", mesh, initial={"component": "pinion", "speed_rpm": 0.0})
    redone = rj["verification"]["redone"]
    stalled = [b for a, b in zip(redone, redone[1:]) if a["scheme"] == b["scheme"] == "linear-local"]
    assert stalled and stalled[0]["next"] == "rk4 at its chosen step", (redone, schemes_run)
    assert schemes_run[-3:] == ["linear-local", "linear-local", "rk4"], schemes_run
    assert rj["integrator"] == "rk4" and rj["verification"]["max_error"] <= 1e-2, redone


def test_a_local_force_equal_to_the_bulks_leaves_the_followed_map_unchanged_on_a_turning_stage():
    """The local tendons' start force is taken at the step's start angle (``angle_follow._steps``): on the toothed Lin &
    Parker stage at 600 rpm (its meshes turn with the carrier), with every mesh's local law set to the bulk's own
    (k = k_mean, no dead band), linear-local's map must step what the followed map steps. From a state with the
    translations displaced (2e-5 m, random), 0.04 s at 2e-5 s: the positions' largest difference, relative to the
    largest displacement from the rigid spin, is 1.28e-5 (9.97e-5, 2.83e-6 at 4e-5, 1e-5 s: the trapezoidal rule's
    and the solve's differences, falling faster than h^2). Before, the start deflection was read with the step end's
    rows of J, (J(phi + h phi') - J(phi)) (q0 + e) off: 5.13e-4 (1.08e-3, 2.56e-4 at 4e-5, 1e-5 s, first order)."""
    from benchmarks.local_wave_order import stage

    from mjdrive.transient.angle_follow import LOCAL_ITERATIONS, FollowingMap
    from mjdrive.transient.linear_map import LinearEquations, LinearMap
    from mjdrive.transient.local_forces import LocalForces

    cdt, loads, gears, q0, v0 = stage(600.0)
    lm = LinearEquations(cdt, q0, v0)
    local = LocalForces(gears)
    assert len(local) == 8 and not np.any(local.lo0) and not np.any(local.hi0)
    local.hA[:] = 0.0  # k(theta) = k_mean: the local law is the bulk's own
    trans = [i for i, lb in enumerate(cdt.dof_labels) if not lb.endswith(":spin")]
    dq = np.zeros(cdt.nv)
    dq[trans] = 2e-5 * np.random.default_rng(1).standard_normal(len(trans))
    h = 2e-5
    n = int(round(0.04 / h))
    t = h * np.arange(n + 1)
    F = loads(t)
    Q = {}
    for name, eq in (("followed", lm.following()), ("local", lm.with_local(local))):
        fm = FollowingMap(eq, h, LinearMap(eq, h))
        W, _ = fm.run(eq.to_w(q0 + dq, v0, 0.0), F, np.arange(n + 1), t)
        Q[name] = eq.physical(W, t)[0]
    steps, solves, events, _, in_events = fm.local.stats  # the local steps' count (_Local.stats)
    assert steps == n and steps <= solves <= LOCAL_ITERATIONS * steps
    assert 2 * events <= in_events <= solves - (steps - events), fm.local.stats  # an event step: its root settles
    scale = np.abs(Q["followed"] - q0 - np.outer(t, v0)).max()
    rel = np.abs(Q["local"] - Q["followed"]).max() / scale
    assert rel <= 5e-5, rel  # measured 1.28e-5 (before: 5.13e-4)


def test_a_gear_run_chooses_among_the_schemes_whose_probes_see_its_excitation(tmp_path, monkeypatch):
    """A gear run's default candidates (``stepping.gear_candidates``): the linear map, whose dead band brings in
    ``linear-local``, and MuJoCo's RK4; not midpoint, generalized-alpha, implicitfast or euler, whose response probe
    steps the model without its excitation (on the excited NREL grid fault generalized-alpha at 5e-5 s passed those
    probes, was chosen, read 0.302 in its window, and the run ended unverified after its redos). A run without gear
    excitation keeps every default (so does a gear run with a step given, ``choose_step``)."""
    import importlib

    stepping = importlib.import_module("mjdrive.transient.stepping")
    search, queued = stepping._search, []

    def spied(queue, *args, **kw):
        queued.append(sorted(c.name for c in queue))
        return search(queue, *args, **kw)

    monkeypatch.setattr(stepping, "_search", spied)
    monkeypatch.setattr(stepping, "WHOLE_PROCESS", False)  # the search itself (the converged stepping aside)
    mesh = {"stiffness": K, "damping": C, "backlash_um": B_UM}
    _, _, _, rj = _run(tmp_path, "gears", mesh, verify=False, initial={"component": "pinion", "speed_rpm": 0.0})
    assert len(queued) == 1 and queued[0] == ["linear", "rk4"], queued
    assert {x["scheme"] for x in rj["step_choice"]["tried"]} <= {"linear", "linear-local", "rk4"}, rj["step_choice"]
    assert rj["integrator"] in ("linear-local", "rk4")
    assert stepping.gear_candidates(["linear", "midpoint", "implicitfast", "euler", "rk4"]) == ["linear", "rk4"]
    assert stepping.gear_candidates(["linear", "generalized-alpha", "rk4"], 0.8) == ["linear", "rk4"]
    assert stepping.gear_candidates(["linear-local", "midpoint"]) == ["linear-local"]
    _run(tmp_path, "plain", {"stiffness": K, "damping": C}, verify=False)
    assert len(queued) == 2 and queued[1] == sorted(stepping.schemes.default_names()), queued
