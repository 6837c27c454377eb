"""The documented CLI: `mjdrive modes` (table, --json, --csv, --level, --carrier-angle) and `mjdrive export`."""

import csv
import json

import mujoco
import pytest
from typer.testing import CliRunner

from mjdrive.cli import app
from conftest import model_path

runner = CliRunner()


def test_modes_json_has_the_documented_structure(tmp_path):
    out = tmp_path / "m.json"
    res = runner.invoke(app, ["modes", str(model_path("lin_parker_1999_n4")), "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["model"] == "lin_parker_1999_n4" and data["level"] == "planar" and data["n_dof"] == 21
    modes = data["modes"]
    assert [m["index"] for m in modes] == list(range(1, len(modes) + 1))
    assert sum(m["multiplicity"] for m in modes) == 21
    freqs = [m["frequency_hz"] for m in modes]
    assert freqs == sorted(freqs) and len(set(freqs)) == len(freqs)  # repeated roots listed once
    for m in modes:
        assert isinstance(m["frequency_hz"], float) and isinstance(m["multiplicity"], int)
        assert m["family"] in {"rigid_body", "rotational", "translational", "planet", "out_of_plane", "other"}
        assert isinstance(m["dominant"], str)
    fam = {(m["family"], m["multiplicity"]) for m in modes}
    assert ("translational", 2) in fam and ("planet", 1) in fam and ("rotational", 1) in fam
    assert modes[1]["frequency_hz"] == pytest.approx(727.0, rel=5e-4)


def test_modes_json_with_shapes(tmp_path):
    out = tmp_path / "m.json"
    res = runner.invoke(app, ["modes", str(model_path("kahraman_helical_pair")), "--level", "torsional",
                              "--shapes", "--json", str(out)])
    assert res.exit_code == 0, res.output
    torsion = json.loads(out.read_text())["modes"][1]["shape"]
    # the torsional mode of two equal gears: spins of equal size (unit-normalised), opposite mesh motion
    assert abs(torsion["pinion"]["spin"]) == pytest.approx(1.0) and abs(torsion["wheel"]["spin"]) == pytest.approx(1.0)


def test_modes_level_override_and_csv(tmp_path):
    out = tmp_path / "m.csv"
    res = runner.invoke(app, ["modes", str(model_path("lin_parker_1999_n5")), "--level", "rigid", "--csv", str(out)])
    assert res.exit_code == 0, res.output
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0]) == ["index", "frequency_hz", "multiplicity", "family", "dominant"]
    assert sum(int(r["multiplicity"]) for r in rows) == 48
    assert any(r["family"] == "out_of_plane" for r in rows)


def test_modes_at_a_carrier_angle(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    p = str(model_path("lin_parker_1999_n4"))
    assert runner.invoke(app, ["modes", p, "--json", str(a)]).exit_code == 0
    assert runner.invoke(app, ["modes", p, "--carrier-angle", "s1=1000", "--json", str(b)]).exit_code == 0
    fa = [m["frequency_hz"] for m in json.loads(a.read_text())["modes"]]
    fb = [m["frequency_hz"] for m in json.loads(b.read_text())["modes"]]
    assert fa[1:] == pytest.approx(fb[1:], rel=1e-9)


def test_export_writes_mjcf_plain_mujoco_loads(tmp_path):
    out = tmp_path / "sub" / "model.xml"
    res = runner.invoke(app, ["export", str(model_path("seed_two_stage_gearbox")), "-o", str(out)])
    assert res.exit_code == 0, res.output
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nv == 54 and m.neq == 1
    assert list(tmp_path.joinpath("sub").glob(".*tmp")) == []


def test_check_command():
    res = runner.invoke(app, ["check", str(model_path("kahraman_helical_pair"))])
    assert res.exit_code == 0 and "ok" in res.output
