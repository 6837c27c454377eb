"""The fast subset of the regression baselines (benchmarks/regression.py), and proof that the comparison
fails on a deliberately changed stiffness."""

from __future__ import annotations

import pytest

from benchmarks import regression as reg

FAST = [i for i in reg.ITEMS if i.fast]


@pytest.mark.parametrize("item", FAST, ids=[i.name for i in FAST])
def test_matches_its_baseline(item):
    assert reg.check(item) == []


def test_a_changed_mesh_stiffness_fails_the_mode_table():
    item = next(i for i in FAST if i.name == "modes_lin_parker_1999_n4")
    data = reg.model_data(item)
    data["planetary_stages"][0]["sun_planet"]["stiffness"] *= 1.05
    problems = reg.check(item, data)
    assert problems and problems[0].startswith("frequencies_hz:")


def test_a_changed_mesh_stiffness_fails_the_run():
    item = next(i for i in FAST if i.case is not None)
    data = reg.model_data(item)
    data["planetary_stages"][0]["ring_planet"]["stiffness"] *= 1.05
    problems = reg.check(item, data)
    assert any(p.startswith("mesh/") for p in problems)


def test_the_rule_allows_rtol_and_range_atol_and_rejects_non_finite():
    base = {"kind": "run", "status": "completed", "time_s": [0.0, 1.0], "channels": {"a": [0.0, 100.0]}}
    ok = {**base, "channels": {"a": [0.09, 100.9]}}  # atol 0.1 (1e-3 x range), rtol 1 %
    assert reg.compare(ok, base) == []
    assert reg.compare({**base, "channels": {"a": [0.2, 100.0]}}, base)
    assert reg.compare({**base, "channels": {"a": [0.0, float("nan")]}}, base) == ["a: 1 values not finite"]


def test_a_channel_zero_by_symmetry_compares_at_the_scale_of_its_unit():
    """Round-off in a channel that should be zero passes against the range of the run's channels in its unit
    (here 1e-3 x 2e-5 m), while a real change of it does not."""
    base = {"kind": "run", "status": "completed", "time_s": [0.0, 1.0],
            "channels": {"body/a/x_m": [0.0, 2e-5], "body/b/x_m": [1e-17, -1e-17]}}
    noise = {**base, "channels": {**base["channels"], "body/b/x_m": [-3e-16, 2e-16]}}
    assert reg.compare(noise, base) == []
    real = {**base, "channels": {**base["channels"], "body/b/x_m": [0.0, 1e-7]}}
    assert reg.compare(real, base) and reg.compare(real, base)[0].startswith("body/b/x_m")
