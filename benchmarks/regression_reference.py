"""The references of the regression benchmarks (benchmarks/regression.py) and their refresh.

    python -m benchmarks.regression --refresh [--only NAME ...] [--reason TEXT]

A run item's reference is MuJoCo's RK4 on the case's model, its coefficients refreshed every step, at
``h = output interval / n`` with omega_max h <= ``OMEGA_H`` (a fifth of RK4's stability limit 2.5 on the
stiffest mode of the run's model, ``schemes.get("rk4").stiffest``) and at h/2. RK4 is fourth order there: the h/2
run is stored and its uncertainty is taken as the h vs h/2 difference (per channel, max over the samples; it
bounds the h/2 run's error for any order >= 1); the force channels are kept at every output sample too
(``inband``), their uncertainty the element-scaled in-band error of the h run against the stored one (the metric
the check applies, ``regression.inband_error``). Where the model's carrier-dependent coefficients are refreshed
while it spins, they are frozen over each step: the scheme is first order in them (measured on the flexible
pinion at 1500 rpm: the bearing forces' h vs h/2 difference halves with h), so a third run at h/4 is made, the
stored reference is the Richardson extrapolation 2 x(h/4) - x(h/2), and its uncertainty the difference of that
and the extrapolation from (h, h/2) (in band: the extrapolation from (h, h/2) against the stored one).
``convergence`` in the baseline says what was run and how far inside the
tolerance the reference's own step-halving stays.

The refresh compares each new baseline with the stored one under the stored tolerance: an item that moved is
only written with ``--reason`` (what moved, by how much and why are recorded in its ``history``); an item
that did not move is left as it is; a new item is written. Mode tables are recomputed the same way. Exit 1
when a baseline moved without a reason (nothing written for it) or the default scheme fails its new reference.
"""

from __future__ import annotations

import datetime
import platform
import subprocess
import time

import mujoco
import numpy as np

import mjdrive as md
from benchmarks import regression as reg
from mjdrive.transient.run import prepare
from mjdrive.transient.schemes import get as scheme
from mjdrive.transient.stepping import rest_eigenvalues

OMEGA_H = scheme("rk4").stiffest / 5  # omega_max h of the reference: 0.5


def stiffest_mode(item: reg.Item, data: dict | None = None) -> tuple[float, bool, float]:
    """(omega_max rad/s of the run's model at rest, whether coefficients are refreshed while it spins, the
    output interval s)."""
    dt = md.parse_model(data if data is not None else reg.model_data(item), base_dir=reg.ROOT / "models")
    lc, case_dir = reg.item_case(item)
    lc = lc.with_options(integrator="rk4", time_step=1.0 / lc.output_rate_hz)
    p = prepare(dt, lc, case_dir, unchecked=True)
    s = rest_eigenvalues(p.cdt)  # as the step choice takes them
    first_order = bool(p.cdt.has_rotating_coefficients() and np.any(p.qvel0))
    return float(np.abs(s).max()), first_order, 1.0 / lc.output_rate_hz


def reference(item: reg.Item) -> dict:
    """The item's RK4 reference: ``time_s``, ``channels``, ``status``, ``uncertainty`` (per channel) and the
    ``convergence`` record (module docstring)."""
    wmax, first_order, interval = stiffest_mode(item)
    n = int(np.ceil(interval * wmax / OMEGA_H - 1e-9))
    steps = [interval / n / 2**k for k in range(3 if first_order else 2)]
    runs, cpu = [], []
    for h in steps:
        t0 = time.process_time()
        # its shadow windows off: the step halving is its check (the windows would be RK4 at half of each step again)
        runs.append(reg.simulate(item, integrator="rk4", time_step=h, unchecked=True, refresh_every=1, verify=False)[0])
        cpu.append(time.process_time() - t0)
    names = [k for k in runs[0]["channels"] if not reg.not_compared(k)]
    ch = [r["channels"] for r in runs]
    full = [r["inband"]["channels"] for r in runs]
    if first_order:
        extrap = [{k: 2 * b[k] - a[k] for k in names} for a, b in zip(ch, ch[1:])]
        best, unc = extrap[-1], {k: float(np.max(np.abs(extrap[1][k] - extrap[0][k]))) for k in names}
        whole = [{k: 2 * b[k] - a[k] for k in a} for a, b in zip(full, full[1:])]
    else:
        best, unc = {k: ch[-1][k] for k in names}, {k: float(np.max(np.abs(ch[1][k] - ch[0][k]))) for k in names}
        whole = full
    inband = {**runs[-1]["inband"], "channels": whole[-1]}
    u, where = reg.inband_error({**inband, "channels": whole[-2]}, inband)
    inband.update(uncertainty=float(f"{u:.4g}"), uncertainty_channel=where,
                  rate_hz=float(f"{1.0 / (inband['time_s'][1] - inband['time_s'][0]):.6g}"),
                  samples=len(inband["time_s"]))
    observed = _observed_order(ch, names) if first_order else None
    statuses = {r["status"] for r in runs}
    out = {**runs[-1], "channels": {**ch[-1], **best}, "status": statuses.pop() if len(statuses) == 1 else
           f"differs between the steps: {sorted(statuses)}"}
    out["uncertainty"] = unc
    out["inband"] = inband
    out["convergence"] = {
        "integrator": "rk4", "refresh_every": 1, "stiffest_mode_hz": float(f"{wmax / 2 / np.pi:.6g}"),
        "omega_max_h": float(f"{wmax * steps[0]:.4g}"), "time_steps_s": [float(f"{h:.6g}") for h in steps],
        "order": 1 if first_order else 4,
        "stored": "Richardson 2 x(h/4) - x(h/2): the coefficients frozen over a step while spinning (first order)"
                  if first_order else "the h/2 run (fourth order: its error is below the h vs h/2 difference)",
        "cpu_s": [round(c, 1) for c in cpu],
    }
    if observed is not None:
        out["convergence"]["observed_order"] = observed
    return out


def _observed_order(ch: list[dict], names: list[str]) -> dict:
    """log2 of the ratio of successive step-halving differences on the channel that moves most between h and h/2
    (relative to its range; channels that move, ``regression.ZERO``): 1 for a first-order scheme, 4 for RK4."""
    scale = reg.unit_scales({k: ch[-1][k] for k in names})

    def rel(k, a, b):
        x = ch[-1][k]
        level, swing = float(np.max(np.abs(x))), float(np.ptp(x))
        moves = level > reg.ZERO * scale[reg.unit(k)] and swing > reg.ZERO * level
        return float(np.max(np.abs(a[k] - b[k]))) / swing if moves else 0.0

    k = max(names, key=lambda n: rel(n, ch[0], ch[1]))
    if rel(k, ch[0], ch[1]) == 0.0:
        return {"channel": None, "order": None, "why": "no channel moves beyond round-off (a steady state)"}
    d1, d2 = (float(np.max(np.abs(a[k] - b[k]))) for a, b in zip(ch, ch[1:]))
    return {"channel": k, "differences": [float(f"{d1:.4g}"), float(f"{d2:.4g}")],
            "order": float(f"{np.log2(d1 / d2):.3g}") if d2 > 0 else None}


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=reg.ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def build_baseline(item: reg.Item) -> tuple[dict, list[str]]:
    """(the new baseline of the item, the default scheme's failures against it)."""
    if item.case is None:
        return reg.compute(item), []
    ref = reference(item)
    result, record = reg.simulate(item)  # the default scheme: checked against the new reference
    e, bound = reg.stated_error(record), reg.error_bound(record)
    tol = reg.tolerances(ref["channels"], ref["uncertainty"], bound=bound)
    measured = reg.inband_error(result["inband"], ref["inband"])[0]  # what the check reads of the default run
    conv = ref["convergence"]
    # how far inside the tolerance the reference's own step-halving stays (the largest ratio over the channels)
    ratios = {k: ref["uncertainty"][k] / (tol["atol"][k] + tol["rtol"] * float(np.min(np.abs(ref["channels"][k]))))
              for k in tol["atol"]}
    worst = max(ratios, key=ratios.get)
    conv.update(uncertainty_over_band_max=float(f"{ratios[worst]:.3g}"), uncertainty_over_band_channel=worst)
    base = {"kind": "run", "item": item.name, "model": item.model, "case": item.case, "duration_s": ref["duration_s"],
            "status": ref["status"], "reference": {"mujoco_version": mujoco.__version__, "mjdrive_commit": _git_commit(),
                                                   "python": platform.python_version(), **conv},
            "checked_scheme": {"scheme": record["step_choice"]["scheme"], "time_step_s": record["step_choice"]["time_step_s"],
                               "states_response_error": e, "element_error": float(f"{measured:.4g}")},
            "tolerance": tol, "inband": ref["inband"], "time_s": ref["time_s"], "channels": ref["channels"]}
    result["stated_error"], result["bound"] = e, bound
    return base, reg.compare(result, base)


def moved(new: dict, old: dict) -> list[str]:
    """What of ``new`` falls outside ``old``'s tolerance (``regression.compare``: channel, time, values, band)."""
    if "tolerance" not in old:
        return ["the stored baseline states no tolerance (the rule before issue 28): replaced as a whole"]
    if new["kind"] == "modes":
        return reg.compare(new, old) + _tolerance_changes(new["tolerance"], old["tolerance"])
    if "inband" not in old:
        return ["the stored baseline has no in-band force channels (the per-channel rule before issue 24 item 3): "
                "replaced as a whole"]
    # the new reference as a run whose stated error is its own uncertainty: the two agree within both
    probe = {**new, "stated_error": new["inband"]["uncertainty"], "bound": new["tolerance"]["bound"]}
    return reg.compare(probe, old) + _tolerance_changes(new["tolerance"], old["tolerance"])


def _tolerance_changes(new: dict, old: dict) -> list[str]:
    """The stored tolerance's changes (a rule or a stated error that changed is a change of the baseline too)."""
    out = [f"tolerance {k}: {old.get(k)} -> {new[k]}" for k in new if k != "atol" and new[k] != old.get(k)]
    if "atol" not in new:
        return out
    changed = [n for n in new["atol"] if n not in old["atol"]
               or abs(new["atol"][n] - old["atol"][n]) > 1e-3 * max(abs(old["atol"][n]), 1e-300)]
    if changed:
        n = changed[0]
        out.append(f"tolerance atol of {len(changed)} channels, e.g. {n}: {old['atol'].get(n)} -> {new['atol'][n]}")
    return out


def refresh(items, *, reason: str | None) -> int:
    """Recompute the items' baselines (module docstring); returns the exit status."""
    status = 0
    for item in items:
        t0 = time.perf_counter()
        base, default_fails = build_baseline(item)
        old = reg.load_baseline(item)
        what = moved(base, old) if old is not None else ["new item"]
        took = f"{time.perf_counter() - t0:.1f} s"
        if old is not None and not what:
            print(f"{item.name}: unchanged within its tolerance, kept ({took})")
        elif old is not None and reason is None:
            status = 1
            print(f"{item.name}: MOVED, not written (give --reason to accept) ({took})")
        else:
            entry = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                     "reason": reason or "first baseline", "mujoco_version": mujoco.__version__,
                     "moved": len(what) if old is not None else 0, "worst": what[0] if old is not None else ""}
            base["history"] = (old or {}).get("history", []) + [entry]
            reg.save_baseline(item, base)
            print(f"{item.name}: written ({took}){': ' + str(len(what)) + ' changes' if old else ''}")
        for w in what[: reg.REPORT_CHANNELS] if old is not None else ():
            print(f"    moved: {w}")
        if item.case is not None:
            c = base["reference"]
            print(f"    reference: rk4 at {c['time_steps_s']} s (omega_max h {c['omega_max_h']}, stiffest mode "
                  f"{c['stiffest_mode_hz']} Hz), order {c['order']}; its step-halving uncertainty <= "
                  f"{c['uncertainty_over_band_max']} of the band ({c['uncertainty_over_band_channel']}); "
                  f"cpu {c['cpu_s']} s; in band: {base['inband']['samples']} samples at {base['inband']['rate_hz']:g} Hz, "
                  f"uncertainty {base['inband']['uncertainty']:.3g} ({base['inband']['uncertainty_channel']}); the default "
                  f"{base['checked_scheme']['scheme']} states {base['checked_scheme']['states_response_error']:.3g}, "
                  f"measures {base['checked_scheme']['element_error']:.3g}"
                  + (f"; observed order {c['observed_order']['order']} ({c['observed_order']['channel']})"
                     if "observed_order" in c else ""))
        for f in default_fails[: reg.REPORT_CHANNELS]:
            print(f"    default scheme fails the new reference: {f}")
        status = status or bool(default_fails)
    return status
