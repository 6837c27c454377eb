"""Gear-mesh excitation through the real time loop (``run_case``; issue 15): a backlash mesh whose dead band
is never reached runs as the linear mesh, a torque reversal separates the flanks and is reported in the
summary's contact events, and a varying mesh stiffness puts its line at the mesh frequency z f_spin.

References written here: the linear model (the same pair without backlash), the dead band itself
(|delta| < b/2 <=> separated, force exactly 0), and the mesh frequency of a spinning pair."""

import json

import numpy as np
import pytest
import yaml
from test_excitation import MODULE_MM, J, Z, pair_data

from mjdrive.description.case import load_case
from mjdrive.description.loader import parse_model
from mjdrive.transient import load_run
from mjdrive.transient.run import run_case

K, C, B_UM = 2.0e6, 50.0, 100.0  # a 250 Hz mesh mode, zeta ~ 2 %, 100 um backlash (b/2 = 50 um)


def run_pair(tmp_path, name, mesh, torque_pinion, torque_wheel=None, *, duration=0.1, speed_rpm=0.0):
    case = {"name": name, "duration": duration, "output_rate_hz": 5000, "time_step": 2e-5, "integrator": "midpoint",
            "initial": {"component": "pinion", "speed_rpm": speed_rpm},
            "inputs": [{"component": "pinion", "torque": torque_pinion},
                       {"component": "wheel", "torque": torque_wheel or {"constant": 10.0}}]}
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(case))
    c, d = load_case(p)
    r = run_case(parse_model(pair_data(mesh)), c, case_dir=d, out_dir=tmp_path / name, unchecked=True)
    assert r.status == "completed", r.message
    t, ch = load_run(tmp_path / name)
    return t, ch, json.loads((tmp_path / name / "summary.json").read_text())


def test_dead_band_never_reached_is_the_linear_run(tmp_path):
    """10 N m on both gears (236 N, 118 um) +/- 3 N m at 100 Hz on the pinion: the deflection stays above
    b/2, so force and speeds equal the linear mesh's to 1e-9 and the deflection is shifted by exactly b/2."""
    torque = {"sum": [{"constant": 10.0}, {"sine": {"amplitude": 3.0, "frequency_hz": 100.0}}]}
    _, lin, s_lin = run_pair(tmp_path, "linear", {"stiffness": K, "damping": C}, torque)
    _, bl, s_bl = run_pair(tmp_path, "backlash", {"stiffness": K, "damping": C, "backlash_um": B_UM}, torque)
    f_lin, f_bl = lin["mesh/m/force_N"], bl["mesh/m/force_N"]
    assert np.ptp(f_lin) > 50.0  # the fluctuation is there
    assert np.abs(f_bl - f_lin).max() <= 1e-9 * np.abs(f_lin).max()
    for k in ("body/pinion/speed_rad_s", "body/wheel/speed_rad_s"):
        assert np.abs(bl[k] - lin[k]).max() <= 1e-9 * np.abs(lin[k]).max()
    d = bl["mesh/m/deflection_m"] - lin["mesh/m/deflection_m"]
    assert np.allclose(d, 0.5e-6 * B_UM, rtol=0, atol=1e-12)
    assert bl["mesh/m/deflection_m"].min() > 0.5e-6 * B_UM
    assert np.all(bl["mesh/m/contact"] == 1) and "mesh/m/contact" not in lin
    assert s_bl["contact_events"] == [] and "contact_events" not in s_lin


def test_torque_reversal_separates_the_flanks(tmp_path):
    """A grid-fault-like reversal (10 N m, then a -40 N m 20 Hz period): the mesh unloads, crosses the dead
    band, strikes the back flank and returns. The contact channel is the dead band's own test on the recorded
    deflection, the force is exactly 0 while separated, and the summary lists the changes."""
    fault = {"sum": [{"constant": 10.0},
                     {"grid_fault": {"start": 0.02, "frequency_hz": 20.0, "periods": 1, "peak": -40.0}}]}
    t, ch, s = run_pair(tmp_path, "fault", {"stiffness": K, "damping": C, "backlash_um": B_UM}, fault,
                        {"constant": 10.0}, duration=0.12)
    delta, state, force = ch["mesh/m/deflection_m"], ch["mesh/m/contact"], ch["mesh/m/force_N"]
    half = 0.5e-6 * B_UM
    assert np.array_equal(state, (delta > half).astype(int) - (delta < -half).astype(int))
    assert {-1, 0, 1} <= set(np.unique(state).astype(int))
    assert np.all(force[state == 0] == 0.0)
    assert np.all(force[state == 1] > 0) and np.all(force[state == -1] < 0)
    ev = s["contact_events"]
    assert ev and ev[0]["from"] == 1 and ev[0]["to"] == 0 and ev[0]["time_s"] > 0.02
    assert any(e["to"] == -1 for e in ev)
    changes = int(np.count_nonzero(np.diff(state)))
    assert s["contact_event_counts"]["m"]["changes"] == changes == len(ev)
    assert s["contact_event_counts"]["m"]["losses"] == sum(1 for e in ev if e["from"] != 0 and e["to"] == 0)


def test_varying_stiffness_line_at_the_mesh_frequency(tmp_path):
    """A pair spinning at 600 rpm (10 Hz: mesh frequency z f = 300 Hz) under 10 N m, k(theta) = k0 (1 + 0.2
    cos 2 pi theta): the mesh force carries a line at 300 Hz (and none where the constant mesh has none)."""
    var = {"stiffness": K, "damping": C, "variation": {"harmonics": [[0.2, 0.0]]}}
    t, ch, _ = run_pair(tmp_path, "tvms", var, {"constant": 10.0}, duration=0.2, speed_rpm=600.0)
    _, ch0, _ = run_pair(tmp_path, "const", {"stiffness": K, "damping": C}, {"constant": 10.0}, duration=0.2,
                         speed_rpm=600.0)
    n = len(t) // 2  # the second half (the start transient decayed: zeta 2 % at 250 Hz, 50 ms)
    f = np.fft.rfftfreq(len(t) - n, t[1] - t[0])
    spec = [np.abs(np.fft.rfft(c["mesh/m/force_N"][n:] - c["mesh/m/force_N"][n:].mean())) for c in (ch, ch0)]
    line = np.argmin(np.abs(f - Z * 10.0))
    assert f[np.argmax(spec[0])] == pytest.approx(Z * 10.0, abs=f[1])
    assert spec[0][line] > 1e3 * max(spec[1][line], 1e-12)


def test_planet_phasing_in_a_time_run(tmp_path):
    """NREL low-speed stage (z_s = 19, z_r = 56, N = 3 equally spaced planets), torsional level, rotor held at
    12.1 rpm under the rated generator torque: mesh frequency f_m = z_r f_carrier = 11.29 Hz. Its meshes get
    k(theta) = k0 (1 + 0.05 cos 2 pi theta + 0.04 cos 4 pi theta + 0.03 cos 6 pi theta) (the other stages
    constant): each ring mesh force carries orders 1, 2, 3; their sum (the ring's reaction torque over the
    base radius) only order 3, the l with l z_s / N an integer (Parker 2000: the rotational modes). Over the
    last 1.5 s of 2.5 s (Hann window) orders 1, 2 of the sum are below 1e-3 of its order 3, while in a single
    mesh they are above 0.1 of it. (The rectangular wave, +/-27 %, drives this lightly damped model into
    parametric resonances at half orders of the mesh frequency, hundreds of Hz: not a phasing test.)"""
    from conftest import model_path

    from mjdrive.io.yaml import read_yaml

    data = read_yaml(open(model_path("nrel_5mw_drivetrain_excited")).read())
    for s in data["planetary_stages"] + data["parallel_stages"]:
        for key in ("sun_planet", "ring_planet", "mesh"):
            if key in s:
                s[key].pop("backlash_um", None)
                s[key].pop("variation", None)
                if s["name"] == "ls":
                    s[key]["variation"] = {"harmonics": [[0.05, 0.0], [0.04, 0.0], [0.03, 0.0]]}
    case = {"name": "phasing", "duration": 2.5, "output_rate_hz": 1000, "level": "torsional", "bandwidth_hz": 200,
            "initial": {"component": "@input", "speed_rpm": 12.1}, "rotor": {"component": "@input", "speed_rpm": 12.1},
            "generator": {"model": "torque", "component": "@output", "torque_signal": {"constant": 43093.55}},
            "damping": {"modal_ratio": 0.05, "at_hz": 200, "mesh_seed_ratio": True}}
    p = tmp_path / "phasing.yaml"
    p.write_text(yaml.safe_dump(case))
    c, d = load_case(p)
    # no shadow windows: not what this test checks, and a gear run's window lasts its modes' memory (here the 2.5 s
    # run of RK4: most of the 500 s this test took with them, on 2 shared cores)
    r = run_case(parse_model(data), c, case_dir=d, out_dir=tmp_path / "run", verify=False)
    assert r.status == "completed", r.message
    t, ch = load_run(tmp_path / "run")
    keep = t >= 1.0
    f_m = 56 * 12.1 / 60.0
    w = np.hanning(keep.sum())

    def orders(y):
        spec = np.abs(np.fft.rfft((y[keep] - y[keep].mean()) * w))
        f = np.fft.rfftfreq(keep.sum(), t[1] - t[0])
        return {lo: spec[np.abs(f - lo * f_m) <= 0.4].max() for lo in (1, 2, 3)}

    one = orders(ch["mesh/ls_ring_planet1/force_N"])
    ring = orders(sum(ch[f"mesh/ls_ring_planet{n}/force_N"] for n in (1, 2, 3)))
    for lo in (1, 2):
        assert one[lo] > 0.1 * one[3], (lo, one)
        assert ring[lo] < 1e-3 * ring[3], (lo, ring)


def test_waterfall_of_a_runup_follows_the_mesh_order(tmp_path):
    """A spur pair accelerated from rest by 5 N m on the pinion (k(theta) = k0 (1 + 0.2 cos 2 pi theta)): the
    waterfall of the mesh force against the pinion's speed has its largest line on the mesh order z = 30
    (within two frequency bins) at every speed above 1300 rpm (below, the 250 Hz mode rings after its
    crossing); the order-tracked amplitude peaks at the Campbell crossing of the order with the 250 Hz mode
    (30 f = f_n: 500 rpm) within the sweep's resolution (the speed change over one window, 165 rpm); the CLI
    writes the PNG, and bad inputs exit with status 2 naming the option."""
    from typer.testing import CliRunner

    from mjdrive.cli import app
    from mjdrive.mjcf import build
    from mjdrive.report.waterfall import compute

    var = {"stiffness": K, "damping": C, "variation": {"harmonics": [[0.2, 0.0]]}}
    t, ch, _ = run_pair(tmp_path, "runup", var, {"constant": 5.0}, {"constant": 0.0}, duration=0.4)
    model = tmp_path / "pair.yaml"
    model.write_text(yaml.safe_dump(pair_data(var)))
    wf = compute(t, ch, "mesh/m/force_N", "pinion", build(parse_model(pair_data(var))), window_s=0.02)
    df = wf.frequencies_hz[1]
    fast = wf.speeds_rpm > 1300
    peak = wf.frequencies_hz[np.argmax(wf.amplitude, axis=0)]
    assert fast.sum() > 10
    assert np.all(np.abs(peak[fast] - Z * wf.speeds_rpm[fast] / 60) <= 2 * df)
    assert np.allclose(wf.lines["m x1"], Z * wf.speeds_rpm / 60, rtol=1e-9)
    f_n = np.sqrt(K * 2 * (0.5 * MODULE_MM * 1e-3 * Z * np.cos(np.radians(20))) ** 2 / J) / (2 * np.pi)
    (cross,) = [c for c in wf.crossings if c[2] == "m x1"]
    assert cross[0] == pytest.approx(60 * f_n / Z, rel=1e-3)
    tracked = wf.orders["m x1"]  # computed order tracking (the nearest STFT bin swings as the line crosses bins)
    resolution = 2 * np.diff(wf.speeds_rpm).mean()  # one window = two hops
    assert abs(wf.speeds_rpm[np.argmax(tracked)] - cross[0]) <= resolution
    runner = CliRunner()
    png = tmp_path / "w.png"
    base = [str(tmp_path / "runup"), "--speed-of", "pinion", "--model", str(model), "--out", str(png)]
    res = runner.invoke(app, ["waterfall", *base, "--channel", "mesh/m/force_N", "--window", "0.02"])
    assert res.exit_code == 0, res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for extra, field in ((["--channel", "mesh/m/forc_N"], "--channel"), (["--channel", "mesh/m/force_N", "--window", "1"], "--window")):
        res = runner.invoke(app, ["waterfall", *base, *extra])
        assert res.exit_code == 2 and field in res.output, res.output
    res = runner.invoke(app, ["waterfall", *base[:2], "wheel2", *base[3:], "--channel", "mesh/m/force_N"])
    assert res.exit_code == 2 and "--speed-of" in res.output


def test_shadow_windows_of_a_dead_band_run_are_enforced_and_pass(tmp_path):
    """The torque reversal's shadow windows (MuJoCo RK4 from the run's states, ``verify.py``) are enforced like any
    run's and read the midpoint rule's own error: 0.165 before the dead band was put back into the shadow's model
    (``MeshExcitation.install``; the run's end had taken it out, so the shadow's mesh pushed k b/2 too hard). A gear
    run's windows last its modes' memory (``verify.long_window``): here one window from the start over the whole run,
    the load change at 0.02 s inside it."""
    fault = {"sum": [{"constant": 10.0},
                     {"grid_fault": {"start": 0.02, "frequency_hz": 20.0, "periods": 1, "peak": -40.0}}]}
    run_pair(tmp_path, "fault", {"stiffness": K, "damping": C, "backlash_um": B_UM}, fault, {"constant": 10.0},
             duration=0.12)
    v = json.loads((tmp_path / "fault" / "run.json").read_text())["verification"]
    assert v["enforced"] is True and "not_enforced_because" not in v
    spans = [(w["start_s"], w["start_s"] + w["length_s"]) for w in v["windows"]]
    assert spans[0][0] == 0.0 and any(a < 0.02 < b for a, b in spans), spans  # the load change inside a window
    assert abs(max(b for _, b in spans) - 0.12) < 1e-9, spans  # ... and the end
    assert v["max_error"] <= 1e-3  # measured 2.9e-4 over the run (before: 2.0e-4 load change, 1.2e-5 end, 20 ms)
