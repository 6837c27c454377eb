"""The regression benchmarks (benchmarks/regression.py): the fast items against their RK4 baselines, the
contract's element-scaled in-band error against the stated error, the per-channel tolerance rule, a stored baseline against MuJoCo's RK4 within the tolerance it is checked with, the
refresh that does not overwrite a moved baseline without a reason, and mutations that the items catch."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmarks import regression as reg
from benchmarks import regression_mutations as mut
from benchmarks import regression_reference as ref

FAST = [i for i in reg.ITEMS if i.fast]
SHORT_SPIN = next(i for i in FAST if i.case is not None)


@pytest.mark.parametrize("item", FAST, ids=[i.name for i in FAST])
def test_matches_its_baseline(item):
    assert reg.check(item) == []


def test_every_item_has_a_baseline_stating_its_tolerance():
    for item in reg.ITEMS:
        base = reg.load_baseline(item)
        assert base is not None and "tolerance" in base, item.name
        if item.case is not None:
            conv = base["reference"]
            assert conv["integrator"] == "rk4" and conv["omega_max_h"] <= 0.5 + 1e-3
            # the reference's own step-halving stays inside the band it is checked with
            assert conv["uncertainty_over_band_max"] < 1.0, item.name
            assert set(base["tolerance"]["atol"]) == {n for n in base["channels"] if not reg.not_compared(n)}
            assert base["history"][-1]["reason"]
            # the force channels whole: every output sample, the reference's in-band uncertainty measured
            inband = base["inband"]
            forces = {n for n in base["channels"] if n.startswith(("mesh/", "bearing/"))
                      and n.rsplit("/", 1)[1] in ("force_N", "Fx_N", "Fy_N", "Fz_N")}
            assert set(inband["channels"]) == forces, item.name
            rate = 1.0 / np.diff(inband["time_s"]).mean()
            assert len(inband["time_s"]) == inband["samples"] == round(base["duration_s"] * rate) + 1
            assert np.isfinite(inband["uncertainty"]) and inband["uncertainty"] >= 0.0


def test_the_stored_baseline_agrees_with_rk4_at_a_fine_step_within_its_tolerance():
    """An independent RK4 run (the coarsest step of the reference, omega_max h = 0.5; the stored channels are
    the extrapolation from h/2 and h/4) agrees with the stored baseline within its stored tolerance."""
    base = reg.load_baseline(SHORT_SPIN)
    h = base["reference"]["time_steps_s"][0]
    result, _ = reg.simulate(SHORT_SPIN, integrator="rk4", time_step=h, unchecked=True, refresh_every=1, verify=False)
    # stated as the reference's own in-band uncertainty: the h run is one of the runs it is measured from
    assert reg.compare({**result, "stated_error": base["inband"]["uncertainty"]}, base) == []


def test_a_changed_mesh_stiffness_fails_the_mode_table():
    item = next(i for i in FAST if i.name == "modes_lin_parker_1999_n4")
    data = reg.model_data(item)
    data["planetary_stages"][0]["sun_planet"]["stiffness"] *= 1.05
    problems = reg.check(item, data)
    assert problems and problems[0].startswith("frequencies_hz: mode")


def test_a_changed_mesh_stiffness_fails_the_run_naming_channel_time_value_and_band():
    data = reg.model_data(SHORT_SPIN)
    data["planetary_stages"][0]["ring_planet"]["stiffness"] *= 1.05
    problems = reg.check(SHORT_SPIN, data)
    mesh = [p for p in problems if p.startswith("mesh/")]
    assert mesh, problems
    assert " t = " in mesh[0] and "baseline" in mesh[0] and "allowed [" in mesh[0]


def _inband(channels, t=None, uncertainty=0.0):
    t = np.linspace(0.0, 1.0, 201) if t is None else t
    return {"bandwidth_hz": 1500.0, "time_s": t, "channels": channels, "uncertainty": uncertainty}


def _base(channels, atol, rtol=reg.RTOL, inband=None):
    return {"kind": "run", "status": "completed", "time_s": [0.0, 0.5, 1.0], "channels": channels,
            "tolerance": {"rtol": rtol, "bound": 0.01, "zero": reg.ZERO, "atol": atol},
            "inband": inband if inband is not None else _inband({})}


def test_the_run_is_judged_by_the_element_scaled_error_against_its_stated_error():
    """A quiet component of a swinging bearing (Fy, 10 N of range beside Fx's 2 kN) off by 2 N: 1e-3 of the
    element's swing. It passes a run stating 1.01e-3 (the per-channel rule on Fy's own range read it 20x over 1e-2),
    fails one stating 1e-3 naming the channel and the ratio, and passes again with the reference's uncertainty
    added; a stated error above the bound fails; a non-finite force is an error of inf."""
    t = np.linspace(0.0, 1.0, 201)
    fx, fy = 1000.0 * np.sin(2 * np.pi * 3 * t), 4000.0 + 5.0 * np.sin(2 * np.pi * 5 * t)
    ref = {"bearing/b/Fx_N": fx, "bearing/b/Fy_N": fy, "bearing/b/Fz_N": 0.0 * t, "mesh/m/force_N": 50.0 + fx}
    run = dict(ref, **{"bearing/b/Fy_N": fy + 2.0 * np.sin(2 * np.pi * 5 * t) ** 2})
    base = _base({}, {}, inband=_inband(ref))
    result = {"kind": "run", "status": "completed", "time_s": [0.0, 0.5, 1.0], "channels": {}, "bound": 0.01,
              "inband": {"bandwidth_hz": 1500.0, "time_s": t, "channels": run}}
    e, where = reg.inband_error(result["inband"], base["inband"])
    assert e == pytest.approx(2.0 / 2000.0, rel=1e-3) and where == "bearing/b/Fy_N"
    assert reg.compare({**result, "stated_error": 1.01e-3}, base) == []
    bad = reg.compare({**result, "stated_error": 0.5e-3}, base)
    assert len(bad) == 1 and bad[0].startswith("element-scaled in-band error 0.001 (bearing/b/Fy_N) > the stated")
    assert reg.compare({**result, "stated_error": 0.5e-3}, {**base, "inband": _inband(ref, uncertainty=6e-4)}) == []
    over = reg.compare({**result, "stated_error": 0.02}, base)
    assert over == ["the run states 0.02, above the case's bound 0.01"]
    nan = dict(run, **{"mesh/m/force_N": np.where(t > 0.5, np.nan, 50.0 + fx)})
    assert "element-scaled in-band error inf" in reg.compare(
        {**result, "stated_error": 1e-2, "inband": {**result["inband"], "channels": nan}}, base)[0]


def test_the_rule_is_rtol_on_the_value_plus_the_channel_own_atol():
    base = _base({"a": [100.0, 110.0, 100.0]}, {"a": 0.1})
    ok = {**base, "channels": {"a": [100.0, 110.0 + 0.1 + reg.RTOL * 110 - 1e-9, 100.0]}}  # atol + rtol x 110
    assert reg.compare(ok, base) == []
    bad = reg.compare({**base, "channels": {"a": [100.0, 110.25, 100.0]}}, base)
    assert len(bad) == 1 and bad[0].startswith("a: t = 0.5 s (sample 1): 110.25, baseline 110")
    assert reg.compare({**base, "channels": {"a": [0.0, float("nan"), 0.0]}}, base) == ["a: 1 values not finite"]
    bound = reg.compare({**base, "bound": 0.02}, base)
    assert bound and "bound is 0.02" in bound[0]


def test_tolerances_come_from_each_element_swing_and_the_bound():
    """A moving channel: the bound x its element's largest swing of that quantity (a bearing's Fy by its Fx, its dy
    by its dx; another element's not at all; a body's speed by its own range); one that does not move: ZERO x its
    level; a numerical zero: the floor ZERO x its unit's scale; plus the reference's uncertainty; accelerations and
    modal coordinates are not compared."""
    ch = {"bearing/a/Fx_N": np.array([0.0, 2.0e4, 1.0e4]), "bearing/b/Fx_N": np.array([5.0, 5.5, 5.2]),
          "mesh/m/force_N": np.array([155.52, 155.52, 155.52]), "bearing/c/Fz_N": np.array([0.0, 1e-9, -1e-9]),
          "body/s/speed_rad_s": np.array([1.0, 2.0, 3.0]), "body/s/alpha_rad_s2": np.array([0.0, 10.0, 0.0]),
          "flex/b/mode1_sqrtkg_m": np.array([0.0, 1.0, 0.0]), "bearing/a/Fy_N": np.array([300.0, 301.0, 300.5]),
          "bearing/a/dx_m": np.array([0.0, 2e-5, 1e-5]), "bearing/a/dy_m": np.array([1e-6, 1.01e-6, 1e-6])}
    tol = reg.tolerances(ch, {"bearing/b/Fx_N": 0.001}, bound=0.01)
    a = tol["atol"]
    close = {"rel": 1e-3}  # stored with 4 digits
    assert a["bearing/a/Fx_N"] == pytest.approx(0.01 * 2e4, **close)
    assert a["bearing/b/Fx_N"] == pytest.approx(0.01 * 0.5 + 0.001, **close)  # its element's, not 1e-2 x 2e4
    assert a["bearing/a/Fy_N"] == pytest.approx(0.01 * 2e4, **close)  # by its element's Fx, not its own 1 N
    assert a["bearing/a/dy_m"] == pytest.approx(0.01 * 2e-5, **close)
    assert a["mesh/m/force_N"] == pytest.approx(reg.ZERO * 155.52, **close)
    assert a["bearing/c/Fz_N"] == pytest.approx(reg.ZERO * 2e4, **close)
    assert a["body/s/speed_rad_s"] == pytest.approx(0.01 * 2.0, **close)
    assert "body/s/alpha_rad_s2" not in a and "flex/b/mode1_sqrtkg_m" not in a
    assert tol["rtol"] == reg.RTOL and tol["bound"] == 0.01
    assert reg.element_quantity("bearing/a/Mx_Nm") == "bearing/a/M" and reg.element_quantity("mesh/m/force_N") == "mesh/m/force_N"


def test_the_refresh_does_not_overwrite_a_moved_baseline_without_a_reason(tmp_path, monkeypatch, capsys):
    item = next(i for i in FAST if i.name == "modes_seed_appendix_a_two_mass")
    monkeypatch.setattr(reg, "BASELINES", tmp_path)
    stored = reg.compute(item)
    stored["frequencies_hz"] = [f * 1.01 for f in stored["frequencies_hz"]]
    stored["history"] = [{"reason": "first"}]
    path = tmp_path / f"{item.name}.json"
    path.write_text(reg.dumps(stored))
    before = path.read_text()
    assert ref.refresh([item], reason=None) == 1
    out = capsys.readouterr().out
    assert "MOVED, not written" in out and "frequencies_hz: mode" in out
    assert path.read_text() == before
    assert ref.refresh([item], reason="a test: accepted") == 0
    new = json.loads(path.read_text())
    assert new["frequencies_hz"] == reg.compute(item)["frequencies_hz"]
    assert [h["reason"] for h in new["history"]] == ["first", "a test: accepted"]
    assert ref.refresh([item], reason=None) == 0  # unchanged now: kept, nothing asked
    assert "unchanged within its tolerance, kept" in capsys.readouterr().out


def test_a_mutation_edits_one_field_and_an_item_catches_it():
    m = next(m for m in mut.MUTATIONS if m.model == "lin_parker_1999_n4")
    data = reg.model_data(SHORT_SPIN)
    new = mut.mutate(data, m)
    assert new["planetary_stages"][0]["planets"]["mass"] == pytest.approx(1.05 * data["planetary_stages"][0]["planets"]["mass"])
    assert data["planetary_stages"][0]["planets"]["mass"] != new["planetary_stages"][0]["planets"]["mass"]
    assert reg.check(SHORT_SPIN, data=new)  # the spinning planets' centrifugal load moves the bearing forces
    flank = next(m for m in mut.MUTATIONS if m.path.endswith("flank"))
    assert mut.mutate({"parallel_stages": [{"flank": 1}]}, flank)["parallel_stages"][0]["flank"] == -1
