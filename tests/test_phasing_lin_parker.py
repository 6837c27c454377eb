"""Planet phasing on the Lin & Parker (1999) stage with teeth added (issue 15), through the time loop (``run_case``).

Parker's rule (JSV 236 (2000) 561-573; docs/excitation.md): with N equally spaced planets, mesh order l of the
planet meshes excites the rotational modes only when l z_s / N is an integer and the translational modes only
when (l z_s +/- 1) / N is one. ``models/lin_parker_1999_n4.yaml`` (N = 4) is lumped (base radii, no teeth); a
varying mesh stiffness needs the mesh angle, so the stage is given teeth and a module here:

- z_s = 29, z_p = 37, z_r = 103 (standard gears, z_r = z_s + 2 z_p, no profile shift). z_r / z_s = 3.5517 against
  the published base-radius ratio 0.1375 / 0.0387 = 3.5530: the closest of all tooth counts with z_s in 15..44,
  (z_s + z_r) / 4 = 33 an integer (equal spacing) and z_s odd (so both rules pick a non-trivial subset of
  orders 1..4: z_s = 29 = 1 mod 4 -> rotational l = 4 only, translational l = 1, 3, nothing at l = 2).
- normal module 2.9352 mm and the published pressure angle 24.6 deg: base radii 38.70 mm (sun, published 38.7),
  137.44 mm (ring, 137.5), 49.37 mm (planets, 50.15: the published radii are not consistent with r_r = r_s + 2 r_p,
  1.1 % apart, so sun and ring are matched). The planet-centre radius follows from the teeth: 96.86 mm (the
  model's 88.4 mm is Lin & Parker's value, about the sum of the base radii); masses and inertias as published.

Every mesh gets k(theta) = k0 (1 + 0.05 cos 2 pi theta + 0.04 cos 4 pi theta + 0.03 cos 6 pi theta
+ 0.02 cos 8 pi theta); the carrier is held at 23.3 rpm (mesh frequency f_m = z_r f_carrier = 40 Hz: order 4 at 160 Hz is far below
the stage's lowest elastic mode, 727 Hz in Lin & Parker's table 2), 200 N m on the sun. Without the phasing (all
planets in phase) both tests fail: every order then adds in the sums, and the bearings see no order at all."""

import numpy as np
import yaml
from conftest import load_yaml

from mjdrive.description.case import load_case
from mjdrive.description.loader import parse_model
from mjdrive.transient import load_run
from mjdrive.transient.run import run_case

ZS, ZP, ZR, N = 29, 37, 103, 4
F_MESH = 40.0  # Hz
ORDERS = (1, 2, 3, 4)


def toothed_lin_parker() -> dict:
    data = load_yaml("lin_parker_1999_n4")
    s = data["planetary_stages"][0]
    for key in ("planet_centre_radius", "sun_planet_pressure_angle_deg", "ring_planet_pressure_angle_deg"):
        s.pop(key)
    s["geometry"] = {"normal_module_mm": 2.9352, "normal_pressure_angle_deg": 24.6}
    s["sun_gear"], s["ring_gear"], s["planets"]["gear"] = {"teeth": ZS}, {"teeth": ZR}, {"teeth": ZP}
    for key in ("sun_planet", "ring_planet"):
        s[key]["variation"] = {"harmonics": [[0.05, 0.0], [0.04, 0.0], [0.03, 0.0], [0.02, 0.0]]}
    return data


def run_stage(tmp_path, level: str, verify: bool = True, **options):
    """1 s (``duration`` in ``options``: other) at constant carrier speed; the amplitudes of orders 1..4 of f_m of any
    channel over the run's last 2/3 (Hann window, in the channel's unit). ``verify``: the run's shadow windows
    (``run_case``)."""
    rpm = F_MESH / ZR * 60.0
    case = {"name": level, "duration": 1.0, "output_rate_hz": 2000, "level": level, "bandwidth_hz": 300,
            "initial": {"component": "@input", "speed_rpm": rpm}, "rotor": {"component": "@input", "speed_rpm": rpm},
            "generator": {"model": "torque", "component": "@output", "torque_signal": {"constant": 200.0}},
            "damping": {"modal_ratio": 0.05, "at_hz": 300, "mesh_seed_ratio": True}}
    case.update(options)
    p = tmp_path / f"{level}.yaml"
    p.write_text(yaml.safe_dump(case))
    c, d = load_case(p)
    data = toothed_lin_parker()
    r = run_case(parse_model(data), c, case_dir=d, out_dir=tmp_path / level, verify=verify)
    assert r.status == "completed", r.message
    t, ch = load_run(tmp_path / level)
    keep = t >= case["duration"] / 3.0
    w = np.hanning(keep.sum())
    f = np.fft.rfftfreq(keep.sum(), t[1] - t[0])

    def orders(y):
        spec = 2.0 * np.abs(np.fft.rfft((y[keep] - y[keep].mean()) * w)) / w.sum()
        return {lo: spec[np.abs(f - lo * F_MESH) <= 0.1 * F_MESH].max() for lo in ORDERS}

    return ch, orders


def test_rotational_rule_on_the_toothed_lin_parker_stage(tmp_path):
    """Torsional level: the sum of the four sun (ring) mesh forces (the sun's (ring's) mesh torque / r_b) carries
    only l = 4 (l z_s / N = 29 l / 4 an integer); orders 1, 2, 3 are below 1e-3 of it and below 1e-3 of one
    mesh's own (without phasing they would add to 4x it); order 4 adds in phase (4x one mesh, 1 %). Each single
    mesh carries every order (> 0.1 of its order 4)."""
    ch, orders = run_stage(tmp_path, "torsional")
    for role in ("sun", "ring"):
        one = orders(ch[f"mesh/s1_{role}_planet1/force_N"])
        total = orders(sum(ch[f"mesh/s1_{role}_planet{n}/force_N"] for n in range(1, N + 1)))
        assert abs(total[4] / (N * one[4]) - 1.0) < 0.01, (role, one, total)
        for lo in (1, 2, 3):
            assert one[lo] > 0.1 * one[4], (role, lo, one)
            assert total[lo] < 1e-3 * total[4], (role, lo, total)
            assert total[lo] < 1e-3 * one[lo], (role, lo, one, total)


def test_translational_rule_on_the_toothed_lin_parker_stage(tmp_path):
    """Planar level (sun, ring and carrier float on their bearings): the sun's and the carrier's bearing forces
    (x and y) carry l = 1, 3 ((29 l -/+ 1) / 4 an integer) and not l = 2, 4 (below 1e-3 of the smaller of
    1, 3); the rotational rule still holds for the sum of the sun mesh forces."""
    # the rule is a statement at 1e-3 of the live orders: MuJoCo's own RK4 at a step well inside the mesh wave's (at
    # the chosen scheme's 1e-2 bound its error leaves 1 % of the live orders in the forbidden ones: linear-local at
    # 1.25e-4 s, l = 2 at 1.0 %; RK4 at its stability step reads 0.027 in its end window)
    # (no shadow windows: a gear run's window lasts its modes' memory, here the whole second of RK4 at 6.25e-7 s,
    # 334 s of this test on 2 shared cores, checking RK4 against itself)
    # 0.5 s (orders read over its last 1/3 s, 13 resolution bins between orders): forbidden l = 2 at <= 3.3e-4 and l = 4
    # at <= 5.3e-5 of the live orders, the sun sum's l = 1..3 at <= 1.6e-4 of its l = 4; all planets in phase
    # (``excitation.planet_mesh_phases`` zero) the bearings' live orders read 1e-11 N and the sums' l = 1..3 0.34-1.0
    # (1 s: half the RK4 steps, 400 000, most of this test's time)
    ch, orders = run_stage(tmp_path, "planar", verify=False, integrator="rk4", time_step=2.5e-6, duration=0.5)
    for name in ("sun_bearing", "carrier_bearing"):
        for axis in ("Fx_N", "Fy_N"):
            o = orders(ch[f"bearing/{name}/{axis}"])
            live = min(o[1], o[3])
            assert live > 0.1, (name, axis, o)  # N
            assert o[2] < 1e-3 * live and o[4] < 1e-3 * live, (name, axis, o)
    total = orders(sum(ch[f"mesh/s1_sun_planet{n}/force_N"] for n in range(1, N + 1)))
    for lo in (1, 2, 3):
        assert total[lo] < 1e-3 * total[4], (lo, total)
