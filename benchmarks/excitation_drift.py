"""Where the excited NREL grid fault's error grows (issue 24): runs of the excited model
(models/nrel_5mw_drivetrain_excited.yaml, models/cases/nrel_grid_fault.yaml) at given schemes and steps, unchecked and
unverified, each against MuJoCo's RK4 of the same model over the whole run: the element-scaled in-band error
(``probes.element_error``, the reference's in-band swing) over the run and per 25 ms of it (the worst element there),
and the contact events mesh by mesh, aligned in time (``excitation_cost.compare_events``: the time difference in
output samples, the changes one list has and the other has not, with the reference's force there).

    python -m benchmarks.excitation_drift [--runs linear-local:1.282e-5,rk4:1.282e-5] [--reference-step 1.6026e-6]

The reference's own convergence: run it with ``--runs rk4:3.2051e-6`` (the shadow windows' step of a run at 1.28e-5 s).
``--duration S --output-rate HZ`` run the case shortened and sampled faster, and ``--decimate 5,10`` judges the
samples taken every 5th and 10th as well (no anti-alias filter: what a slower output rate records): how much of the
in-band error is out-of-band motion aliased into the band by the output's sampling.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.excitation_cost import compare_events
from mjdrive.transient import load_run, run
from mjdrive.transient.probes import ZERO_SWING, _inband, element_error, force_elements, swing

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"
SPAN = 0.025  # s: the table's rows


def _forces(ch):
    names = [k for k in ch if k.startswith(("mesh/", "bearing/")) and k.endswith("_N")]
    return names, np.column_stack([ch[k] for k in names])


def _run(name: str, integrator: str, h: float, case: Path, tmp: Path, model: Path = MODEL) -> Path:
    out = tmp / name
    r = run(model, case, out, integrator=integrator, time_step=h, unchecked=True, verify=False)
    print(f"{name}: {integrator} at {r.step.dt:.4g} s, {r.status}, time loop {r.cpu_s:.3g} CPU-s", flush=True)
    return out


def _table(t, Y, tr, Yr, names, band: float) -> None:
    a, b = _inband(t, Y, tr, Yr, band)
    ti = t[(t >= t[0] + 2 / band) & (t <= t[-1] - 2 / band)]
    top = float(np.abs(b).max())
    E, W = np.zeros(len(a)), np.array([""] * len(a), dtype=object)
    for e, cs in force_elements(names).items():
        sw = float(swing(b[:, cs]).max())
        if not sw > ZERO_SWING * top:
            continue
        d = np.abs(a[:, cs] - b[:, cs]).max(axis=1) / sw
        W[d > E] = e
        E = np.maximum(E, d)
    for t0 in np.arange(0.0, t[-1] - 1e-9, SPAN):
        m = (ti >= t0) & (ti < t0 + SPAN)
        if m.any():
            i = np.flatnonzero(m)[int(np.argmax(E[m]))]
            print(f"  {t0:.3f}-{t0 + SPAN:.3f} s: {E[i]:.3g} ({W[i]})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="linear-local:1.282051282e-5,rk4:1.282051282e-5",
                    help="comma-separated scheme:step of the runs judged")
    ap.add_argument("--reference-step", type=float, default=1.6025641025641e-6)
    ap.add_argument("--case", default=str(CASE))
    ap.add_argument("--model", default=str(MODEL), help="the model file (default: the excited NREL 5 MW)")
    ap.add_argument("--duration", type=float, default=None, help="the case shortened to this (s)")
    ap.add_argument("--output-rate", type=float, default=None, help="the case's output rate replaced (Hz)")
    ap.add_argument("--decimate", default="", help="comma-separated factors: also judge every k-th sample")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_exdrift_"))
    case = Path(a.case)
    if a.duration or a.output_rate:
        import yaml

        data = yaml.safe_load(case.read_text())
        data.update({k: v for k, v in (("duration", a.duration), ("output_rate_hz", a.output_rate)) if v})
        case = tmp / "case.yaml"
        case.write_text(yaml.safe_dump(data))
    model = Path(a.model)
    ref = _run("reference", "rk4", a.reference_step, case, tmp, model)
    tr, chr_ = load_run(ref)
    rec = json.loads((ref / "run.json").read_text())
    band, fs = rec["bandwidth_hz"], rec["output_rate_hz"]
    for spec in a.runs.split(","):
        integrator, h = spec.split(":")
        out = _run(spec.replace(":", "_"), integrator, float(h), case, tmp, model)
        t, ch = load_run(out)
        names, Y = _forces(ch)
        _, Yr = _forces(chr_)
        err, worst = element_error(t, Y, tr, Yr, names, band)
        print(f"  whole run: {err:.3g} ({worst})")
        for k in (int(x) for x in a.decimate.split(",") if x):
            e_k, w_k = element_error(t[::k], Y[::k], tr[::k], Yr[::k], names, band)
            print(f"  whole run, every {k}th sample ({fs / k:g} Hz): {e_k:.3g} ({w_k})")
        _table(t, Y, tr, Yr, names, band)
        ev = json.loads((out / "summary.json").read_text()).get("contact_events", [])
        ev_ref = json.loads((ref / "summary.json").read_text()).get("contact_events", [])
        print("  " + compare_events(ev, ev_ref, fs, tr, chr_).replace("\n", "\n  "))
    return 0


if __name__ == "__main__":
    sys.exit(main())
