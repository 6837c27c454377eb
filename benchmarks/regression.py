"""Regression benchmarks: the shipped models' mode tables and the shipped load cases' recorded channels against
baselines that are the physics, not a past output (the design's "regression benchmarks").

    python -m benchmarks.regression [--fast] [--only NAME ...]            check (exit 1 when an item fails)
    python -m benchmarks.regression --refresh [--reason TEXT] [--only ...] new references (regression_reference)
    python -m benchmarks.regression --mutations                            the mutation score (regression_mutations)

A run item's baseline is the converged MuJoCo reference of its case (RK4 at a fifth of its stability limit on
the stiffest mode, and half that step; ``regression_reference``); the check runs the case as a user would
(the default scheme and step) and judges it by the contract's one metric (issue 24, GUIDE section 4):

- **the mesh and bearing forces: the element-scaled in-band error** (``probes.element_error``: each force channel
  low-passed at the case's band edge, max |x - x_ref| over the run divided by its element's largest in-band force
  swing -- a bearing: the largest of its three components --, max over the elements; no floor beyond the
  metric's own numerical zeros) of the run against the reference, both at every output sample (the reference's
  force channels are stored whole for it, ``<name>.inband.npz``: the decimated samples below miss the peaks and
  the swings), must be <= the error the run states (run.json ``response_error.stated``, its shadow windows') plus
  the reference's own uncertainty measured the same way (its step-halving difference, ``inband.uncertainty``), and
  the stated error <= the case's bound (``response_error.bound``). The output samples are point samples, not
  anti-aliased: where the run and the reference differ above the output's Nyquist frequency (out of band: a scheme
  may step the stiff modes loosely) that difference folds into the band and reads as in-band error, at any output
  rate below the model's stiffest modes (the shadow windows compare at rates that resolve them). Where the output
  does not resolve the band (the shipped cases: 200-2000 Hz samples, a 1500 Hz band) the low-pass leaves the samples
  as they are. The flexible pinion at 1500 rpm is the case (``benchmarks.output_band``): at 1 kHz the run's 2.92 kHz
  start ring folds into the band; the run is judged in band by its shadow windows (compared at the steps' rates and
  scaled by in-band swings, ``verify.run_swings``), and this check scales by the reference's swing on the samples
  (mesh 15.7 N, 3.32 N in band), so it reads its own figure only where the samples resolve what differs. A faster
  output does not make the samples judge the band: at 8 kHz the reference's own samples, low-passed, differ from the
  resolved reference in band by 0.0231 of the in-band swing (its rings at 6-9.5 kHz fold into the band).
- **every other compared channel, per channel** (``tolerances``, stored next to the baseline, on its decimated
  samples of the in-band signal: each channel low-passed at the band edge before it is decimated): a sample x
  passes when ``|x - x_ref| <= atol + rtol * |x_ref|`` with ``rtol = RTOL`` and ``atol`` =
  the case's bound x the channel's scale, plus the reference's step-halving difference. The scale of an element's
  channel is that element's largest swing of the same quantity (``element_quantity``: a bearing's Fx/Fy/Fz, its
  dx/dy/dz, rx/ry/rz, Mx/My/Mz; a mesh's force, its deflection), as the metric scales forces -- scaled by its own
  range, a quiet component of a swinging element failed while its element was within the contract (the flexible
  pinion's brg_B Fy at 10.3x: 32 N of range in the decimated samples). Of any other channel (a body's
  speed, angle or position, a shaft's, the generator's or a held torque) its own range. Why they are kept: the
  metric sees only the force channels and only relative to their swings; this check holds the steady levels (rtol:
  a static load, a held speed, a numerical-zero element the metric skips, the steady carrier spin whose elements
  are all numerical zeros), the deflections, tilts and moments of the same elements (the tilt stiffness acts
  through them), the speeds and the shaft torques, at the bound (not the stated error: the contract states no
  error for them). A channel that does not move (its scale below ``ZERO`` of its level) has ``atol = ZERO`` x its
  level; a numerical zero (its level below ``ZERO`` of the largest level of its unit in the run) has the floor
  ``ZERO`` x that scale. The force channels are checked this way too (at the bound they are looser than the
  metric wherever an element swings; they carry the levels).

Not compared (``not_compared``): a flexible body's modal coordinates (their basis is the eigensolver's choice) and
the accelerations (a difference quotient of the recorded speeds over each scheme's own step, or the linear map's
exact one: at the stiffest, out-of-band modes they differ by the quotient's own error, (omega h)^2 / 6 = 4 % at
the reference's omega_max h = 0.5; the speeds and the forces they load are compared); every sample must be finite;
the channel set, the sample times (decimated and whole), the status and the bound must match. Mode tables compare
natural frequencies with ``MODES_RTOL`` (an eigenvalue solve, not a time integration) and a floor ``ZERO`` x the
largest frequency for the rigid-body zeros; families must match. Time series are stored decimated (at most
``SAMPLES`` samples per channel, 7 significant digits) in ``benchmarks/baselines/<name>.json``, one channel per
line, the force channels whole in ``<name>.inband.npz`` (float64). The default test suite runs the ``fast`` items
(tests/test_regression.py); CI runs the whole set.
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
from mjdrive.transient.probes import element_error, force_elements, lowpass
from mjdrive.transient.run import run_case

ROOT = Path(__file__).resolve().parents[1]
BASELINES = ROOT / "benchmarks" / "baselines"
RTOL = 1e-4  # on the channel's value: a steady level (a static load, a held speed) every scheme keeps far closer
ZERO = 1e-6  # a range below this of the level, or a level below this of its unit's scale: numerical zero
MODES_RTOL = 1e-4  # the eigenvalues of K from central differences (the analytic check holds them to ~1e-6)
SAMPLES = 101
MAX_MODES = 40
REPORT_CHANNELS = 12  # failing channels printed per item (the worst first)


# found by these references (issue 28): the linear map (h 2.7e-5 s) missed the flexible pinion's start transient at
# 1500 rpm (bearing/brg_A/Fy_N at 8 ms 4019.6 N where RK4 reads 4070.3 N, while run.json stated 0.0083). Issue 24: a
# mandatory shadow window at the start checks it, scaled by the in-band swings (its Item)


@dataclass(frozen=True)
class Item:
    name: str
    model: str  # file name in models/
    case: str | None = None  # file name in models/cases/; None: the mode table
    fast: bool = False
    duration: float | None = None  # shorten a long case (the baseline says so)
    known: str | None = None  # a failure found and not yet mended (why, with numbers): reported, not counted;
    # strict: an item so marked that passes fails the set (take the mark away)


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
    # its 1 kHz samples cannot resolve the 1.5 kHz band (the run's 2.92 kHz start ring folds into it there); the run
    # is judged in band by its shadow windows, scaled by in-band swings (verify.run_swings: the default's start window
    # fails, 0.0191, and the redo is MuJoCo's converged stepping), this check on the samples (module docstring)
    Item("run_flexible_pinion_stage_1500rpm", "flexible_pinion_stage", "flexible_pinion_1500rpm", duration=0.2),
    # at rest under a torque ramp: the flexible pinion's elastic and helical (flank) response without the spin
    Item("run_flexible_pinion_stage_startup", "flexible_pinion_stage", "seed_startup", duration=0.2),
    Item("run_mw_three_stage_drivetrain_grid_fault", "mw_three_stage_drivetrain", "seed_grid_fault", duration=0.3),
)


def model_data(item: Item) -> dict:
    return read_yaml((ROOT / "models" / f"{item.model}.yaml").read_text())


def case_data(item: Item) -> dict:
    return read_yaml((ROOT / "models" / "cases" / f"{item.case}.yaml").read_text())


def item_case(item: Item, case: dict | None = None):
    """(LoadCase, case folder) of a run item (``case``: the case file's mapping edited; default the file)."""
    path = ROOT / "models" / "cases" / f"{item.case}.yaml"
    lc, case_dir = load_case(path)
    if case is not None:
        lc = type(lc).model_validate(case)
    if item.duration is not None:
        lc = lc.model_copy(update={"duration": item.duration})
    return lc, case_dir


def simulate(item: Item, data: dict | None = None, case: dict | None = None, **options) -> tuple[dict, dict]:
    """The item's run as stored in a baseline (``time_s``, ``channels`` decimated, ``status``; ``inband``: the mesh
    and bearing force channels at every output sample, ``time_s``, ``channels``, ``bandwidth_hz``) and its run.json;
    ``data``/``case``: the model's/case's mapping (default: the shipped files); ``options``: run_case's."""
    dt = md.parse_model(copy.deepcopy(data if data is not None else model_data(item)), base_dir=ROOT / "models")
    lc, case_dir = item_case(item, case)
    with tempfile.TemporaryDirectory() as tmp:
        res = run_case(dt, lc, case_dir=case_dir, out_dir=tmp, **options)
        t, ch = load_run(tmp)
        record = json.loads((Path(tmp) / "run.json").read_text())
    keep = np.unique(np.linspace(0, len(t) - 1, min(SAMPLES, len(t))).round().astype(int))
    forces = [n for cols in force_elements(list(ch)).values() for n in (list(ch)[c] for c in cols)]
    inband = {"bandwidth_hz": float(lc.bandwidth_hz), "time_s": t, "channels": {k: ch[k] for k in forces}}
    # the decimated samples of the in-band signal (``probes.lowpass`` at the band edge: nothing where the output does
    # not resolve the band), so that the per-channel check judges what the contract judges, not out-of-band rings
    names = list(ch)
    Y = lowpass(np.column_stack([ch[k] for k in names]), lc.output_rate_hz, lc.bandwidth_hz) if names else None
    return ({"kind": "run", "status": res.status, "duration_s": lc.duration, "time_s": t[keep],
             "channels": {k: Y[keep, i] for i, k in enumerate(names)}, "inband": inband}, record)


def compute(item: Item, data: dict | None = None, case: dict | None = None) -> dict:
    """The item's result as the check sees it: the mode table, or the run with the default scheme and its
    stated response error (``stated_error``)."""
    if item.case is None:
        dt = md.parse_model(copy.deepcopy(data if data is not None else model_data(item)), base_dir=ROOT / "models")
        r = md.normal_modes(md.build(dt))
        f = r.frequencies_hz[:MAX_MODES]
        fam = [mo.family for mo in r.modes for _ in range(mo.multiplicity)][:MAX_MODES]
        return {"kind": "modes", "tolerance": {"rtol": MODES_RTOL, "zero": ZERO},
                "frequencies_hz": [float(f"{x:.9g}") for x in f], "families": fam}
    result, record = simulate(item, data, case)
    result["stated_error"], result["bound"] = stated_error(record), error_bound(record)
    return result


def stated_error(record: dict) -> float:
    """The element-scaled in-band error a run states in run.json (``response_error.stated``: its largest shadow
    window's plus the accumulated phase; docs/transient.md); a run that states none: inf (it cannot pass)."""
    e = record.get("response_error", {}).get("stated")
    return float(e) if e is not None else float("inf")


def error_bound(record: dict) -> float:
    """The case's bound on that error (run.json ``response_error.bound``, the case's ``accuracy.response_error``)."""
    return float(record["response_error"]["bound"])


# ---- the tolerance
def unit(name: str) -> str:
    """The unit of a channel name ``<family>/<name>/<quantity>_<unit>``: ``body/ring/alpha_rad_s2`` -> ``rad_s2``."""
    last = name.rsplit("/", 1)[-1]
    return last.split("_", 1)[1] if "_" in last else last


def not_compared(name: str) -> bool:
    """A flexible body's modal coordinate ``flex/<body>/mode<k>_sqrtkg_m`` (its basis is the eigensolver's: sign,
    and any rotation within a repeated frequency: the pinion shaft's bending pairs swap between BLAS builds and
    thread counts) or an acceleration ``..._s2`` (module docstring); the physical channels that carry them are."""
    return (name.startswith("flex/") and "/mode" in name) or unit(name).endswith("_s2")


def unit_scales(channels: dict) -> dict[str, float]:
    """The largest level (max |x|) of each unit's channels."""
    scale: dict[str, float] = {}
    for name, x in channels.items():
        u = unit(name)
        scale[u] = max(scale.get(u, 0.0), float(np.max(np.abs(x), initial=0.0)))
    return scale


def element_quantity(name: str) -> str:
    """The group a channel is scaled with: an element's channels of one quantity, ``bearing/<b>/Fx_N`` ->
    ``bearing/<b>/F`` (its Fx, Fy, Fz alike; d, r, M likewise), ``mesh/<m>/force_N`` -> itself; any other channel
    (a body's, a shaft's, the generator's) is its own group."""
    kind, _, rest = name.partition("/")
    element, _, quantity = rest.rpartition("/")
    if kind == "bearing" and quantity[:1] in "FdrM" and quantity[1:2] in "xyz":
        return f"{kind}/{element}/{quantity[0]}"
    return name


def tolerances(channels: dict, uncertainty: dict, *, bound: float) -> dict:
    """The stored per-channel tolerance of a run baseline: ``{"rtol", "bound", "zero", "atol": {channel: atol}}``
    (module docstring: ``bound`` x the largest swing, peak to peak, of the channel's ``element_quantity`` group).
    ``channels``: the reference's (decimated) arrays; ``uncertainty``: per channel, what the reference is uncertain
    by (max over the samples)."""
    scale = unit_scales(channels)
    group: dict[str, float] = {}
    for name, x in channels.items():
        g = element_quantity(name)
        group[g] = max(group.get(g, 0.0), float(np.ptp(x)))
    atol = {}
    for name, x in channels.items():
        if not_compared(name):
            continue
        level, swing = float(np.max(np.abs(x), initial=0.0)), group[element_quantity(name)]
        if level <= ZERO * scale[unit(name)]:
            a = ZERO * scale[unit(name)]
        elif swing <= ZERO * level:
            a = ZERO * level
        else:
            a = bound * swing
        atol[name] = float(f"{max(a + uncertainty.get(name, 0.0), 1e-300) * (1 + 5e-4):.4g}")  # 4 digits, not less
    return {"rtol": RTOL, "bound": bound, "zero": ZERO, "atol": atol}


def inband_error(result: dict, reference: dict) -> tuple[float, str]:
    """(the element-scaled in-band error of a run's ``inband`` force channels against a reference's, both at every
    output sample; the worst channel) -- ``probes.element_error``, the contract's one metric, each element scaled by
    the reference's largest in-band swing over the run."""
    names = sorted(reference["channels"])
    if not names:
        return 0.0, ""
    Y = np.column_stack([np.asarray(result["channels"][n], float) for n in names])
    Y_ref = np.column_stack([np.asarray(reference["channels"][n], float) for n in names])
    return element_error(np.asarray(result["time_s"], float), Y, np.asarray(reference["time_s"], float), Y_ref,
                         names, float(reference["bandwidth_hz"]))


# ---- the comparison
def _values(x) -> np.ndarray:
    return np.array([float(v) for v in x], float)


def _worst(name: str, x: np.ndarray, ref: np.ndarray, atol: float, rtol: float, t: np.ndarray):
    """(ratio of the worst sample's error to its band, message) or None when the channel passes."""
    if x.shape != ref.shape:
        return np.inf, f"{name}: {x.size} values, baseline {ref.size}"
    if not np.all(np.isfinite(x)):
        return np.inf, f"{name}: {int(np.sum(~np.isfinite(x)))} values not finite"
    band = atol + rtol * np.abs(ref)
    ratio = np.abs(x - ref) / band
    i = int(np.argmax(ratio))
    if ratio[i] <= 1.0:
        return None
    when = f"t = {t[i]:.6g} s" if t is not None and i < len(t) else f"sample {i}"
    return float(ratio[i]), (f"{name}: {when} (sample {i}): {x[i]:.7g}, baseline {ref[i]:.7g}, allowed "
                             f"[{ref[i] - band[i]:.7g}, {ref[i] + band[i]:.7g}] (+-{band[i]:.3g}: {ratio[i]:.3g} x)")


def compare(result: dict, base: dict) -> list[str]:
    """The failures of ``result`` against the baseline ``base`` (empty: passes): the element-scaled in-band error of
    the force channels against the stated error, then the per-channel tolerance (module docstring); a failing
    channel is named with its worst sample's time, value and allowed band, the worst first."""
    if result["kind"] != base["kind"]:
        return [f"kind {result['kind']} vs baseline {base['kind']}"]
    if result["kind"] == "modes":
        return _compare_modes(result, base)
    out = [] if result["status"] == base["status"] else [f"status {result['status']} vs baseline {base['status']}"]
    tol = base["tolerance"]
    if "bound" in result and result["bound"] != tol["bound"]:
        out.append(f"the case's bound is {result['bound']:g}, the baseline's tolerance is built for {tol['bound']:g} "
                   "(refresh it)")
    if set(result["channels"]) != set(base["channels"]):
        out.append(f"channels: missing {sorted(set(base['channels']) - set(result['channels']))[:5]}, "
                   f"new {sorted(set(result['channels']) - set(base['channels']))[:5]}")
    t, t_ref = _values(result["time_s"]), _values(base["time_s"])
    bad_t = _worst("time_s", t, t_ref, 1e-12, 0.0, None)
    if bad_t:
        return out + [bad_t[1]]
    out += _compare_inband(result, base)
    fails = []
    for name in sorted(set(result["channels"]) & set(tol["atol"])):
        w = _worst(name, _values(result["channels"][name]), _values(base["channels"][name]), tol["atol"][name],
                   tol["rtol"], t_ref)
        if w:
            fails.append(w)
    fails.sort(key=lambda w: -w[0])
    return out + [m for _, m in fails]


def _compare_inband(result: dict, base: dict) -> list[str]:
    """The contract's check of a run: its element-scaled in-band error against the baseline's whole force channels
    <= its stated error + the reference's uncertainty, and the stated error <= the bound (module docstring)."""
    ref, run = base.get("inband"), result.get("inband")
    if ref is None or "channels" not in ref:
        return [f"the baseline has no in-band force channels ({INBAND_SUFFIX}; refresh it)"]
    if run is None:
        return ["the result has no in-band force channels (``simulate``)"]
    if set(run["channels"]) != set(ref["channels"]):
        return [f"in-band force channels: missing {sorted(set(ref['channels']) - set(run['channels']))[:5]}, "
                f"new {sorted(set(run['channels']) - set(ref['channels']))[:5]}"]
    bad_t = _worst("in-band time_s", _values(run["time_s"]), _values(ref["time_s"]), 1e-12, 0.0, None)
    if bad_t:
        return [bad_t[1]]
    e, where = inband_error(run, ref)
    stated = float(result.get("stated_error", base["tolerance"]["bound"]))
    bound = float(result.get("bound", base["tolerance"]["bound"]))
    unc = float(ref["uncertainty"])
    out = []
    if not e <= stated + unc:
        out.append(f"element-scaled in-band error {e:.3g} ({where}) > the stated {stated:.3g} + the reference's "
                   f"{unc:.3g} ({e / max(stated + unc, 1e-300):.3g} x)")
    if not stated <= bound:
        out.append(f"the run states {stated:.3g}, above the case's bound {bound:g}")
    return out


def _compare_modes(result: dict, base: dict) -> list[str]:
    f, ref = _values(result["frequencies_hz"]), _values(base["frequencies_hz"])
    out = []
    if f.shape != ref.shape:
        out.append(f"frequencies_hz: {f.size} modes, baseline {ref.size}")
    else:
        tol = base.get("tolerance", {"rtol": MODES_RTOL, "zero": ZERO})
        zero = tol["zero"] * ref.max(initial=0.0)
        band = np.where(ref <= zero, zero, 0.0) + tol["rtol"] * ref
        bad = np.flatnonzero(np.abs(f - ref) > band)
        out += [f"frequencies_hz: mode {i + 1}: {f[i]:.9g} Hz, baseline {ref[i]:.9g} (allowed +-{band[i]:.3g}, "
                f"{(f[i] - ref[i]) / max(ref[i], 1e-300):+.3g} relative)" for i in bad]
    if result["families"] != base["families"]:
        bad = [i + 1 for i, (a, b) in enumerate(zip(result["families"], base["families"])) if a != b]
        out.append(f"families differ at modes {bad[:10]}" if bad else "families: different number of modes")
    return out


INBAND_SUFFIX = ".inband.npz"  # a run baseline's force channels at every output sample (float64)


def baseline_path(item: Item) -> Path:
    return BASELINES / f"{item.name}.json"


def inband_path(item: Item) -> Path:
    return BASELINES / f"{item.name}{INBAND_SUFFIX}"


def load_baseline(item: Item) -> dict | None:
    """The stored baseline, a run's whole force channels (``inband_path``) put into its ``inband``."""
    path = baseline_path(item)
    if not path.exists():
        return None
    base = json.loads(path.read_text())
    if "inband" in base and inband_path(item).exists():
        with np.load(inband_path(item)) as z:
            names = [str(n) for n in z["names"]]
            base["inband"] = {**base["inband"], "time_s": z["time_s"], "channels": dict(zip(names, z["values"].T))}
    return base


def save_baseline(item: Item, base: dict) -> None:
    """Write a baseline: the JSON (``dumps``; its ``inband`` without the arrays) and the whole force channels."""
    BASELINES.mkdir(parents=True, exist_ok=True)
    inband = base.get("inband")
    record = dict(base)
    if inband is not None:
        record["inband"] = {k: v for k, v in inband.items() if k not in ("time_s", "channels")}
        names = sorted(inband["channels"])
        tmp = inband_path(item).with_suffix(".tmp.npz")
        np.savez_compressed(tmp, names=np.array(names), time_s=np.asarray(inband["time_s"], float),
                            values=np.column_stack([np.asarray(inband["channels"][n], float) for n in names]))
        tmp.replace(inband_path(item))
    atomic_write_text(baseline_path(item), dumps(record))


def check(item: Item, data: dict | None = None, case: dict | None = None) -> list[str]:
    """Failures of the item (its model/case edited to ``data``/``case`` when given) against its stored baseline."""
    base = load_baseline(item)
    if base is None:
        return [f"no baseline {baseline_path(item).relative_to(ROOT)} (python -m benchmarks.regression --refresh)"]
    return compare(compute(item, data, case), base)


def _digits(x) -> list:
    return [float(f"{v:.7g}") if np.isfinite(v) else repr(float(v)) for v in np.asarray(x, float)]


def dumps(result: dict) -> str:
    """JSON with one channel (or field, or channel's tolerance) per line: a diff shows which channel moved."""
    def block(key, mapping, conv):
        inner = [f" {json.dumps(n)}: {json.dumps(conv(x), separators=(',', ':'))}" for n, x in mapping.items()]
        return f"{json.dumps(key)}: {{\n" + ",\n".join(inner) + "\n}"

    lines = []
    for k, v in result.items():
        if k == "channels":
            lines.append(block(k, v, _digits))
        elif k == "tolerance" and "atol" in v:
            head = {a: b for a, b in v.items() if a != "atol"}
            lines.append(f"{json.dumps(k)}: {json.dumps(head, separators=(',', ':'))[:-1]},\n"
                         + block("atol", v["atol"], lambda x: x) + "}")
        elif k == "time_s":
            lines.append(f"{json.dumps(k)}: {json.dumps(_digits(v), separators=(',', ':'))}")
        else:
            lines.append(f"{json.dumps(k)}: {json.dumps(v, separators=(',', ':'))}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def run_checks(items) -> int:
    failed = known = 0
    for item in items:
        t0 = time.perf_counter()
        problems = check(item)
        if item.known is not None and problems:
            known += 1
            verdict = f"KNOWN FAIL, not counted: {item.known}"
        elif item.known is not None:
            failed += 1
            verdict = "FAIL: passes, but is marked known (take the mark away)"
        else:
            failed += bool(problems)
            verdict = "FAIL" if problems else "ok"
        print(f"{item.name}: {verdict} ({time.perf_counter() - t0:.1f} s)")
        for p in problems[:REPORT_CHANNELS]:
            print(f"    {p}")
        if len(problems) > REPORT_CHANNELS:
            print(f"    ... and {len(problems) - REPORT_CHANNELS} more")
    print(f"{len(items) - failed - known} passed, {failed} failed, {known} known (runs: against the RK4 reference, "
          f"the element-scaled in-band error <= the stated error + the reference's, and per channel atol = the bound "
          f"x its element's swing, rtol {RTOL:g}; modes: rtol {MODES_RTOL:g})")
    return 1 if failed else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="only the items the default test suite runs")
    ap.add_argument("--only", nargs="*", default=None, help="item names")
    ap.add_argument("--refresh", action="store_true",
                    help="recompute the references; refuses to overwrite a baseline that moved without --reason")
    ap.add_argument("--reason", default=None, help="why the moved baselines are accepted (recorded with them)")
    ap.add_argument("--mutations", action="store_true", help="the mutation score: each listed mutation must fail an item")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.only or ()) - {i.name for i in ITEMS})
    if unknown:
        print(f"--only: no item {unknown} (items: {', '.join(i.name for i in ITEMS)})", file=sys.stderr)
        return 2
    if args.reason is not None and not args.refresh:
        print("--reason goes with --refresh", file=sys.stderr)
        return 2
    items = [i for i in ITEMS if (not args.fast or i.fast) and (args.only is None or i.name in args.only)]
    if args.mutations:
        from benchmarks.regression_mutations import main as mutations

        return mutations()
    if args.refresh:
        from benchmarks.regression_reference import refresh

        return refresh(items, reason=args.reason)
    return run_checks(items)


if __name__ == "__main__":
    sys.exit(main())
