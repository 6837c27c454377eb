"""Campbell crossings of a drive train whose input speed is prescribed (a run's speed-held rotor: a kinematic
drive), against closed forms for a spur pair of equal gears (z = 30, base radius r_b, polar inertia J each,
mesh stiffness k, torsional level):

- both gears free: the mesh mode w^2 = 2 k r_b^2 / J (the gears twist against each other);
- the pinion's spin held: the wheel alone on the mesh, w^2 = k r_b^2 / J (a factor sqrt 2 lower), no
  rigid-body root;

and the mesh line z f_pinion meets it at 60 f / z rpm of the pinion. A waterfall of a run whose record names a
flywheel (the held rotor) takes its crossings from the held modes."""

import json

import numpy as np
import pytest
from test_excitation import MODULE_MM, J, Z, pair_data

from mjdrive.analysis.campbell import campbell
from mjdrive.description.loader import parse_model
from mjdrive.mjcf import build
from mjdrive.report.waterfall import compute, held_of_run

K = 2.0e6
RB = 0.5 * MODULE_MM * 1e-3 * Z * np.cos(np.radians(20))


def pair():
    return build(parse_model(pair_data({"stiffness": K})))


def test_held_input_spin_gives_the_clamped_mesh_mode():
    f_free = np.sqrt(2 * K * RB**2 / J) / (2 * np.pi)
    f_held = np.sqrt(K * RB**2 / J) / (2 * np.pi)
    free = campbell(pair(), speed_range=(100.0, 3000.0), reference="pinion")
    held = campbell(pair(), speed_range=(100.0, 3000.0), reference="pinion", held=["pinion"])
    assert free.frequencies_hz[:, 0] == pytest.approx([0.0, f_free], abs=1e-6 * f_free)
    assert held.frequencies_hz[:, 0] == pytest.approx([f_held], rel=1e-6)
    (c_free,), (c_held,) = free.crossings, held.crossings
    assert c_free.speed == pytest.approx(60 * f_free / Z, rel=1e-6)
    assert c_held.speed == pytest.approx(60 * f_held / Z, rel=1e-6)
    assert np.allclose(held.mesh_lines["m"], free.mesh_lines["m"])  # the lines follow the rigid rotation
    with pytest.raises(ValueError, match="--held: 'shaft' is not a component"):
        campbell(pair(), speed_range=(100.0, 3000.0), reference="pinion", held=["shaft"])


def test_waterfall_of_a_held_rotor_run_uses_the_held_modes(tmp_path):
    """The record of a run with a prescribed speed names the held component; the waterfall's crossing is then
    the held one (a synthetic run-up: 3 -> 13 Hz of the pinion, both crossings in range, the mesh order in the channel)."""
    (tmp_path / "run.json").write_text(json.dumps({"flywheel": {"component": "pinion"}}))
    assert held_of_run(tmp_path) == ["pinion"] and held_of_run(tmp_path / "none") == []
    t = np.arange(0.0, 10.0, 1 / 5000)
    ch = {"mesh/m/force_N": np.cos(2 * np.pi * Z * (3 * t + 0.5 * t**2)), "body/pinion/speed_rad_s": 2 * np.pi * (3 + t)}
    f_held, f_free = np.sqrt(K * RB**2 / J) / (2 * np.pi), np.sqrt(2 * K * RB**2 / J) / (2 * np.pi)
    free = compute(t, ch, "mesh/m/force_N", "pinion", pair(), harmonics=1, window_s=0.4)
    assert [c[0] for c in free.crossings] == pytest.approx([60 * f_free / Z], rel=1e-3)
    wf = compute(t, ch, "mesh/m/force_N", "pinion", pair(), harmonics=1, window_s=0.4, held=held_of_run(tmp_path))
    assert [c[0] for c in wf.crossings] == pytest.approx([60 * f_held / Z], rel=1e-3)
