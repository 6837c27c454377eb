"""Kahraman's helical pair (seed section 5.2): torsional and rigid levels against analytic numbers
and an independent numpy assembly of the seed's appendix-D mesh matrices."""

import numpy as np
import pytest
import scipy.linalg

import mjdrive as md
from conftest import load_yaml, model_path


def _freqs(name, level, mutate=None):
    data = load_yaml(name)
    if mutate:
        mutate(data)
    return md.normal_modes(md.build(md.parse_model(data), level=level))


def test_torsional_free_free_matches_eq_5_1():
    r = _freqs("kahraman_helical_pair", "torsional")
    kappa, rb, J = 2.0e8, 0.05, 2.9e-3
    analytic = np.sqrt(kappa * rb**2 * (1 / J + 1 / J)) / (2 * np.pi)  # seed eq. 5.1, i = 1
    assert analytic == pytest.approx(2955.4, abs=0.05)
    assert r.n_dof == 2
    assert r.frequencies_hz[0] == 0.0
    assert r.frequencies_hz[1] == pytest.approx(2955.4, rel=5e-4)
    assert r.frequencies_hz[1] == pytest.approx(analytic, rel=1e-9)
    assert r.modes[1].family == "rotational"


def test_torsional_one_gear_fixed_divides_by_sqrt2():
    free = _freqs("kahraman_helical_pair", "torsional").frequencies_hz[1]

    def fix(data):
        data["components"][1]["boundary"] = {"spin": "fixed"}

    fixed = _freqs("kahraman_helical_pair", "torsional", fix)
    assert fixed.n_dof == 1
    assert fixed.frequencies_hz[0] == pytest.approx(free / np.sqrt(2), rel=1e-9)


def test_torsional_helix_scales_with_cos_beta():
    f0 = _freqs("kahraman_helical_pair", "torsional").frequencies_hz[1]
    f20 = _freqs("kahraman_helical_pair_beta20", "torsional").frequencies_hz[1]
    assert f20 / f0 == pytest.approx(np.cos(np.radians(20)), rel=1e-12)


def appendix_d_stiffness(kappa, r1, r2, psi1, psi2, beta):
    """12x12 mesh stiffness written out entry by entry from the seed's appendix D.

    The seed writes the mesh forces as F = kappa [k11 k12; k21 k22] q; the stiffness is its negative.
    """
    C, S = np.cos(beta), np.sin(beta)
    s1, c1, s2, c2 = np.sin(psi1), np.cos(psi1), np.sin(psi2), np.cos(psi2)
    k11 = np.array([
        [-C*C*s1*s1, C*C*c1*s1, C*S*s1, r1*C*S*s1*s1, -r1*C*S*c1*s1, r1*C*C*s1],
        [C*C*c1*s1, -C*C*c1*c1, -C*S*c1, -r1*C*S*c1*s1, r1*C*S*c1*c1, -r1*C*C*c1],
        [C*S*s1, -C*S*c1, -S*S, -r1*S*S*s1, r1*S*S*c1, -r1*C*S],
        [r1*C*S*s1*s1, -r1*C*S*c1*s1, -r1*S*S*s1, -r1*r1*S*S*s1*s1, r1*r1*S*S*c1*s1, -r1*r1*C*S*s1],
        [-r1*C*S*c1*s1, r1*C*S*c1*c1, r1*S*S*c1, r1*r1*S*S*c1*s1, -r1*r1*S*S*c1*c1, r1*r1*C*S*c1],
        [r1*C*C*s1, -r1*C*C*c1, -r1*C*S, -r1*r1*C*S*s1, r1*r1*C*S*c1, -r1*r1*C*C],
    ])
    k12 = np.array([
        [C*C*s1*s2, -C*C*c2*s1, -C*S*s1, r2*C*S*s1*s2, -r2*C*S*c2*s1, r2*C*C*s1],
        [-C*C*c1*s2, C*C*c1*c2, C*S*c1, -r2*C*S*c1*s2, r2*C*S*c1*c2, -r2*C*C*c1],
        [-C*S*s2, C*S*c2, S*S, -r2*S*S*s2, r2*S*S*c2, -r2*C*S],
        [-r1*C*S*s1*s2, r1*C*S*c2*s1, r1*S*S*s1, -r1*r2*S*S*s1*s2, r1*r2*S*S*c2*s1, -r1*r2*C*S*s1],
        [r1*C*S*c1*s2, -r1*C*S*c1*c2, -r1*S*S*c1, r1*r2*S*S*c1*s2, -r1*r2*S*S*c1*c2, r1*r2*C*S*c1],
        [-r1*C*C*s2, r1*C*C*c2, r1*C*S, -r1*r2*C*S*s2, r1*r2*C*S*c2, -r1*r2*C*C],
    ])
    k22 = np.array([
        [-C*C*s2*s2, C*C*c2*s2, C*S*s2, -r2*C*S*s2*s2, r2*C*S*c2*s2, -r2*C*C*s2],
        [C*C*c2*s2, -C*C*c2*c2, -C*S*c2, r2*C*S*c2*s2, -r2*C*S*c2*c2, r2*C*C*c2],
        [C*S*s2, -C*S*c2, -S*S, r2*S*S*s2, -r2*S*S*c2, r2*C*S],
        [-r2*C*S*s2*s2, r2*C*S*c2*s2, r2*S*S*s2, -r2*r2*S*S*s2*s2, r2*r2*S*S*c2*s2, -r2*r2*C*S*s2],
        [r2*C*S*c2*s2, -r2*C*S*c2*c2, -r2*S*S*c2, r2*r2*S*S*c2*s2, -r2*r2*S*S*c2*c2, r2*r2*C*S*c2],
        [-r2*C*C*s2, r2*C*C*c2, r2*C*S, -r2*r2*C*S*s2, r2*r2*C*S*c2, -r2*r2*C*C],
    ])
    k = np.block([[k11, k12], [k12.T, k22]])
    return -kappa * k


def independent_rigid_frequencies(beta_deg):
    kappa, rb, m, J, I = 2.0e8, 0.05, 2.0, 2.9e-3, 1.45e-3
    kr, ka, kt = 3.5e8, 1.0e8, 277.5e3
    alpha = np.radians(20.0)
    K = appendix_d_stiffness(kappa, rb, rb, alpha, alpha, np.radians(beta_deg))
    K += np.diag([kr, kr, ka, kt, kt, 0.0] * 2)
    M = np.diag([m, m, m, I, I, J] * 2)
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi), K


@pytest.mark.parametrize("beta_deg", [0.0, 20.0])
def test_appendix_d_matrix_is_rank_one_and_symmetric(beta_deg):
    _, K = independent_rigid_frequencies(beta_deg)
    mesh = K - np.diag([3.5e8, 3.5e8, 1e8, 277.5e3, 277.5e3, 0.0] * 2)
    assert np.allclose(mesh, mesh.T, rtol=0, atol=1e-6)
    s = np.linalg.svd(mesh, compute_uv=False)
    assert s[1] < 1e-12 * s[0]
    # and it carries the torsional mesh stiffness kappa (r'_b cos beta'_b)^2 (seed eq. 4.35)
    assert mesh[5, 5] == pytest.approx(2e8 * (0.05 * np.cos(np.radians(beta_deg))) ** 2, rel=1e-12)


@pytest.mark.parametrize("name,beta_deg", [("kahraman_helical_pair", 0.0), ("kahraman_helical_pair_beta20", 20.0)])
def test_rigid_all_twelve_match_independent_appendix_d(name, beta_deg):
    r = md.normal_modes(md.build(md.load_model(model_path(name))))
    ref, _ = independent_rigid_frequencies(beta_deg)
    assert r.n_dof == 12
    assert r.frequencies_hz[0] == 0.0 and ref[0] < 1e-3
    np.testing.assert_allclose(r.frequencies_hz[1:], ref[1:], rtol=1e-6)


def test_rigid_torque_mode_1566_hz():
    r = md.normal_modes(md.build(md.load_model(model_path("kahraman_helical_pair"))))
    f = r.frequencies_hz
    # omega_4 (counting the rigid-body mode as omega_1) is the torque mode
    assert f[3] == pytest.approx(1566.0, rel=1e-3)
    torque_mode = r.modes[[m.frequency_hz for m in r.modes].index(f[3])]
    assert torque_mode.strain_energy["mesh"] > 0.1


def test_helix_changes_only_omega_2_4_8_12():
    f0 = md.normal_modes(md.build(md.load_model(model_path("kahraman_helical_pair")))).frequencies_hz
    f20 = md.normal_modes(md.build(md.load_model(model_path("kahraman_helical_pair_beta20")))).frequencies_hz
    # match the two sets as multisets: what stays is found again to round-off; exactly four are new
    unused = list(range(12))
    changed20 = []
    for i in range(12):
        hit = [j for j in unused if abs(f0[j] - f20[i]) <= 1e-9 * max(f20[i], 1.0)]
        if hit:
            unused.remove(hit[0])
        else:
            changed20.append(i)
    assert len(changed20) == 4 and len(unused) == 4
    # they are omega_2, omega_4, omega_8 and omega_12 (omega_1 = the rigid-body mode)
    np.testing.assert_allclose(f0[sorted(unused)], f0[[1, 3, 7, 11]], rtol=1e-12)  # repeated roots
    assert sorted(changed20) == [1, 3, 7, 11]
    # the largest relative change is omega_2's, and it is exactly cos(beta'_b)
    ratios = f20[changed20] / f0[[1, 3, 7, 11]]
    assert ratios[0] == pytest.approx(np.cos(np.radians(20)), rel=1e-4)
    assert np.argmax(np.abs(ratios - 1)) == 0


def test_bearings_to_infinity_recover_torsional_mode():
    """Seed fig. 5.4: stiffening all bearings, omega_4 tends to the torsional 2955 Hz."""
    def stiff(data):
        for b in data["bearings"]:
            for k in ("radial", "axial", "tilt"):
                b[k] *= 1e4

    r = _freqs("kahraman_helical_pair", "rigid", stiff)
    f = r.frequencies_hz
    assert f[1] == pytest.approx(2955.4, rel=2e-3)
