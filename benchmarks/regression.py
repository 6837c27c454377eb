"""Regression baselines: the shipped models' mode tables and the shipped load cases' recorded channels
against stored baselines (the design's "regression benchmarks").

    python -m benchmarks.regression [--update] [--fast] [--only NAME ...]

Rule (OpenFAST's r-test): a value x passes against its baseline x_ref when
``|x - x_ref| <= atol + RTOL * |x_ref|`` with ``RTOL = 1e-2`` and a per-channel ``atol = ATOL_RANGE *``
the larger of the channel's range ``max(x_ref) - min(x_ref)`` and the largest range of the run's channels in
the same unit (a channel that does not move counts with ``max |x_ref|``; at least 1e-12): a channel that
should be zero by symmetry holds round-off, which is compared at the scale of its quantity, not its own;
accelerations have an absolute noise floor ``NOISE_FLOOR`` (1e-4 rad/s2, m/s2); a flexible body's modal
coordinates are not compared (their basis is the eigensolver's choice), the physical channels are; every sample must be finite; the channel set, the sample times and each mode table's size
and families must match exactly. Mode tables compare natural frequencies with the same rtol and
``atol = ATOL_RANGE * the largest frequency``. Time series are stored decimated (at most
``SAMPLES`` samples per channel, 7 significant digits) in ``benchmarks/baselines/<name>.json``;
the comparison uses the same samples. ``--update`` rewrites the baselines (review the diff: it is
the record of what changed). Exits 1 when any comparison fails. The default test suite runs the
``fast`` items (tests/test_regression.py).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import mjdrive as md
from mjdrive.description.case import load_case
from mjdrive.io.files import atomic_write_text
from mjdrive.io.yaml import read_yaml
from mjdrive.transient import load_run
from mjdrive.transient.run import run_case

ROOT = Path(__file__).resolve().parents[1]
BASELINES = ROOT / "benchmarks" / "baselines"
RTOL = 1e-2
ATOL_RANGE = 1e-3
SAMPLES = 101
# absolute floors below which a channel is numerical noise: accelerations are central differences of the
# velocities, and in a steady spin (zero acceleration) they carry the metric solve's residual (~1e-6 rad/s2)
NOISE_FLOOR = {"rad_s2": 1e-4, "m_s2": 1e-4}
MAX_MODES = 40


@dataclass(frozen=True)
class Item:
    name: str
    model: str  # file name in models/
    case: str | None = None  # file name in models/cases/; None: the mode table
    fast: bool = False
    duration: float | None = None  # shorten a long case (the baseline says so)


ITEMS = (
    Item("modes_kahraman_helical_pair", "kahraman_helical_pair", fast=True),
    Item("modes_lin_parker_1999_n4", "lin_parker_1999_n4", fast=True),
    Item("modes_seed_appendix_a_two_mass", "seed_appendix_a_two_mass", fast=True),
    Item("modes_seed_two_stage_gearbox", "seed_two_stage_gearbox", fast=True),
    Item("modes_helical_stage_flexible_shafts", "helical_stage_flexible_shafts"),
    Item("modes_mw_three_stage_drivetrain", "mw_three_stage_drivetrain"),
    Item("modes_nrel_5mw_drivetrain", "nrel_5mw_drivetrain"),
    Item("run_seed_two_stage_gearbox_startup", "seed_two_stage_gearbox", "seed_startup", duration=0.2),
    Item("run_seed_two_stage_gearbox_grid_fault", "seed_two_stage_gearbox", "seed_grid_fault"),
    Item("run_lin_parker_1999_n4_carrier_spin_short", "lin_parker_1999_n4", "carrier_spin_60rpm", fast=True, duration=0.5),
    Item("run_lin_parker_1999_n4_carrier_spin", "lin_parker_1999_n4", "carrier_spin_60rpm"),
    Item("modes_flexible_pinion_stage", "flexible_pinion_stage"),
    Item("run_flexible_pinion_stage_1500rpm", "flexible_pinion_stage", "flexible_pinion_1500rpm", duration=0.2),
    Item("run_mw_three_stage_drivetrain_grid_fault", "mw_three_stage_drivetrain", "seed_grid_fault", duration=0.3),
)


def model_data(item: Item) -> dict:
    return read_yaml((ROOT / "models" / f"{item.model}.yaml").read_text())


def compute(item: Item, data: dict | None = None) -> dict:
    """The item's result as stored in a baseline; ``data``: the model's mapping (default: the shipped file)."""
    dt = md.parse_model(copy.deepcopy(data if data is not None else model_data(item)), base_dir=ROOT / "models")
    if item.case is None:
        r = md.normal_modes(md.build(dt))
        f = r.frequencies_hz[:MAX_MODES]
        fam = [mo.family for mo in r.modes for _ in range(mo.multiplicity)][:MAX_MODES]
        return {"kind": "modes", "frequencies_hz": [float(f"{x:.9g}") for x in f], "families": fam}
    case, case_dir = load_case(ROOT / "models" / "cases" / f"{item.case}.yaml")
    if item.duration is not None:
        case = case.model_copy(update={"duration": item.duration})
    with tempfile.TemporaryDirectory() as tmp:
        res = run_case(dt, case, case_dir=case_dir, out_dir=tmp)
        t, ch = load_run(tmp)
    keep = np.unique(np.linspace(0, len(t) - 1, min(SAMPLES, len(t))).round().astype(int))
    return {"kind": "run", "status": res.status, "duration_s": case.duration, "time_s": _digits(t[keep]),
            "channels": {k: _digits(v[keep]) for k, v in ch.items()}}


def _digits(x: np.ndarray) -> list:
    return [float(f"{v:.7g}") if np.isfinite(v) else repr(float(v)) for v in np.asarray(x, float)]


def _values(x: list) -> np.ndarray:
    return np.array([float(v) for v in x], float)


def _close(name: str, x: np.ndarray, ref: np.ndarray, atol: float) -> list[str]:
    if x.shape != ref.shape:
        return [f"{name}: {x.size} values, baseline {ref.size}"]
    if not np.all(np.isfinite(x)):
        return [f"{name}: {int(np.sum(~np.isfinite(x)))} values not finite"]
    err = np.abs(x - ref) - (atol + RTOL * np.abs(ref))
    if np.any(err > 0):
        i = int(np.argmax(err))
        return [f"{name}: sample {i}: {x[i]:.7g} vs baseline {ref[i]:.7g} (allowed {atol + RTOL * abs(ref[i]):.3g})"]
    return []


def compare(result: dict, base: dict) -> list[str]:
    """The failures of ``result`` against the baseline ``base`` under the rule above (empty: passes)."""
    if result["kind"] != base["kind"]:
        return [f"kind {result['kind']} vs baseline {base['kind']}"]
    if result["kind"] == "modes":
        f, ref = _values(result["frequencies_hz"]), _values(base["frequencies_hz"])
        out = _close("frequencies_hz", f, ref, ATOL_RANGE * float(np.max(ref, initial=0.0)))
        if result["families"] != base["families"]:
            bad = [i + 1 for i, (a, b) in enumerate(zip(result["families"], base["families"])) if a != b]
            out.append(f"families differ at modes {bad[:10]}" if bad else "families: different number of modes")
        return out
    out = [] if result["status"] == base["status"] else [f"status {result['status']} vs baseline {base['status']}"]
    if set(result["channels"]) != set(base["channels"]):
        out.append(f"channels: missing {sorted(set(base['channels']) - set(result['channels']))[:5]}, "
                   f"new {sorted(set(result['channels']) - set(base['channels']))[:5]}")
    out += _close("time_s", _values(result["time_s"]), _values(base["time_s"]), 1e-12)
    # a flexible body's modal coordinates depend on the eigensolver's basis (sign, and any rotation within a
    # repeated frequency: the pinion shaft's bending pairs swap between BLAS builds and thread counts); the
    # physical channels that carry them (bearing, mesh, coupling forces, body motions) are compared
    common = sorted(n for n in set(result["channels"]) & set(base["channels"]) if not _basis_dependent(n))
    spans = {name: _span(_values(base["channels"][name])) for name in common}
    unit_span: dict[str, float] = {}
    for name, span in spans.items():
        unit_span[_unit(name)] = max(unit_span.get(_unit(name), 0.0), span)
    for name in common:
        ref = _values(base["channels"][name])
        atol = max(ATOL_RANGE * max(spans[name], unit_span[_unit(name)]), NOISE_FLOOR.get(_unit(name), 0.0)) or 1e-12
        out += _close(name, _values(result["channels"][name]), ref, atol)
    return out


def _basis_dependent(name: str) -> bool:
    """A flexible body's modal coordinate ``flex/<body>/mode<k>_sqrtkg_m`` (not compared: see ``compare``)."""
    return name.startswith("flex/") and "/mode" in name


def _span(ref: np.ndarray) -> float:
    """A channel's range, or its largest magnitude when it does not move."""
    span = float(np.ptp(ref)) if ref.size else 0.0
    return span if span > 0 else float(np.max(np.abs(ref), initial=0.0))


def _unit(name: str) -> str:
    """The unit of a channel name ``<family>/<name>/<quantity>_<unit>``: ``body/ring/alpha_rad_s2`` -> ``rad_s2``."""
    last = name.rsplit("/", 1)[-1]
    return last.split("_", 1)[1] if "_" in last else last


def dumps(result: dict) -> str:
    """JSON with one channel (or field) per line: small, and a diff shows which channel moved."""
    lines = []
    for k, v in result.items():
        if k == "channels":
            inner = [f" {json.dumps(n)}: {json.dumps(x, separators=(',', ':'))}" for n, x in v.items()]
            lines.append(f"{json.dumps(k)}: {{\n" + ",\n".join(inner) + "\n}")
        else:
            lines.append(f"{json.dumps(k)}: {json.dumps(v, separators=(',', ':'))}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def baseline_path(item: Item) -> Path:
    return BASELINES / f"{item.name}.json"


def check(item: Item, data: dict | None = None) -> list[str]:
    """Failures of the item (its model edited to ``data`` when given) against its stored baseline."""
    path = baseline_path(item)
    if not path.exists():
        return [f"no baseline {path.relative_to(ROOT)} (run with --update)"]
    return compare(compute(item, data), json.loads(path.read_text()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--update", action="store_true", help="rewrite the baselines from this version")
    ap.add_argument("--fast", action="store_true", help="only the items the default test suite runs")
    ap.add_argument("--only", nargs="*", default=None, help="item names")
    args = ap.parse_args(argv)
    items = [i for i in ITEMS if (not args.fast or i.fast) and (args.only is None or i.name in args.only)]
    failed = 0
    for item in items:
        t0 = time.perf_counter()
        if args.update:
            BASELINES.mkdir(parents=True, exist_ok=True)
            atomic_write_text(baseline_path(item), dumps(compute(item)))
            print(f"{item.name}: baseline written ({time.perf_counter() - t0:.1f} s)")
            continue
        problems = check(item)
        failed += bool(problems)
        print(f"{item.name}: {'FAIL' if problems else 'ok'} ({time.perf_counter() - t0:.1f} s)")
        for p in problems[:20]:
            print(f"    {p}")
    if not args.update:
        print(f"{len(items) - failed} passed, {failed} failed (rtol {RTOL:g}, atol {ATOL_RANGE:g} x range)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
