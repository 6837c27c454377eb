"""The ring metrics of the grid-loss comparison (`mjdrive.loads.ring`) on a synthetic ring and on OpenFAST's RotTorq,
and the shaft section torque channel against a static torque."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjdrive.io.openfast import channel, read_openfast
from mjdrive.loads.ring import ring_metrics, rms_difference

ROOT = Path(__file__).resolve().parents[1]


def test_ring_fit_recovers_a_damped_sinusoid_on_a_trend():
    t = np.arange(0.0, 20.0, 0.005)
    tau = np.clip(t - 5.0, 0.0, None)
    zeta, fn = 0.043, 1.69
    wd = 2 * np.pi * fn * np.sqrt(1 - zeta ** 2)
    y = np.where(t < 5.0, 2.0, 0.3 - 0.02 * tau + 1.5 * np.exp(-zeta * 2 * np.pi * fn * tau) * np.cos(wd * tau))
    m = ring_metrics(t, y, 5.0)
    assert m.frequency_hz == pytest.approx(wd / (2 * np.pi), rel=1e-6) and m.damping_ratio == pytest.approx(zeta, rel=1e-6)
    assert m.mean_before == pytest.approx(2.0, rel=1e-3) and m.reversals == 7
    assert rms_difference(t, y, y, 5.0) == 0.0


def test_openfast_grid_loss_ring():
    """The numbers issue 26 measured on the file: -1160 kN m 0.25 s after the drop, 6 reversals, ~1.69 Hz, 4.2-4.4 %."""
    rec = read_openfast(ROOT / "models" / "inputs" / "DLC2.3_1.out")
    m = ring_metrics(rec.time, channel(rec, "RotTorq", "N-m"), 60.05)
    assert m.minimum == pytest.approx(-1.160e6) and m.time_of_minimum_s == pytest.approx(0.25) and m.reversals == 6
    assert m.frequency_hz == pytest.approx(1.68, abs=0.015) and m.damping_ratio == pytest.approx(0.042, abs=0.003)
    assert m.mean_before == pytest.approx(2.509e6, rel=1e-3)


def test_shaft_section_torque_is_the_transmitted_torque():
    from mjdrive import build, load_model
    from mjdrive.analysis.channels import catalogue
    from mjdrive.analysis.steady import quasi_static_state

    cdt = build(load_model(ROOT / "models" / "nrel_5mw_drivetrain.yaml"))
    cat = catalogue(cdt)
    f = np.zeros(cdt.nv)
    f[cdt.components["rotor"].dofs["spin"]] = 1.0e6  # 1 MN m on the rotor, held at the generator (ratio -96.354)
    f[cdt.components["generator"].dofs["spin"]] = 1.0e6 / 96.3541667
    q = quasi_static_state(cdt, f)
    for j in (0, 5):  # every main-shaft section between the rotor and carrier 1 carries the rotor torque
        assert cat[f"shaft/main_shaft_j{j}/torque_Nm"].value(q, np.zeros(cdt.nv)) == pytest.approx(1.0e6, rel=1e-6)
    assert cat["shaft/main_shaft_j0/torque_Nm"].recorded and cat["shaft/main_shaft_j0/Mx_Nm"].recorded
    assert not cat["shaft/main_shaft_j5/Mx_Nm"].recorded and not cat["shaft/main_shaft_j0/Fx_N"].recorded


@pytest.mark.parametrize("model, f_hz, zeta, minimum", [("nrel_5mw_elastodyn_1dof", 2.218, 0.0510, -1.506e6),
                                                        ("nrel_5mw_elastodyn_edgewise", 1.746, 0.0234, -1.472e6)])
def test_free_rotor_grid_loss_against_rottorq(tmp_path, model, f_hz, zeta, minimum):
    """The shipped free-rotor grid-loss case on the ElastoDyn drive trains (rigid blades; the blades' edgewise mode),
    the numbers of the comparison (OpenFAST: 1.68 Hz, 4.2 %, -1160 kN m, 6 reversals): what the physics gives, pinned."""
    from benchmarks.grid_loss_openfast import compare
    from mjdrive.transient import run

    case = ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"
    r = run(ROOT / "models" / f"{model}.yaml", case, tmp_path / "run")
    assert r.status == "completed" and any("leaves the Cq table" in w for w in r.warnings)
    cmp, name = compare(tmp_path / "run", case, None, 10.0)
    assert name == "coupling/DTTorSpr/torque_Nm" and cmp.event_s == pytest.approx(60.05)
    assert cmp.run.frequency_hz == pytest.approx(f_hz, abs=0.005) and cmp.run.damping_ratio == pytest.approx(zeta, abs=5e-4)
    assert cmp.run.minimum == pytest.approx(minimum, rel=0.01) and cmp.run.reversals == 6
    assert cmp.run.mean_before == pytest.approx(2.57e6, rel=0.01)  # OpenFAST 2.51 MN m


def test_rotor_physics_benchmark_reproduces_the_run_and_spreads_the_torque():
    """`benchmarks.grid_loss_rotor_physics` integrates the edgewise model's linear equations outside the time loop: its
    first row (torque and damper on the blades' disc) is the run's (1.746 Hz, 2.34 %, -1.47 MN m, as pinned above);
    the aerodynamic load spread over the span moves the ring by less than 0.1 point."""
    from benchmarks.grid_loss_rotor_physics import Blade, simulate
    from mjdrive.io.openfast import channel, read_openfast
    from mjdrive.loads.ring import compare_torque

    model = ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml"
    case = ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"
    rec = read_openfast(ROOT / "models" / "inputs" / "DLC2.3_1.out")
    blade = Blade()
    assert blade.shares.torque == pytest.approx(1.0643, abs=1e-4) and blade.shares.damping == pytest.approx(1.2082, abs=1e-4)
    out = []
    for spread in (False, True):
        t, y = simulate(model, case, blade, spread=spread)
        out.append(compare_torque(t, y, rec.time, channel(rec, "RotTorq", "N-m"), 60.05, run_offset_s=55.0).run)
    assert out[0].frequency_hz == pytest.approx(1.746, abs=0.005) and out[0].damping_ratio == pytest.approx(0.0234, abs=5e-4)
    assert out[0].minimum == pytest.approx(-1.472e6, rel=0.01)
    assert 0.0 < out[1].damping_ratio - out[0].damping_ratio < 1e-3


def _shifted_copy(src: Path, dst: Path, shift_s: float) -> None:
    """The text output ``src`` with its time column moved by ``shift_s`` (header, names and units unchanged)."""
    lines = src.read_text(encoding="latin-1").splitlines()
    units = next(i for i, s in enumerate(lines) if s.strip().startswith("(sec)"))
    out = lines[:units + 1]
    for s in lines[units + 1:]:
        cols = s.split("\t")
        if cols and cols[0].strip():
            cols[0] = f"{float(cols[0]) + shift_s:.4f}"
        out.append("\t".join(cols))
    dst.write_text("\r\n".join(out) + "\r\n", encoding="latin-1")


def test_the_comparison_takes_another_file_and_finds_its_drop(tmp_path, capsys):
    """`benchmarks.grid_loss_openfast --openfast FILE`: the case on a file whose drop is elsewhere (the shipped file with
    its time moved by 12.5 s) gives the shipped file's numbers: the window comes from the file, not from the case."""
    from benchmarks.grid_loss_openfast import main

    model = str(ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml")
    src = ROOT / "models" / "inputs" / "DLC2.3_1.out"
    moved = tmp_path / "moved.out"
    _shifted_copy(src, moved, 12.5)
    outs = []
    for f in (src, moved):
        assert main(["--model", model, "--openfast", str(f)]) == 0
        outs.append(capsys.readouterr().out)
    assert "drop at file time 60.05 s" in outs[0] and "drop at file time 72.55 s" in outs[1]
    table = [[ln for ln in o.splitlines() if "[" in ln and "kN m" in ln or "Hz" in ln or "%" in ln] for o in outs]
    assert table[0] == table[1] and len(table[0]) >= 5


def test_the_comparison_refuses_a_file_without_a_drop(capsys):
    from benchmarks.grid_loss_openfast import main

    assert main(["--openfast", str(ROOT / "models" / "inputs" / "DLC1.1_0_NREL5MW_OC3_spar_0.outb")]) == 2
    assert "--openfast" in capsys.readouterr().err


def test_pitched_modes_benchmark_at_zero_pitch_and_twist_is_the_edgewise_model():
    """`benchmarks.grid_loss_rotor_physics.simulate_pitched` with the edge mode alone, pitch and twist zero, linearised
    at the drop: its ring is that of the edgewise model's own matrices with the rigid rotor's aerodynamic damping
    spread over the sections by `AeroShares.damping_matrix` (an independent assembly)."""
    import numpy as np
    from benchmarks.grid_loss_rotor_physics import Blade, _rings, rotor_matrices, simulate_pitched
    from mjdrive import load_model
    from mjdrive.description.case import load_case
    from mjdrive.mechanics.rotor_aero import aero_damping
    from mjdrive.transient.rotor_aero import AeroRotor

    model = ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml"
    case = ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"
    blade = Blade()
    t = 5.06
    (_, f, z), = simulate_pitched(model, case, blade, flap=False, twist=False, turns=None, linear_at=[t])
    aero = AeroRotor(load_case(case)[0].rotor.aerodynamics, case.resolve().parent, 0.0)
    tt = np.array([t])
    D = float(aero_damping(aero.surface, aero.reference(tt), aero._wind(tt), aero.pitch(tt), radius=aero.R,
                           density=aero.rho)[0])
    _, _, (M, C, K), (e_disc, e_hub, _) = rotor_matrices(load_model(model))
    E = np.column_stack([e_disc, e_hub])
    ring = min(_rings(M, C + E @ blade.shares.damping_matrix(D) @ E.T, K), key=lambda m: abs(m[0] - 1.7))
    assert f == pytest.approx(ring[0], rel=1e-5) and z == pytest.approx(ring[1], rel=5e-4)


def test_rotcq_is_the_shaft_torque_coefficient():
    """FAST's RotCq is RotTorq / (1/2 rho pi R_p^3 V^2) (R_p = 63 cos 2.5 deg, V = WindVxi) to the file's three digits,
    before and after the drop: the file holds no aerodynamic torque of its own (`benchmarks.grid_loss_ring_budget`)."""
    rec = read_openfast(ROOT / "models" / "inputs" / "DLC2.3_1.out")
    t, T, V = rec.time, channel(rec, "RotTorq", "N-m"), rec.channels["WindVxi"]
    q = 0.5 * 1.225 * np.pi * (63.0 * np.cos(np.radians(2.5))) ** 3 * V ** 2 * rec.channels["RotCq"]
    for k in ((t > 40.0) & (t < 60.0), (t > 60.05) & (t < 70.0) & (np.abs(T) > 1e5)):
        r = q[k] / T[k]
        assert abs(r.mean() - 1.0) < 2e-3 and r.std() < 5e-3


def test_ring_budget_shares_add_up_to_the_eigenvalue():
    """The damping budget's per-damper shares (undamped ring mode, phi^T C_i phi / (2 w phi^T M phi)) sum to the
    complex eigenvalue's damping ratio of the same equations, and with the slow content removed the platform's roll
    at the ring is in phase with the tower-top moment (no power into the platform)."""
    from benchmarks.grid_loss_ring_budget import model_budget, phasors

    case = ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"
    lines, w, E1 = model_budget(ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml", case, 5.05)
    total = next(x for x in lines if x.lstrip().startswith("sum of the three"))
    shares, eig_zeta = (float(s) for s in re.findall(r"([0-9.]+) (?:points|%)", total))
    assert shares == pytest.approx(eig_zeta, abs=0.02) and 2.0 < eig_zeta < 3.0
    assert w / (2 * np.pi) == pytest.approx(1.747, abs=0.005) and E1 > 0
    rec = read_openfast(ROOT / "models" / "inputs" / "DLC2.3_1.out")
    _, _, P = phasors(rec, 60.05, 0.8)
    assert abs(np.angle(P["PtfmRoll"] / P["YawBrMxp"])) < np.radians(5.0)
