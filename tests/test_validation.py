"""Bad model files are rejected with a message naming the field; the CLI shows no traceback."""

import copy
import subprocess
import sys

import pytest
import yaml

import mjdrive as md
from conftest import ROOT, load_yaml


def _set(path):
    def f(data, value):
        node = data
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return f


def _lp():
    return load_yaml("lin_parker_1999_n4")


def _kh():
    return load_yaml("kahraman_helical_pair")


def mutate(base, fn):
    data = copy.deepcopy(base())
    fn(data)
    return data


CASES = {
    "negative mass": (_kh, lambda d: d["components"][0].update(mass=-2.0), "components[0].mass"),
    "zero mass": (_kh, lambda d: d["components"][1].update(mass=0), "components[1].mass"),
    "inertia not positive definite": (
        _kh, lambda d: d["components"][0].update(inertia={"tensor": [[1e-3, 2e-3, 0], [2e-3, 1e-3, 0], [0, 0, 2e-3]]}),
        "components[0].inertia"),
    "inertia violates triangle inequality": (
        _kh, lambda d: d["components"][0].update(inertia={"polar": 1.0, "transverse": 0.1}), "components[0].inertia"),
    "unknown field": (_kh, lambda d: d["components"][0].update(colour="red"), "components[0].colour"),
    "unknown top-level field": (_kh, lambda d: d.update(gearz=[]), "gearz"),
    "mesh names a missing gear body": (_kh, lambda d: d["parallel_stages"][0].update(wheel="wheel2"),
                                       "parallel_stages[0].wheel"),
    "duplicate component names": (_kh, lambda d: d["components"][1].update(name="pinion"), "components[1].name"),
    "duplicate element names": (_kh, lambda d: d["bearings"][1].update(name="pinion_bearings"), "bearings[1].name"),
    "zero planets": (_lp, lambda d: d["planetary_stages"][0]["planets"].update(count=0),
                     "planetary_stages[0].planets.count"),
    "colliding planets": (_lp, lambda d: d["planetary_stages"][0]["planets"].update(count=7),
                          "planetary_stages[0].planets.count"),
    "colliding planets at given angles": (
        _lp, lambda d: d["planetary_stages"][0]["planets"].update(angles_deg=[0, 30, 180, 270]),
        "planetary_stages[0].planets.angles_deg"),
    "planet angles of wrong length": (
        _lp, lambda d: d["planetary_stages"][0]["planets"].update(angles_deg=[0, 90, 180]),
        "planetary_stages[0].planets"),
    "wrong type": (_kh, lambda d: d["components"][0].update(mass="heavy"), "components[0].mass"),
    "missing mesh stiffness": (_kh, lambda d: d["parallel_stages"][0].update(mesh={"damping": 1.0}),
                               "parallel_stages[0].mesh.stiffness"),
    "lumped stage without pressure angle": (
        _kh, lambda d: d["parallel_stages"][0].pop("pressure_angle_deg"), "parallel_stages[0].pressure_angle_deg"),
    "geometric stage without teeth": (
        _kh, lambda d: d["parallel_stages"][0].update(geometry={"normal_module_mm": 4}),
        "parallel_stages[0].pinion_gear.teeth"),
    "gear geometry inconsistent with positions": (
        _kh, lambda d: (d["parallel_stages"][0].update(geometry={"normal_module_mm": 5}),
                        d["parallel_stages"][0]["pinion_gear"].update(teeth=20),
                        d["parallel_stages"][0]["wheel_gear"].update(teeth=20)),
        "parallel_stages[0].geometry.centre_distance"),
    "impossible centre distance": (
        _kh, lambda d: (d["parallel_stages"][0].update(geometry={"normal_module_mm": 5, "centre_distance": 0.05}),
                        d["parallel_stages"][0]["pinion_gear"].update(teeth=20),
                        d["parallel_stages"][0]["wheel_gear"].update(teeth=20)),
        "parallel_stages[0].geometry"),
    "ring smaller than sun plus planet": (
        _lp, lambda d: d["planetary_stages"][0]["ring_gear"].update(base_radius=0.08),
        "planetary_stages[0].ring_gear.base_radius"),
    "bearing on unknown component": (_kh, lambda d: d["bearings"][0].update(component="gearbox"),
                                     "bearings[0].component"),
    "bearing without stiffness": (_kh, lambda d: d["bearings"].append({"name": "x", "component": "pinion"}),
                                  "bearings[2]"),
    "non-symmetric bearing matrix": (
        _kh, lambda d: d["bearings"].append({"name": "x", "component": "pinion",
                                             "matrix": [[1 if i == j else (1e-3 if i < j else 0) for j in range(6)]
                                                        for i in range(6)]}),
        "bearings[2].matrix"),
    "negative bearing stiffness": (_kh, lambda d: d["bearings"][0].update(radial=-1.0), "bearings[0].radial"),
    "coupling between one component": (
        _kh, lambda d: d.update(couplings=[{"name": "c", "between": ["pinion", "pinion"], "torsional": 1.0}]),
        "couplings[0]"),
    "bad level": (_kh, lambda d: d.update(level="flexible"), "level"),
    "sun not coaxial": (_lp, lambda d: d["components"][0].update(position=[0.01, 0, 0]), "planetary_stages[0].sun"),
    "zero axis": (_kh, lambda d: d["components"][0].update(axis=[0, 0, 0]), "components[0].axis"),
    "drive names unknown component": (_kh, lambda d: d.update(drive={"input": "rotor", "output": "wheel"}),
                                      "drive.input"),
    "bad boundary value": (_kh, lambda d: d["components"][0].update(boundary={"spin": "clamped"}),
                           "components[0].boundary.spin"),
    "bad boundary dof": (_kh, lambda d: d["components"][0].update(boundary={"twist": "fixed"}),
                         "components[0].boundary.twist"),
}


@pytest.mark.parametrize("case", list(CASES), ids=lambda c: c.replace(" ", "_"))
def test_malformed_model_names_the_field(case):
    base, fn, field = CASES[case]
    data = mutate(base, fn)
    with pytest.raises(md.ModelError) as exc:
        md.parse_model(data, source="bad.yaml")
    assert field in str(exc.value), str(exc.value)


def test_at_least_fifteen_distinct_cases():
    assert len(CASES) >= 15


def test_rigid_tie_on_a_held_member_is_a_build_error():
    data = load_yaml("seed_two_stage_gearbox")
    data["couplings"][0]["between"] = ["ring", "pinion"]
    data["planetary_stages"][0]["held"] = {"member": "ring"}
    with pytest.raises(md.BuildError, match=r"couplings\[0\]\.between\[0\]"):
        md.build(md.parse_model(data))


def test_unintended_rigid_body_mode_warns_naming_the_component():
    data = load_yaml("kahraman_helical_pair")
    data["bearings"] = data["bearings"][:1]  # the wheel has lost its bearings
    r = md.normal_modes(md.build(md.parse_model(data)))
    assert any("'wheel'" in w and "rigid-body" in w for w in r.warnings), r.warnings
    ok = md.normal_modes(md.build(md.parse_model(load_yaml("kahraman_helical_pair"))))
    assert not any("rigid-body" in w for w in ok.warnings)


def _cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "mjdrive.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("case", ["negative mass", "unknown field", "colliding planets", "wrong type"])
def test_cli_rejects_bad_file_without_traceback(case, tmp_path):
    base, fn, field = CASES[case]
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(mutate(base, fn)))
    out = tmp_path / "modes.json"
    res = _cli("modes", str(p), "--json", str(out))
    assert res.returncode == 2
    assert "Traceback" not in res.stderr + res.stdout
    assert field in res.stderr
    assert not out.exists()


def test_cli_bad_yaml_missing_file_and_bad_options(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed\n")
    for args, needle in (
        (("modes", str(p)), "not valid YAML"),
        (("modes", str(tmp_path / "nope.yaml")), "no such model file"),
        (("modes", "models/lin_parker_1999_n4.yaml", "--level", "flexible"), "--level"),
        (("modes", "models/lin_parker_1999_n4.yaml", "--carrier-angle", "s9=10"), "s9"),
        (("modes", "models/lin_parker_1999_n4.yaml", "--carrier-angle", "s1"), "STAGE=DEGREES"),
    ):
        res = _cli(*args)
        assert res.returncode == 2, args
        assert "Traceback" not in res.stderr + res.stdout
        assert needle in res.stderr, (args, res.stderr)
