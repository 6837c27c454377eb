"""Property-based fuzzing of model and case files (hypothesis): valid and near-valid files made by
mutating the shipped ones, and the properties every input must have.

    python -m benchmarks.fuzz [--examples 10000] [--seed N]

Mutations of a shipped file (one to three at random places): a number perturbed (scaled, negated, zero),
a field dropped, a value of the wrong type, NaN or inf, a huge or tiny number, an unknown field.
Properties: no traceback — a rejection is a ModelError whose every line names a field path, or a
BuildError / GeometryError / FlexError / LinearisationError with a message (a named physical reason);
every accepted model builds and linearises to finite modes; every accepted case gives finite signals
over its run. A failing example is written to ``tests/regressions/<kind>-<hash>.yaml`` (replayed by
tests/test_inputs.py). Exit status 1 when a property failed.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import sys
import time
import traceback
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import seed as hseed
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
REGRESSIONS = ROOT / "tests" / "regressions"
# quick to build (< 0.1 s); the benchmark adds the larger ones
FAST_MODELS = ("kahraman_helical_pair", "kahraman_helical_pair_beta20", "lin_parker_1999_n3", "lin_parker_1999_n4",
               "nrel_5mw_elastodyn_1dof", "seed_appendix_a_two_mass", "seed_two_stage_gearbox")
ALL_MODELS = FAST_MODELS + ("lin_parker_1999_n5", "mw_three_stage_drivetrain")
CASES = tuple(sorted(p.stem for p in (MODELS / "cases").glob("*.yaml")))
ODD_NUMBERS = (float("nan"), float("inf"), -float("inf"), 1e300, -1e300, 1e-300, 1e30, 1e-30, 0.0, -1.0)
WRONG_TYPES = ("abc", True, None, [], {}, [1.0, 2.0], {"x": 1})


def _read(path: Path):
    from mjdrive.io.yaml import read_yaml_file

    return read_yaml_file(path)


def _paths(data, prefix=()):
    """Every place in a nested mapping/list: (path, value)."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((prefix + (k,), v))
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((prefix + (i,), v))
            out += _paths(v, prefix + (i,))
    return out


def _set(data, path, value=None, drop=False):
    parent = data
    for p in path[:-1]:
        parent = parent[p]
    if drop:
        if isinstance(parent, dict):
            parent.pop(path[-1], None)
        else:
            parent.pop(path[-1])
    else:
        parent[path[-1]] = value


@st.composite
def mutation(draw, data):
    """One mutation of ``data`` in place; returns a short description."""
    places = _paths(data)
    if not places:
        return "none"
    path, value = draw(st.sampled_from(places))
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    kinds = ["drop", "wrong_type", "odd_number", "unknown_field"] + ["perturb"] * (3 if numeric else 0)
    kind = draw(st.sampled_from(kinds))
    if kind == "perturb":
        factor = draw(st.sampled_from([0.5, 0.9, 1.1, 2.0, 10.0, -1.0, 0.0, 1e6, 1e-6]))
        new = value * factor if isinstance(value, float) else int(value * factor)
        _set(data, path, new)
    elif kind == "drop":
        _set(data, path, drop=True)
    elif kind == "wrong_type":
        _set(data, path, copy.deepcopy(draw(st.sampled_from(WRONG_TYPES))))
    elif kind == "odd_number":
        _set(data, path, draw(st.sampled_from(ODD_NUMBERS)))
    else:
        target = value if isinstance(value, dict) else None
        if target is None:
            return "none"
        target["bogus_field"] = 1.0
    return f"{kind} at {'.'.join(map(str, path))}"


@st.composite
def mutated(draw, kind: str, names: tuple[str, ...]):
    """(name, data, mutations): a shipped file with 0-3 mutations (0: the valid file itself)."""
    name = draw(st.sampled_from(names))
    folder = MODELS if kind == "model" else MODELS / "cases"
    data = copy.deepcopy(_read(folder / f"{name}.yaml"))
    done = [draw(mutation(data)) for _ in range(draw(st.integers(0, 3)))]
    return name, data, done


def model_strategy(names=FAST_MODELS):
    return mutated("model", names)


def case_strategy():
    return mutated("case", CASES)


# --- properties ------------------------------------------------------------------------------------
def _named(message: str) -> bool:
    """Every line of a rejection names a field path ('a.b[0].c: ...') or a file."""
    lines = [ln for ln in message.splitlines()[1:] if ln.strip()] or message.splitlines()
    return all(": " in ln and ln.split(": ", 1)[1].strip() and "Traceback" not in ln for ln in lines)


def check_model(data) -> str:
    """'rejected', 'failed: <reason>' or 'ok'; AssertionError when a property is broken."""
    import mjdrive as md
    from mjdrive.analysis.linear import LinearisationError
    from mjdrive.description.loader import ModelError, parse_model
    from mjdrive.description.stages import GeometryError
    from mjdrive.mechanics.craig_bampton import FlexError
    from mjdrive.mjcf.flexible import BuildError

    try:
        dt = parse_model(data, source="<fuzz>", base_dir=MODELS)
    except ModelError as exc:
        assert _named(str(exc)), f"rejection without a field path: {exc}"
        return "rejected"
    try:
        cdt = md.build(dt)
        modes = md.normal_modes(cdt)
    except (ModelError, BuildError, GeometryError, FlexError, LinearisationError) as exc:
        assert str(exc).strip(), f"{type(exc).__name__} without a message"
        return f"failed: {type(exc).__name__}"
    f = np.asarray(modes.frequencies_hz, float)
    assert np.all(np.isfinite(f)), f"accepted model with non-finite frequencies {f[~np.isfinite(f)][:3]}"
    return "ok"


def check_case(data) -> str:
    """'rejected' or 'ok'; AssertionError when a property is broken: a rejection (schema or signals:
    files, windows, values that are not finite) names its field, an accepted case's signals are finite."""
    from pydantic import ValidationError

    from mjdrive.description.case import LoadCase, check_signals, signal_function
    from mjdrive.description.loader import format_validation_error

    if not isinstance(data, dict):
        return "rejected"
    try:
        case = LoadCase.model_validate(data)
    except ValidationError as exc:
        msg = format_validation_error(exc)
        assert _named("invalid\n" + msg), f"rejection without a field path: {msg}"
        return "rejected"
    case.warnings()
    base = MODELS / "cases"
    try:
        check_signals(case, base)  # what a run checks before it builds the model
    except ValueError as exc:
        fields = [f for f, _, _ in case.signals()] + ["hub_loads"]
        assert any(str(exc).startswith(f) for f in fields), f"signal error without its field: {exc}"
        return "rejected"
    t = np.linspace(0.0, case.duration, 257)
    for field, sig, unit in case.signals():
        v = np.asarray(signal_function(sig, base, field, unit=unit)(t), float)
        assert v.shape == t.shape and np.all(np.isfinite(v)), f"{field}: non-finite signal values"
    return "ok"


# --- regression files ------------------------------------------------------------------------------
def keep_regression(kind: str, data, error: str) -> Path:
    """Write a failing example as tests/regressions/<kind>-<hash>.yaml (the failure in a comment)."""
    import yaml

    from mjdrive.io.files import atomic_write_text

    text = yaml.safe_dump(data, sort_keys=False)
    digest = hashlib.sha1(text.encode()).hexdigest()[:10]
    REGRESSIONS.mkdir(parents=True, exist_ok=True)
    path = REGRESSIONS / f"{kind}-{digest}.yaml"
    if path.exists():  # kept already (its header may say how it was fixed): leave it
        return path
    comment = "".join(f"# {ln}\n" for ln in error.strip().splitlines()[-6:])
    return atomic_write_text(path, comment + text)


def regression_files() -> list[Path]:
    return sorted(REGRESSIONS.glob("*.yaml")) if REGRESSIONS.exists() else []


def replay(path: Path) -> str:
    from mjdrive.io.yaml import read_yaml_file

    data = read_yaml_file(path)
    return (check_model if path.name.startswith("model-") else check_case)(data)


def _run(kind: str, strategy, check, examples: int, seed: int | None, failures: list) -> dict:
    """Run one property over ``examples`` examples; a broken one is kept as a regression file."""
    counts: dict[str, int] = {}

    def body(example):
        _, data, _ = example
        try:
            out = check(copy.deepcopy(data))
        except Exception:  # noqa: BLE001 - a property broken: keep the example, go on
            failures.append(keep_regression(kind, data, traceback.format_exc()))
            out = "BROKEN"
        key = out.split(":")[0] if not out.startswith("failed: ") else f"failed ({out[8:]})"  # the named reason's class
        counts[key] = counts.get(key, 0) + 1

    prop = settings(max_examples=examples, deadline=None, database=None, derandomize=seed is None,
                    suppress_health_check=list(HealthCheck))(given(strategy)(body))
    (hseed(seed)(prop) if seed is not None else prop)()
    return counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--examples", type=int, default=10_000, help="examples in all (models and cases)")
    ap.add_argument("--seed", type=int, default=None, help="a random seed (default: derandomised)")
    a = ap.parse_args(argv)
    if a.examples < 2:
        ap.error("--examples must be at least 2")
    failures: list[Path] = []
    t0 = time.perf_counter()
    n_model = a.examples * 3 // 4
    models = _run("model", model_strategy(ALL_MODELS), check_model, n_model, a.seed, failures)
    cases = _run("case", case_strategy(), check_case, a.examples - n_model, a.seed, failures)
    print(json.dumps({"models": models, "cases": cases, "seconds": round(time.perf_counter() - t0, 1),
                      "failures": [str(p.relative_to(ROOT)) for p in failures]}, indent=1))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
