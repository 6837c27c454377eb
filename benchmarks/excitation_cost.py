"""Cost and accuracy of the gear-mesh excitation (issues 15 and 24): a grid-fault run of the NREL 5 MW model with every
mesh excited (rectangular TVMS wave from the contact ratio + 200 um backlash, models/nrel_5mw_drivetrain_excited.yaml)
against the constant-stiffness model (models/nrel_5mw_drivetrain.yaml), same case and bandwidth
(models/cases/nrel_grid_fault.yaml), measured side by side in one process.

    python -m benchmarks.excitation_cost [--repeats 2] [--integrator NAME] [--no-reference]

1. The excited model as a case runs (its scheme and step chosen by the probes, its shadow windows enforced: a failed
   window redoes it), then the constant model with its own choice (what a user of the constant model pays); then both
   ``--repeats - 1`` more times at their steps, alternating so that both see the same machine load. The CPU time of
   the time loop (``RunResult.cpu_s``, without the probes and the shadow windows) is the least over the repeats;
   printed: each run's scheme, step, loop CPU, the shadow windows' largest error, and the ratio excited / constant
   (target <= 2, issue 24).
2. The excited model's own MuJoCo RK4 (at the shadow windows' step, omega h = 2 at the stiffest root) over the whole
   run: the chosen run's element-scaled in-band error against it (``probes.element_error``, with the default swing
   and with the peak-to-peak swing) and its contact events against RK4's, event by event (target: the same changes,
   each within one output sample). ``--no-reference`` skips it.
3. Each model's whole process (``whole_process``: the first, chosen run, its probes, redos and windows included),
   split per attempt into preparation and probes, loop, shadow windows, summary and files; and their ratio.

    python -m benchmarks.excitation_cost --converged 1.3888888889e-5,6.9444444444e-6 [--reference-step 1.645e-6]

runs the excited model as MuJoCo's converged stepping at each step (RK4 checked by RK4 at half its step over the whole
run) and says whether the stated error covers the run's against a finer RK4 (``converged_runs``).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mjdrive.transient import load_run, run
from mjdrive.transient.probes import element_error, force_elements
from mjdrive.transient.verify import VerificationError

ROOT = Path(__file__).resolve().parents[1]
MODELS = {"constant": ROOT / "models" / "nrel_5mw_drivetrain.yaml",
          "excited": ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"}
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"


def _attempt_split(out: Path, whole: float, since: float) -> dict:
    """One attempt's CPU split from its run.json (written before a failed window raises): the preparation and the
    probes, the loop, the shadow windows, the rest (summary, files); an attempt whose probes failed wrote none (the
    file is older than ``since``, a wall-clock time)."""
    f = out / "run.json"
    if not f.exists() or f.stat().st_mtime < since:
        return {"scheme": "?", "dt": float("nan"), "preparation": whole, "loop": 0.0, "windows": 0.0, "rest": 0.0,
                "whole": whole, "window_error": float("nan")}
    rec = json.loads(f.read_text())
    prep, loop, ver = rec["preparation_cpu_s"], rec["cpu_s"], rec["verification"].get("cpu_s", 0.0) or 0.0
    return {"scheme": rec["step_choice"]["scheme"], "dt": rec["step_choice"]["time_step_s"], "preparation": prep,
            "loop": loop, "windows": ver, "rest": whole - prep - loop - ver, "whole": whole,
            "window_error": rec["verification"].get("max_error", float("nan"))}


def whole_process(fn, *args, **kw):
    """(fn's result or the exception it raised, the whole call's CPU-s, one split per attempt): ``run.run_case``'s
    attempts (a failed shadow window redoes the run) timed one by one around ``run._run_case``."""
    run_module = importlib.import_module("mjdrive.transient.run")  # the module (the package exports its ``run``)
    attempts, inner = [], run_module._run_case

    def timed(*a, **k):
        c0, w0 = time.process_time(), time.time()
        try:
            return inner(*a, **k)
        finally:
            attempts.append(_attempt_split(Path(k["out_dir"]), time.process_time() - c0, w0))

    run_module._run_case = timed
    c0 = time.process_time()
    try:
        result = fn(*args, **kw)
    except VerificationError as e:
        result = e
    finally:
        run_module._run_case = inner
    return result, time.process_time() - c0, attempts


def split_text(name: str, whole: float, attempts: list[dict]) -> str:
    parts = {k: sum(a[k] for a in attempts) for k in ("preparation", "loop", "windows", "rest")}
    rows = "".join(f"\n    attempt {i + 1}: {a['scheme']} at {a['dt']:.4g} s: preparation and probes "
                   f"{a['preparation']:.3g} + loop {a['loop']:.3g} + windows {a['windows']:.3g} (largest "
                   f"{a['window_error']:.3g}) + summary and files {a['rest']:.3g} = {a['whole']:.3g} CPU-s"
                   for i, a in enumerate(attempts))
    return (f"{name} whole process {whole:.3g} CPU-s = preparation and probes {parts['preparation']:.3g} + loop "
            f"{parts['loop']:.3g} + windows {parts['windows']:.3g} + summary and files {parts['rest']:.3g} + between "
            f"attempts {whole - sum(parts.values()):.3g}, {len(attempts)} attempt(s):{rows}")


def _run(name, case, out, opts, wholes=None):
    r, whole, attempts = whole_process(run, MODELS[name], case, out, **opts)
    if wholes is not None:
        wholes[name] = whole
        print(split_text(name, whole, attempts), flush=True)
    if isinstance(r, VerificationError):
        print(f"{name}: {r}")
        return None
    rec = json.loads((out / "run.json").read_text())
    v = rec["verification"]
    print(f"{name:9s} {r.step.integrator} dt = {r.step.dt:.4g} s, time loop {r.cpu_s:.3f} CPU-s "
          f"({r.cpu_s_per_dof_per_sim_s:.4g} CPU-s/DOF/sim-s), shadow windows max {v.get('max_error', float('nan')):.3g} "
          f"(enforced {v.get('enforced')}), redone {[(x['scheme'], round(x['time_step_s'], 9), round(x['error'], 4)) for x in v.get('redone', [])]}",
          flush=True)
    return r


def _forces(ch):
    names = [k for k in ch if k.startswith(("mesh/", "bearing/")) and k.endswith("_N")]
    return names, np.column_stack([ch[k] for k in names])


def _reference(a, tmp: Path, chosen: Path, band: float, fs: float) -> None:
    """The chosen excited run against the excited model's own RK4 over the whole run."""
    rec = json.loads((chosen / "run.json").read_text())
    if "reference" in rec["verification"] and "by_construction" not in rec["verification"]:
        h = float(rec["verification"]["reference"].split()[2])  # "rk4 at H s"
        print(f"reference: MuJoCo RK4 at {h:.4g} s on the excited model (the shadow windows' step)", flush=True)
    else:  # the run is MuJoCo's converged stepping, verified by construction: checked against RK4 at a quarter step
        h = rec["step_choice"]["time_step_s"] / 4
        print(f"reference: MuJoCo RK4 at {h:.4g} s on the excited model (the run is RK4, verified by construction: "
              "a quarter of its step)", flush=True)
    r = run(MODELS["excited"], a.case, tmp / "rk4", integrator="rk4", time_step=h, unchecked=True, verify=False)
    t, ch = load_run(chosen)
    tr, chr_ = load_run(tmp / "rk4")
    names, Y = _forces(ch)
    _, Yr = _forces(chr_)
    err, worst = element_error(t, Y, tr, Yr, names, band)
    p2p = {e: float(max(np.ptp(Yr[:, c]) for c in cs)) for e, cs in force_elements(names).items()}
    err2, worst2 = element_error(t, Y, tr, Yr, names, band, swings=p2p)
    print(f"whole run against RK4 ({r.cpu_s:.3g} CPU-s): element-scaled in-band error {err:.3g} ({worst}); "
          f"with the peak-to-peak swing {err2:.3g} ({worst2}) (target <= 1e-2)")
    ev = json.loads((chosen / "summary.json").read_text()).get("contact_events", [])
    ev_ref = json.loads((tmp / "rk4" / "summary.json").read_text()).get("contact_events", [])
    print(compare_events(ev, ev_ref, fs, tr, chr_))


UNMATCHED_SAMPLES = 3.0  # the alignment's cost of a change one list has and the other has not (output samples)


def _align(a: list[dict], b: list[dict], fs: float) -> tuple[list[tuple[int, int]], list[int], list[int]]:
    """The least-cost alignment of two lists of one mesh's changes (dynamic programming): a pair of the same change
    costs its time difference in output samples, a change left unmatched ``UNMATCHED_SAMPLES``. (pairs, the
    unmatched of a, of b)."""
    n, m = len(a), len(b)
    D = np.full((n + 1, m + 1), np.inf)
    D[0, :] = UNMATCHED_SAMPLES * np.arange(m + 1)
    D[:, 0] = UNMATCHED_SAMPLES * np.arange(n + 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            x, y = a[i - 1], b[j - 1]
            pair = abs(x["time_s"] - y["time_s"]) * fs if (x["from"], x["to"]) == (y["from"], y["to"]) else np.inf
            D[i, j] = min(D[i - 1, j - 1] + pair, D[i - 1, j] + UNMATCHED_SAMPLES, D[i, j - 1] + UNMATCHED_SAMPLES)
    pairs, ua, ub, i, j = [], [], [], n, m
    while i or j:
        x, y = (a[i - 1], b[j - 1]) if i and j else (None, None)
        if x is not None and (x["from"], x["to"]) == (y["from"], y["to"]) \
                and np.isclose(D[i, j], D[i - 1, j - 1] + abs(x["time_s"] - y["time_s"]) * fs):
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
        elif i and np.isclose(D[i, j], D[i - 1, j] + UNMATCHED_SAMPLES):
            ua.append(i - 1)
            i -= 1
        else:
            ub.append(j - 1)
            j -= 1
    return pairs[::-1], ua[::-1], ub[::-1]


def compare_events(ev: list[dict], ev_ref: list[dict], fs: float, t_ref=None, ch_ref=None) -> str:
    """The run's contact events against the reference's, mesh by mesh, aligned in time (``_align``: a change one
    list has and the other has not is unmatched and does not shift the rest): the matched ones' largest time
    difference in output samples, and each unmatched one with the reference's mesh force at its sample and the one
    before (``ch_ref`` at ``t_ref``): near zero where the reference's state sits at the band's edge, a grazing
    contact that any error of the run's state moves across the edge."""
    worst, extra = 0.0, []
    for mesh in sorted({e["mesh"] for e in ev + ev_ref}):
        a = [e for e in ev if e["mesh"] == mesh]
        b = [e for e in ev_ref if e["mesh"] == mesh]
        pairs, ua, ub = _align(a, b, fs)
        worst = max([worst] + [abs(a[i]["time_s"] - b[j]["time_s"]) * fs for i, j in pairs])
        for who, rows in (("run", [a[i] for i in ua]), ("RK4", [b[j] for j in ub])):
            for e in rows:
                f = ""
                if ch_ref is not None and f"mesh/{mesh}/force_N" in ch_ref:
                    y = np.asarray(ch_ref[f"mesh/{mesh}/force_N"])
                    k = int(np.argmin(np.abs(np.asarray(t_ref) - e["time_s"])))
                    f = f", RK4's force there {np.round(y[max(k - 1, 0):k + 1], 1).tolist()} N (swing {np.ptp(y):.3g} N)"
                extra.append(f"{who} only: {mesh} {e['from']} -> {e['to']} at {e['time_s']:.5g} s{f}")
    same = [(e["mesh"], e["from"], e["to"]) for e in ev] == [(e["mesh"], e["from"], e["to"]) for e in ev_ref]
    return (f"contact events: {len(ev)} in the run, {len(ev_ref)} in RK4's, the same changes in order: {same}; "
            f"aligned mesh by mesh: largest time difference {worst:.3g} output samples (target <= 1), "
            f"unmatched: {len(extra)}" + "".join(f"\n  {x}" for x in extra))


def converged_runs(a, tmp: Path) -> int:
    """``--converged H1,H2``: the excited model run as MuJoCo's converged stepping at each step (what the choice or a
    redo takes, ``run._run_case(converged=...)``: RK4, its windows over the run against RK4 at half its step, stating
    ``SELF_CHECK_FACTOR`` x the difference), then each against one RK4 reference at ``--reference-step``: whether the
    stated error covers the run's."""
    from mjdrive.description.case import load_case
    from mjdrive.description.loader import load_model

    dm = load_model(MODELS["excited"])
    case, case_dir = load_case(Path(a.case))
    runs = []
    for h in (float(x) for x in a.converged.split(",")):
        out = tmp / f"converged_{h:.4g}"
        kw = dict(case_dir=case_dir, out_dir=out, csv=False, time_step=None, bandwidth_hz=None, integrator=None,
                  progress=None, stop_after_s=None, refresh_every=10, unchecked=False, sources=None, rho_inf=None,
                  verify=True, converged=(h, "benchmarks.excitation_cost --converged"))
        rm = importlib.import_module("mjdrive.transient.run")
        r, whole, attempts = whole_process(lambda *x, **k: rm._run_case(*x, **k), dm, case, **kw)  # timed by attribute
        rec = json.loads((out / "run.json").read_text())
        print(split_text(f"converged stepping at {h:.4g} s:", whole, attempts[-1:]) +
              f"\n    stated {rec['response_error']['stated']:.3g}, status {rec['status']}", flush=True)
        runs.append((h, out, rec))
    ref = tmp / "rk4"
    run(MODELS["excited"], a.case, ref, integrator="rk4", time_step=a.reference_step, unchecked=True, verify=False)
    tr, chr_ = load_run(ref)
    _, Yr = _forces(chr_)
    ev_ref = json.loads((ref / "summary.json").read_text()).get("contact_events", [])
    bad = 0
    for h, out, rec in runs:
        t, ch = load_run(out)
        names, Y = _forces(ch)
        err, worst = element_error(t, Y, tr, Yr, names, rec["bandwidth_hz"])
        stated = rec["response_error"]["stated"]
        covered = err <= stated or rec["status"] != "completed"  # an unverified run claims nothing
        bad += not covered
        ev = json.loads((out / "summary.json").read_text()).get("contact_events", [])
        print(f"converged stepping at {h:.4g} s ({rec['status']}): stated {stated:.3g}, against RK4 at "
              f"{a.reference_step:.4g} s {err:.3g} ({worst}): {'covered' if covered else 'NOT COVERED'}\n  "
              + compare_events(ev, ev_ref, rec["output_rate_hz"], tr, chr_))
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--case", default=str(CASE))
    ap.add_argument("--integrator", default=None, help="force a scheme on the excited model (default: the choice)")
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--converged", default=None, help="steps H1,H2: MuJoCo's converged stepping at each, its stated "
                    "error against RK4 at --reference-step (no comparison with the constant model)")
    ap.add_argument("--reference-step", type=float, default=0.0005 / 304)
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_excost_"))
    if a.converged:
        return converged_runs(a, tmp)
    cpu, steps, wholes = {k: [] for k in MODELS}, {}, {}
    for rep in range(a.repeats):
        for name in ("excited", "constant"):
            opts = {"integrator": a.integrator} if a.integrator and name == "excited" else {}
            if rep:
                opts = {"time_step": steps[name][1], "integrator": steps[name][0], "unchecked": True, "verify": False}
            r = _run(name, a.case, tmp / f"{name}{rep}", opts, None if rep else wholes)
            if r is None or r.status != "completed":
                return 1
            steps.setdefault(name, (r.step.integrator, r.step.dt))
            cpu[name].append(r.cpu_s)
    c, e = min(cpu["constant"]), min(cpu["excited"])
    print(f"CPU (least of {a.repeats}, each model its own chosen, verified scheme and step): constant stiffness {c:.3f} s "
          f"({steps['constant'][0]} at {steps['constant'][1]:.4g} s), excited {e:.3f} s ({steps['excited'][0]} at "
          f"{steps['excited'][1]:.4g} s), ratio {e / c:.3g} (target <= 2)")
    print(f"whole process (the first, chosen run of each, probes, redos and windows included): constant stiffness "
          f"{wholes['constant']:.3g} CPU-s, excited {wholes['excited']:.3g} CPU-s, ratio "
          f"{wholes['excited'] / wholes['constant']:.3g}")
    summary = json.loads((tmp / "excited0" / "summary.json").read_text())
    counts = {k: v for k, v in summary.get("contact_event_counts", {}).items() if v["changes"]}
    print(f"contact events of the excited run: {counts}")
    if not a.no_reference:
        rec = json.loads((tmp / "excited0" / "run.json").read_text())
        _reference(a, tmp, tmp / "excited0", rec["bandwidth_hz"], rec["output_rate_hz"])
    return 0 if e / c <= 2 else 1


if __name__ == "__main__":
    sys.exit(main())
