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


def test_an_aerodyn_blade_table_without_blafid_reads_and_one_without_chord_is_named(tmp_path):
    """BlAFID is optional (``AeroBlade.airfoil_id`` None); a table short of BlChord is an ElastoDynError, not an
    IndexError."""
    import re

    from mjdrive.io.elastodyn import read_aerodyn_blade

    number = re.compile(r"^-?[\d.]+(e[-+]?\d+)?$", re.I)

    def cut(ncol):
        out = []
        for line in AERO_BLADE.read_text().splitlines():
            parts = line.split()
            out.append("  ".join(parts[:ncol]) if len(parts) >= 7 and all(number.match(x) for x in parts[:7]) else line)
        p = tmp_path / f"blade{ncol}.dat"
        p.write_text("\n".join(out))
        return p

    six = read_aerodyn_blade(cut(6))
    assert six.airfoil_id is None and np.array_equal(six.chord, read_aerodyn_blade(AERO_BLADE).chord)
    with pytest.raises(ElastoDynError, match="BlChord"):
        read_aerodyn_blade(cut(5))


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


@pytest.fixture(scope="module")
def pitched():
    from mjdrive.mechanics.blade_modes import pitched_modes
    b = read_blade(BLADE)
    assert b.flap_damping_ratio == pytest.approx(0.00477465)
    args = (b.fraction, b.mass_per_length * b.adj_mass, b.flap_stiffness * b.adj_flap, b.edge_stiffness * b.adj_edge,
            b.shapes["BldFl1Sh"], b.shapes["BldEdgSh"])
    kw = dict(span=61.5, hub_radius=1.5)
    return pitched_modes(*args, b.twist_rad, **kw), pitched_modes(*args, 0.0 * b.twist_rad, **kw), b


def _eig_hz(M, K):
    from scipy.linalg import eigh
    w2 = eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


def test_untwisted_unpitched_modes_are_todays_edgewise_model(pitched, mode):
    """Twist and pitch zero: the flap mode all out of plane and decoupled from the hub, the edge mode all in plane with
    the `edgewise_mode` integrals, and the (hub, flap, edge) equations' ring the two-inertia disc's closed form
    w^2 = k_e (1 / J_m + 1 / (J - J_m)), J_m = N S^2 / M, k_e = J_m K / M."""
    from mjdrive.mechanics.blade_modes import mode_shape
    _, flat, b = pitched
    e, _ = mode
    x = flat.s / 61.5
    assert np.abs(flat.out_of_plane[0] - mode_shape(b.shapes["BldFl1Sh"], x)).max() < 1e-6
    assert np.abs(flat.in_plane[1] - mode_shape(b.shapes["BldEdgSh"], x)).max() < 1e-6
    assert np.abs(flat.in_plane[0]).max() == 0.0 and np.abs(flat.out_of_plane[1]).max() == 0.0
    assert flat.mass_matrix[1, 1] == pytest.approx(e.modal_mass, rel=1e-5)
    assert flat.coupling(0.0)[1] == pytest.approx(e.coupling, rel=1e-5) and flat.coupling(0.0)[0] == 0.0
    assert flat.stiffness[1] == pytest.approx(e.modal_stiffness, rel=1e-4)
    M, C, K = flat.rotor_equations(ROTOR_INERTIA, 0.0)
    assert M[0, 1] == M[1, 2] == 0.0 and not C.any()
    S, Mm, Kk = flat.coupling(0.0)[1], flat.mass_matrix[1, 1], flat.stiffness[1]
    Jm = 3 * S ** 2 / Mm
    ring = np.sqrt(Jm * Kk / Mm * (1 / Jm + 1 / (ROTOR_INERTIA - Jm))) / (2 * np.pi)
    f = _eig_hz(M, K)
    assert f[0] < 1e-6 and f[2] == pytest.approx(ring, rel=1e-9)
    assert f[1] == pytest.approx(np.sqrt(flat.stiffness[0] / flat.mass_matrix[0, 0]) / (2 * np.pi), rel=1e-9)


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * A + (1 - np.cos(angle)) * A @ A


@pytest.mark.parametrize("pitch_deg", [0.0, 12.0, 35.0])
def test_frozen_pitch_against_three_physical_blades(pitched, pitch_deg):
    """At a frozen pitch the collective (hub, flap, edge) equations' frequencies (a hub spring to ground added) are
    among those of a physical model built from energies: a hub and three blades at 120 deg, each with its own flap
    and edge coordinates, the sections' 3-D displacement the mode's curvature (along the chord's normal / the chord,
    turned about the blade axis by pitch + structural twist with a rotation matrix) integrated twice; the other
    four frequencies are the blades' own, hub held."""
    from scipy.integrate import cumulative_trapezoid as cum
    pm, _, b = pitched
    beta = np.radians(pitch_deg)
    from mjdrive.mechanics.blade_modes import _poly
    s = pm.s
    x = s / 61.5
    th = np.interp(x, b.fraction, b.twist_rad)
    k_hub = 5e8
    n = 7
    Mp, Kp = np.zeros((n, n)), np.zeros((n, n))
    Mp[0, 0] = ROTOR_INERTIA
    Kp[0, 0] = k_hub
    axial = np.array([0.0, 0.0, 1.0])  # downwind, along the shaft
    for blade in range(3):
        az = 2 * np.pi * blade / 3
        radial = np.array([np.cos(az), np.sin(az), 0.0])
        tang = np.cross(axial, radial)  # the direction of rotation about +axial
        cols = [np.outer(pm.radius, tang)]  # hub rotation: r t
        for k, (key, unit) in enumerate((("BldFl1Sh", axial), ("BldEdgSh", tang))):
            curv = _poly(b.shapes[key], x, 2) / 61.5 ** 2
            # turning towards feather takes the chord (in the plane) towards upwind, -axial
            vec = np.array([_rotation(radial, -(beta + t)) @ unit for t in th])
            u = cum(cum(curv[:, None] * vec, s, axis=0, initial=0.0), s, axis=0, initial=0.0)
            cols.append(u)
            Kp[1 + 2 * blade + k, 1 + 2 * blade + k] = pm.stiffness[k]
        idx = [0, 1 + 2 * blade, 2 + 2 * blade]
        for i, ci in zip(idx, cols):
            for j, cj in zip(idx, cols):
                if i or j:  # the blades' own polar inertia is in ROTOR_INERTIA
                    Mp[i, j] += np.trapezoid(pm.mass * np.einsum("sd,sd->s", ci, cj), s)
    M, _, K = pm.rotor_equations(ROTOR_INERTIA, beta)
    K[0, 0] += k_hub
    full = _eig_hz(Mp, Kp)
    for f in _eig_hz(M, K):
        assert np.min(np.abs(full - f)) / f < 1e-6, (f, full)


def test_turning_pitch_keeps_the_rotors_angular_momentum(pitched):
    """Free rotor, no damping, the pitch swept 0 -> 40 deg and back: the hub row of the equations is d/dt of the
    rotor's angular momentum J theta' + N S(beta) . q' + N beta' dS/dbeta . q, which stays at its start value."""
    from scipy.integrate import solve_ivp
    pm, _, _ = pitched
    A, nu = np.radians(20.0), 2.0
    pitch = lambda t: (A - A * np.cos(nu * t), A * nu * np.sin(nu * t), A * nu * nu * np.cos(nu * t))  # noqa: E731

    def rhs(t, y):
        M, C, K = pm.rotor_equations(ROTOR_INERTIA, *pitch(t), omega=1.2)
        return np.concatenate([y[3:], np.linalg.solve(M, -C @ y[3:] - K @ y[:3])])

    def momentum(t, y):
        b, bd, _ = pitch(t)
        return ROTOR_INERTIA * y[3] + 3 * (pm.coupling(b) @ y[4:] + bd * pm.coupling_rate(b) @ y[1:3])

    y0 = np.array([0.0, 0.3, 0.05, 1.2, 0.5, -0.2])
    sol = solve_ivp(rhs, (0.0, 4.0), y0, rtol=1e-10, atol=1e-12, dense_output=True)
    h = [momentum(t, sol.sol(t)) for t in np.linspace(0, 4, 41)]
    assert np.ptp(h) < 1e-7 * abs(h[0])
    assert np.ptp(sol.y[3]) > 1e-3  # the hub's speed does change: the momentum is carried by the blades
