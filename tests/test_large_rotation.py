"""Exactness under large carrier rotation (GUIDE section 3)."""

import numpy as np
import pytest

import mjdrive as md
from conftest import load_yaml, model_path


@pytest.mark.parametrize("level", ["planar", "rigid"])
@pytest.mark.parametrize("deg", [17.0, 90.0, 1000.0])
def test_refreshed_coefficients_equal_a_model_built_at_that_angle(level, deg):
    """A carrier turned by phi is the same stage as one whose planets are placed at psi_n + phi."""
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")), level=level)
    md.operating_point(c, {"s1": np.radians(deg)})  # sets the angle and refreshes the coefficients
    turned = c.tendon_coefficients()
    data = load_yaml("lin_parker_1999_n4")
    data["planetary_stages"][0]["planets"]["angles_deg"] = [deg + 90.0 * i for i in range(4)]
    ref = md.build(md.parse_model(data), level=level).tendon_coefficients()
    np.testing.assert_allclose(turned, ref, rtol=0, atol=1e-12)


def test_mesh_forces_constant_while_the_carrier_turns():
    """Steady spin at 60 rpm under a balanced torque: sun-planet forces stay at 155.52 N (within 0.1 %)."""
    from benchmarks.large_rotation import spin_test

    r = spin_test(str(model_path("lin_parker_1999_n4")), revs=1.0, rpm=60.0, dt=2e-5, refresh_every=10)
    assert r.revolutions == pytest.approx(1.0, abs=1e-3)
    assert r.max_deviation < 1e-3
