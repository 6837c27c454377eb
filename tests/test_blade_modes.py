"""The blades' first edgewise mode from ElastoDyn's own blade file (NREL 5 MW, models/inputs/NRELOffshrBsline5MW_Blade.dat)
and the drive-train equivalent the edgewise models carry."""

from pathlib import Path

import numpy as np
import pytest

from mjdrive.io.elastodyn import ElastoDynError, read_blade
from mjdrive.mechanics.blade_modes import edgewise_mode

ROOT = Path(__file__).resolve().parents[1]
BLADE = ROOT / "models" / "inputs" / "NRELOffshrBsline5MW_Blade.dat"
ROTOR_INERTIA, HUB_INERTIA = 3.8677e7, 115.926e3  # the models' rotor (ElastoDyn's, hub included); Jonkman 2009 Table 4-1


@pytest.fixture(scope="module")
def mode():
    b = read_blade(BLADE)
    assert len(b.fraction) == 49 and b.adj_mass == 1.04536 and b.edge_damping_ratio == pytest.approx(0.00477465)
    return edgewise_mode(b.fraction, b.mass_per_length * b.adj_mass, b.edge_stiffness * b.adj_edge,
                         b.shapes["BldEdgSh"], span=61.5, hub_radius=1.5), b


def test_blade_integrals_against_the_published_blade(mode):
    """Jonkman et al. 2009 (NREL/TP-500-38060) Table 2-1: 17 740 kg, first mass moment 363 231 kg m and second
    11 776 047 kg m^2 about the root (ElastoDyn's own quadrature; the trapezoidal rule here is within 0.8 %)."""
    e, _ = mode
    assert e.blade_mass == pytest.approx(17740.0, rel=0.008)
    assert e.first_moment_root == pytest.approx(363231.0, rel=0.008)
    assert e.inertia_root == pytest.approx(11776047.0, rel=0.008)


def test_edgewise_frequency_against_the_published_modes(mode):
    """The mode shape's Rayleigh quotient (ElastoDyn's blade edge frequency, root held, not spinning) against the
    full-system asymmetric edgewise modes, which put no torque on the hub: 1.0793 / 1.0898 Hz (Table 9-1, FAST)."""
    e, _ = mode
    assert 1.0793 < e.frequency_hz < 1.0793 * 1.02


def test_a_uniform_cantilever_in_its_exact_mode():
    """A uniform blade on the axis (no hub) in the cantilever's first mode: sqrt(K/M) = 1.8751^2 sqrt(EI/(m L^4))."""
    from scipy.optimize import brentq
    L, m, EI = 10.0, 2.0, 3.0e4
    b = brentq(lambda x: np.cos(x) * np.cosh(x) + 1, 1.5, 2.5)
    # the exact shape is not a polynomial; its least-squares x^2..x^6 fit normalised to phi(1) = 1
    x = np.linspace(0, 1, 4001)
    s = b * x
    sig = (np.cosh(b) + np.cos(b)) / (np.sinh(b) + np.sin(b))
    phi = np.cosh(s) - np.cos(s) - sig * (np.sinh(s) - np.sin(s))
    c = np.linalg.lstsq(np.column_stack([x ** p for p in range(2, 7)]), phi / phi[-1], rcond=None)[0]
    e = edgewise_mode([0.0, 1.0], [m, m], [EI, EI], c / c.sum(), span=L, hub_radius=0.0)
    assert e.frequency_hz * 2 * np.pi == pytest.approx(b ** 2 * np.sqrt(EI / (m * L ** 4)), rel=1e-4)
    assert e.blade_mass == pytest.approx(m * L) and e.inertia_shaft == pytest.approx(m * L ** 3 / 3)


def test_the_edgewise_models_carry_the_blade_file_equivalent(mode):
    """models/nrel_5mw_elastodyn_edgewise.yaml and nrel_5mw_drivetrain_edgewise.yaml: the blades' modal inertia, the
    hub side's and the edgewise spring and damper are those of the blade file (to the 6 digits written)."""
    from mjdrive import load_model

    e, b = mode
    eq = e.equivalent(ROTOR_INERTIA, HUB_INERTIA, b.edge_damping_ratio)
    assert e.participation == pytest.approx(0.8704, abs=1e-4)
    for name in ("nrel_5mw_elastodyn_edgewise", "nrel_5mw_drivetrain_edgewise"):
        dt = load_model(ROOT / "models" / f"{name}.yaml")
        comps = {c.name: c for c in dt.components}
        spring = next(c for c in dt.couplings if c.name == "blade_edgewise")
        assert comps["blades"].inertia.polar == pytest.approx(eq["modal_inertia"], rel=1e-5)
        assert comps["rotor"].inertia.polar == pytest.approx(eq["hub_side_inertia"], rel=1e-5)
        assert spring.torsional == pytest.approx(eq["stiffness"], rel=1e-5)
        assert spring.torsional_damping == pytest.approx(eq["damping"], rel=1e-4)


def test_not_a_blade_file_names_it(tmp_path):
    p = tmp_path / "x.dat"
    p.write_text("nothing here\n")
    with pytest.raises(ElastoDynError, match="x.dat"):
        read_blade(p)


# ---- aerodynamic loads spread over the span (mjdrive.mechanics.blade_modes.aero_shares, edgewise_lift_damping)

AERO_BLADE = ROOT / "models" / "inputs" / "NRELOffshrBsline5MW_AeroDyn_blade.dat"


def test_aerodyn_blade_file_is_the_published_one():
    """Jonkman et al. 2009 Table 2-1 (AeroDyn's nodes): chord 3.542 m at the root, 4.652 m largest, 1.419 m at the tip;
    twist 13.308 deg at the root; 61.5 m of span."""
    from mjdrive.io.elastodyn import read_aerodyn_blade
    a = read_aerodyn_blade(AERO_BLADE)
    assert len(a.span) == 19 and a.span[-1] == pytest.approx(61.5, abs=1e-3)
    assert (a.chord[0], a.chord.max(), a.chord[-1]) == (3.542, 4.652, 1.419)
    assert np.degrees(a.twist_rad[0]) == pytest.approx(13.308)


def test_not_an_aerodyn_blade_file_names_it(tmp_path):
    from mjdrive.io.elastodyn import read_aerodyn_blade
    p = tmp_path / "y.dat"
    p.write_text("a\nb\n")
    with pytest.raises(ElastoDynError, match="y.dat"):
        read_aerodyn_blade(p)


def test_aero_shares_of_one_section_are_its_velocity_ratio():
    """A damper at one radius r0 only: the section's velocity is a phi(r0) psi' + (r0 - a phi(r0)) theta', so
    g1 = a phi(r0) / r0 and g2 = g1^2 (nothing left on the relative angle)."""
    from mjdrive.mechanics.blade_modes import aero_shares, mode_shape
    shape, L, rh, a = [1.0, 0, 0, 0, 0], 50.0, 2.0, 70.0
    s = aero_shares(shape, span=L, hub_radius=rh, modal_ratio=a, radius=[40.0], section_damping=[3.0])
    g = a * float(mode_shape(shape, (40.0 - rh) / L)) / 40.0
    assert s.torque == pytest.approx(g) and s.damping == pytest.approx(g * g)
    assert s.relative_damping(1.0) == pytest.approx(0.0, abs=1e-12)


def test_aero_damping_matrix_against_the_sections_in_physical_coordinates():
    """The closed form D [[g2, g1 - g2], [g1 - g2, 1 - 2 g1 + g2]] against the sections' dashpots assembled in the
    physical coordinates (hub angle theta, tip deflections q of N blades: v = r theta' + phi q') and carried to the
    equivalent's (psi, theta) by q = a (psi - theta); uniform blade, phi = x^2, c(r) = chord r."""
    from mjdrive.mechanics.blade_modes import aero_shares, mode_shape
    shape, L, rh, a, N = [1.0, 0, 0, 0, 0], 61.5, 1.5, 88.8, 3
    r = np.linspace(rh, rh + L, 4001)
    c = 0.02 * r  # any scale
    phi = mode_shape(shape, (r - rh) / L)
    tr = np.trapezoid
    # (theta, q_1, q_2, q_3): each blade's sections see r theta' + phi q_i'
    Cp = np.zeros((1 + N, 1 + N))
    Cp[0, 0] = N * tr(c * r * r, r)
    for i in range(1, N + 1):
        Cp[0, i] = Cp[i, 0] = tr(c * r * phi, r)
        Cp[i, i] = tr(c * phi * phi, r)
    # collective motion: q_i = a (psi - theta) for every blade; columns (psi, theta)
    T = np.zeros((1 + N, 2))
    T[0, 1] = 1.0
    T[1:, 0], T[1:, 1] = a, -a
    expect = T.T @ Cp @ T
    s = aero_shares(shape, span=L, hub_radius=rh, modal_ratio=a, radius=r, section_damping=c)
    D = Cp[0, 0]
    assert np.allclose(s.damping_matrix(D), expect, rtol=1e-9, atol=1e-9 * D)
    assert s.damping_matrix(D).sum() == pytest.approx(D)  # a rigid rotation sees the rotor's D
    assert s.relative_damping(D) > 0


def _ring(M, C, K):
    """(frequency [Hz], damping ratio) of each complex mode, ascending."""
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 1e-6]
    return sorted((abs(x) / (2 * np.pi), -x.real / abs(x)) for x in lam)


def test_two_inertia_modal_blade_ring_damping_against_the_physical_model(mode):
    """The blade file's rotor (disc J_m on k_e to the hub, the generator on the shaft spring) with the aerodynamic
    damping spread over the span: the equivalent's eigenvalues against those of the physical model built from the
    energies (T = 1/2 J theta'^2 + N S theta' q' + 1/2 N M q'^2, V = 1/2 N K q^2 + shaft) with the same section
    dashpots; and the ring's damping ratio against the first-order value x^T C x / (2 w x^T M x) of its undamped
    mode shape for a small damper."""
    from mjdrive.mechanics.blade_modes import aero_shares, mode_shape
    e, b = mode
    shape, L, rh, N = b.shapes["BldEdgSh"], 61.5, 1.5, 3
    a = e.coupling / e.modal_mass
    Jm = N * e.coupling ** 2 / e.modal_mass  # the exact equivalent of these energies (the models scale it to J)
    Jh, km = ROTOR_INERTIA - Jm, Jm * e.modal_stiffness / e.modal_mass
    Jg, ks = 5.0255e6, 8.67637e8
    r = np.linspace(rh, rh + L, 2001)
    c = r * np.interp(r, [rh, 30.0, rh + L], [3.5, 4.0, 1.4])  # chord x r, any scale
    s = aero_shares(shape, span=L, hub_radius=rh, modal_ratio=a, radius=r, section_damping=c)
    D = 1.5e7
    c = c * D / (N * np.trapezoid(c * r * r, r))
    # equivalent (psi, theta, theta_g)
    Me = np.diag([Jm, Jh, Jg])
    Ke = np.array([[km, -km, 0], [-km, km + ks, -ks], [0, -ks, ks]])
    Ce = np.zeros((3, 3))
    Ce[:2, :2] = s.damping_matrix(D)
    # physical, collective (theta, q, theta_g): q the tip deflection of each of the N blades
    phi = mode_shape(shape, (r - rh) / L)
    tr = np.trapezoid
    Mp = np.array([[ROTOR_INERTIA, N * e.coupling, 0], [N * e.coupling, N * e.modal_mass, 0], [0, 0, Jg]])
    Kp = np.array([[ks, 0, -ks], [0, N * e.modal_stiffness, 0], [-ks, 0, ks]])
    Cp = np.zeros((3, 3))
    Cp[:2, :2] = N * np.array([[tr(c * r * r, r), tr(c * r * phi, r)], [tr(c * r * phi, r), tr(c * phi * phi, r)]])
    for (fe, ze), (fp, zp) in zip(_ring(Me, Ce, Ke), _ring(Mp, Cp, Kp)):
        assert fe == pytest.approx(fp, rel=1e-9) and ze == pytest.approx(zp, rel=1e-7)
    # first order in a small damper
    small = 1e-3
    w2, X = np.linalg.eig(np.linalg.solve(Me, Ke))
    k = int(np.argmax(w2))  # the drive-train ring: the highest of the two elastic modes
    x, w = X[:, k].real, np.sqrt(w2[k].real)
    zeta1 = small * (x @ Ce @ x) / (2 * w * (x @ Me @ x))
    assert _ring(Me, small * Ce, Ke)[-1][1] == pytest.approx(zeta1, rel=1e-4)


def test_edgewise_lift_damping_closed_form():
    """Uniform chord c0, phi = x^2 from the axis (no hub), no twist, no wind (W = Omega r, inflow angle 0):
    N a^2 1/2 rho c0 Omega C_La sin^2(beta) L^2 / 6; zero at zero pitch; symmetric in beta."""
    from mjdrive.mechanics.blade_modes import edgewise_lift_damping
    L, a, N, c0, om, rho = 60.0, 85.0, 3, 3.0, 1.1, 1.225
    r = np.linspace(0.0, L, 6001)
    kw = dict(span=L, hub_radius=0.0, modal_ratio=a, blades=N, radius=r, chord=np.full_like(r, c0),
              twist=np.zeros_like(r), omega=om, wind=0.0, density=rho)
    beta = np.radians(20.0)
    expect = N * a * a * 0.5 * rho * c0 * om * 2 * np.pi * np.sin(beta) ** 2 * L * L / 6
    got = edgewise_lift_damping([1.0, 0, 0, 0, 0], pitch=beta, **kw)
    assert got == pytest.approx(expect, rel=1e-6)
    assert edgewise_lift_damping([1.0, 0, 0, 0, 0], pitch=0.0, **kw) == pytest.approx(0.0, abs=1e-9 * expect)
    assert edgewise_lift_damping([1.0, 0, 0, 0, 0], pitch=-beta, **kw) == pytest.approx(got, rel=1e-12)
