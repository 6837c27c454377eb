"""The summary of a run with turning carrier coefficients and a backlash mesh: the quasi-static references are
taken in the pose of each peak with that pose's static maps matched by channel name (the run records a
backlash mesh's contact state, which the pose's own channel list may lack; matching by index raised KeyError)."""

from __future__ import annotations

import json

import pytest

from conftest import MODELS

from mjdrive.description.case import load_case
from mjdrive.description.loader import model_data, parse_model
from mjdrive.transient.run import run_case


def test_a_spinning_run_with_backlash_gets_its_dynamic_amplification(tmp_path):
    data = model_data(MODELS / "lin_parker_1999_n4.yaml")
    data["planetary_stages"][0]["sun_planet"]["backlash_um"] = 1.0
    case, cdir = load_case(MODELS / "cases" / "carrier_spin_60rpm.yaml")
    case = case.with_options(duration=0.05, level="rigid")
    r = run_case(parse_model(data), case, case_dir=cdir, out_dir=tmp_path / "run")
    assert r.status == "completed", r.message
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert any(n.endswith("/contact") for n in summary["channels"])
    amp = [e["dynamic_amplification"] for n, e in summary["channels"].items()
           if n.startswith("mesh/") and n.endswith("force_N")]
    # the run starts in its steady state and stays there: every peak is the quasi-static value (amplification 1)
    assert amp and all(a is not None and a == pytest.approx(1.0, abs=1e-3) for a in amp)
