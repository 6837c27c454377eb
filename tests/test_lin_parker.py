"""Lin & Parker's planetary stages (their table 2) and the seed's DADS tables 5.2 / 5.3."""

import numpy as np
import pytest

import mjdrive as md
from conftest import load_yaml, model_path, rel


def _modes(n, level=None, **kw):
    return md.normal_modes(md.build(md.load_model(model_path(f"lin_parker_1999_n{n}")), level=level), **kw)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_planar_frequencies_families_multiplicities_match_table_2(n, reference):
    ref = reference["lin_parker_1999_planetary"]["natural_frequencies_hz"][f"N{n}"]
    r = _modes(n)
    assert r.level == "planar" and r.n_dof == 3 * (n + 3)
    got = {fam: [m for m in r.modes if m.family == fam] for fam in md.FAMILIES}
    # Lin & Parker list the zero root among the rotational modes
    rotational = got["rigid_body"] + got["rotational"]
    assert [m.multiplicity for m in got["rigid_body"]] == [1]
    assert rotational[0].frequency_hz == 0.0
    np.testing.assert_array_less(rel([m.frequency_hz for m in rotational[1:]], ref["rotational"][1:]), 5e-4)
    assert all(m.multiplicity == 1 for m in rotational)
    np.testing.assert_array_less(rel([m.frequency_hz for m in got["translational"]], ref["translational"]), 5e-4)
    assert all(m.multiplicity == 2 for m in got["translational"])
    if n == 3:
        assert got["planet"] == []
    else:
        np.testing.assert_array_less(rel([m.frequency_hz for m in got["planet"]], ref["planet"]), 5e-4)
        assert all(m.multiplicity == n - 3 for m in got["planet"])
    assert got["other"] == [] and got["out_of_plane"] == []
    assert sum(m.multiplicity for m in r.modes) == r.n_dof


@pytest.mark.parametrize("n", [3, 4, 5])
def test_rigid_level_keeps_in_plane_and_adds_out_of_plane(n):
    planar = _modes(n)
    rigid = _modes(n, level="rigid")
    assert rigid.n_dof == 6 * (n + 3)
    in_plane = [m for m in rigid.modes if m.family != "out_of_plane"]
    assert [(m.family, m.multiplicity) for m in in_plane] == [(m.family, m.multiplicity) for m in planar.modes]
    np.testing.assert_allclose([m.frequency_hz for m in in_plane[1:]], [m.frequency_hz for m in planar.modes[1:]],
                               rtol=1e-9)
    oop = [m for m in rigid.modes if m.family == "out_of_plane"]
    assert sum(m.multiplicity for m in oop) == 3 * (n + 3)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_torsional_level_matches_seed_table_5_2(n, reference):
    ref = reference["seed_dads_planetary"]["torsional_model_hz"][f"N{n}"]
    r = _modes(n, level="torsional")
    assert r.n_dof == n + 3  # ring (on its torsional spring), sun, carrier, N planets
    f = r.frequencies_hz
    assert len(f) == len(ref)
    assert f[0] == 0.0
    np.testing.assert_array_less(rel(f[1:], ref[1:]), 0.015)


@pytest.mark.parametrize("level", ["planar", "rigid"])
def test_frequencies_independent_of_carrier_angle(level):
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")), level=level)
    ref = None
    for deg in (0.0, 17.0, 90.0, 1000.0):
        lin = md.linearise(c, carrier_angles={"s1": np.radians(deg)})
        assert lin.qpos[c.components["carrier"].dofs["spin"]] == pytest.approx(np.radians(deg), rel=1e-15)
        f = md.normal_modes(c, linear=lin, stiffness="K_analytic").frequencies_hz
        ffd = md.normal_modes(c, linear=lin).frequencies_hz
        if ref is None:
            ref = f
        nz = ref > 0
        assert np.max(np.abs(f[nz] / ref[nz] - 1)) < 1e-9
        assert np.max(np.abs(ffd[nz] / ref[nz] - 1)) < 1e-9
        assert lin.stiffness_deviation < 1e-9


@pytest.mark.parametrize("deg", [0.0, 17.0, 90.0, 1000.0])
def test_static_load_sharing_at_any_carrier_angle(deg):
    """Torque on the sun, reaction on the carrier: every sun-planet force is T / (N r_b,sun)."""
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")))
    lin = md.linearise(c, carrier_angles={"s1": np.radians(deg)})
    T_sun = 24.0
    f = np.zeros(c.nv)
    f[c.components["sun"].dofs["spin"]] = T_sun
    coef = c.tendon_coefficients()
    K = lin.K_analytic.copy()
    ic = c.components["carrier"].dofs["spin"]
    K[ic, :] = 0.0
    K[ic, ic] = 1.0  # hold the carrier angle at the operating point: it takes the reaction
    u = np.linalg.solve(K, np.where(np.arange(c.nv) == ic, 0.0, f))
    for j in range(1, 5):
        t = c.elements[f"s1_sun_planet{j}"].tendons[0]
        force = c.model.tendon_stiffness[t] * coef[t] @ u
        assert force == pytest.approx(T_sun / (4 * 0.0387), rel=1e-9)


def test_unequal_spacing_builds_and_splits_repeated_roots():
    data = load_yaml("lin_parker_1999_n4")
    data["planetary_stages"][0]["planets"]["angles_deg"] = [0, 85, 180, 270]
    r = md.normal_modes(md.build(md.parse_model(data)))
    assert r.n_dof == 21
    # equal spacing gives eight double translational roots; unequal spacing splits them
    assert max(m.multiplicity for m in r.modes) == 1
    assert sum(m.multiplicity for m in r.modes) == 21


def test_rigid_table_5_3_within_six_percent(reference):
    """Seed table 5.3 (DADS) differs from Lin & Parker by up to ~5 %; the benchmark prints each deviation."""
    for n in (3, 4, 5):
        ref = reference["seed_dads_planetary"]["rigid_6dof_hz"][f"N{n}"]
        r = _modes(n)
        rot = [m.frequency_hz for m in r.modes if m.family in ("rigid_body", "rotational")]
        tr = [m.frequency_hz for m in r.modes if m.family == "translational"]
        np.testing.assert_array_less(rel(rot[1:], ref["rotational"][1:]), 0.06)
        np.testing.assert_array_less(rel(tr, ref["translational"]), 0.06)
