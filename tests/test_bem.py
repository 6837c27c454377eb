"""The quasi-steady BEM (`mjdrive.mechanics.bem`) of the NREL 5 MW rotor from AeroDyn's blade and the airfoils' polars
(`benchmarks.grid_loss_rotor_physics.bem_rotor`) against the ROSCO table it extends, the reference turbine's published
peak, and the OpenFAST grid-loss file's own aerodynamic torque beyond the table; the polar reader's errors."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjdrive.io.elastodyn import ElastoDynError, read_polar
from mjdrive.io.rotor_performance import read_rotor_table

ROOT = Path(__file__).resolve().parents[1]
INPUTS = ROOT / "models" / "inputs"


@pytest.fixture(scope="module")
def rotor():
    from benchmarks.grid_loss_rotor_physics import bem_rotor

    return bem_rotor()


@pytest.mark.parametrize("tsr, pitch_deg, cq_tol, ct_tol", [(7.5, 0.0, 0.05, 0.02), (5.0, 10.0, 0.02, 0.02),
                                                             (9.0, 5.0, 0.01, 0.01)])
def test_bem_against_the_rosco_table(rotor, tsr, pitch_deg, cq_tol, ct_tol):
    """Measured 2026-12-22: Cq +4.6 %, +1.0 %, -0.1 %; Ct +1.5 %, +1.2 %, +0.4 % of the table (ROSCO's CCBlade run
    has the precone, tilt and hub height this axial-flow BEM leaves out)."""
    table = read_rotor_table(INPUTS / "Cp_Ct_Cq.NREL5MW.txt")
    i, j = int(np.argmin(np.abs(table.tsr - tsr))), int(np.argmin(np.abs(table.pitch_rad - np.radians(pitch_deg))))
    assert table.tsr[i] == pytest.approx(tsr) and np.degrees(table.pitch_rad[j]) == pytest.approx(pitch_deg)
    cp, ct, cq = rotor.coefficients(tsr, table.pitch_rad[j])
    assert cq == pytest.approx(table.cq[i, j], rel=cq_tol) and ct == pytest.approx(table.ct[i, j], rel=ct_tol)
    assert cp == pytest.approx(tsr * cq)


def test_bem_peak_is_the_reference_turbines(rotor):
    """Jonkman et al. 2009 (NREL/TP-500-38060): the peak power coefficient 0.482 at tip-speed ratio 7.55, pitch 0."""
    lams = np.linspace(6.5, 8.5, 21)
    cps = [rotor.coefficients(x, 0.0)[0] for x in lams]
    assert max(cps) == pytest.approx(0.482, rel=0.015) and lams[int(np.argmax(cps))] == pytest.approx(7.55, abs=0.5)


def test_bem_beyond_the_table_follows_the_files_aerodynamic_torque():
    """Above 30 deg pitch after the grid loss of DLC2.3_1.out the file's torque (the drive train's angular momentum,
    1 s windows) is followed by the BEM to an RMS of 0.85 MN m, by the table's pitch trend continued to 1.42 and its edge
    value to 3.67 (measured 2026-12-22, `python -m benchmarks.grid_loss_ring_budget` part 7)."""
    from benchmarks.grid_loss_ring_budget import file_torque
    from mjdrive.io.openfast import read_openfast

    rec = read_openfast(INPUTS / "DLC2.3_1.out")
    line = file_torque(rec, 60.05, INPUTS / "Cp_Ct_Cq.NREL5MW.txt")[-1]
    assert "above 30 deg" in line
    rms = {k: float(v) for k, v in re.findall(r"(edge|linear|BEM dyn|BEM) ([0-9.]+)", line)}
    assert rms["BEM"] < 0.65 * rms["linear"] and rms["BEM"] < 0.25 * rms["edge"] and rms["BEM"] < 1.0


def test_polar_reader_reads_the_table_and_names_a_wrong_file(tmp_path):
    p = read_polar(INPUTS / "airfoils" / "DU21_A17.dat")
    assert p.alpha.size == 142 and np.degrees(p.alpha[[0, -1]]) == pytest.approx([-180.0, 180.0])
    k = int(np.argmin(np.abs(p.alpha)))
    assert p.cl[k] == pytest.approx(0.521) and p.cd[k] == pytest.approx(0.0057)
    bad = tmp_path / "not_a_polar.dat"
    bad.write_text("nothing here\n")
    with pytest.raises(ElastoDynError, match="not_a_polar.dat"):
        read_polar(bad)


def test_loads_with_the_quasi_steady_inductions_are_the_coefficients(rotor):
    for tsr, pitch in ((7.5, 0.0), (5.0, np.radians(10.0)), (3.0, np.radians(45.0))):
        V = 9.0
        w = tsr * V / 63.0
        a, ap = rotor.inductions(tsr, pitch)
        T, Q = rotor.loads(w, V, pitch, a * V, ap * w * rotor.s.radius, density=1.225)
        _, ct, cq = rotor.coefficients(tsr, pitch)
        assert Q == pytest.approx(0.5 * 1.225 * np.pi * 63.0 ** 3 * V * V * cq, rel=1e-9)
        assert T == pytest.approx(0.5 * 1.225 * np.pi * 63.0 ** 2 * V * V * ct, rel=1e-9)


def test_dynamic_inflow_after_a_pitch_step_relaxes_to_the_quasi_steady_torque(rotor):
    """Oye's first-order lag (`benchmarks.grid_loss_ring_budget.dynamic_inflow_torque`): steady where nothing moves; after
    a pitch step 0 -> 5 deg the first sample is the frozen-wake torque (the inductions of before) and the torque then
    approaches the new quasi-steady one, within 1 % of the step after 6 time constants (tau_1 about 11 s here)."""
    from benchmarks.grid_loss_ring_budget import dynamic_inflow_torque

    t = np.arange(0.0, 80.0, 0.05)
    V, w = np.full_like(t, 9.0), np.full_like(t, 7.5 * 9.0 / 63.0)
    pitch = np.where(t >= 1.0, np.radians(5.0), 0.0)
    Q = dynamic_inflow_torque(rotor, t, w, V, pitch, start=0.0)
    q = 0.5 * 1.225 * np.pi * 63.0 ** 3 * 81.0
    Q0, Q1 = q * rotor.coefficients(7.5, 0.0)[2], q * rotor.coefficients(7.5, np.radians(5.0))[2]
    a, ap = rotor.inductions(7.5, 0.0)
    frozen = rotor.loads(w[0], 9.0, np.radians(5.0), a * 9.0, ap * w[0] * rotor.s.radius, density=1.225)[1]
    k = int(np.argmax(t >= 1.0))
    assert Q[k - 1] == pytest.approx(Q0, rel=1e-9) and Q[k] != pytest.approx(Q1, rel=1e-3)
    assert abs(Q[k] - frozen) < 0.1 * abs(Q1 - Q0) and abs(Q[-1] - Q1) < 0.01 * abs(Q1 - Q0)
