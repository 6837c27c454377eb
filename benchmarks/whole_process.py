"""Whole-process CPU of transient runs, split: preparation, loop, shadow windows, summary and files.

    python -m benchmarks.whole_process [MODEL:CASE[:DURATION[:BAND]] ...]

Each item is ``run_case`` of a shipped model and case (``DURATION``: the case cut to that many seconds, a grid fault
of the case moved to half of it; ``-`` keeps the case's; ``BAND``: its ``bandwidth_hz``, the output rate raised to
max(2 kHz, 4 x band) as in ``transient_perf``), timed with ``time.process_time()`` around the whole call and split by its
``run.json``: ``preparation_cpu_s`` (the build and the step choice's probes), ``cpu_s`` (the loop),
``verification.cpu_s`` (the shadow windows, with their share of the loop); the rest is the summary (each channel's
quasi-static reference at its peak) and the files. Printed per item: the scheme chosen, whether it is MuJoCo's
converged stepping verified by construction (``step_choice.reference_run``), the stated error, the whole process
in CPU-s per DOF per simulated second, and why the choice was made (``step_choice.whole_process``). Default items:
the seed grid fault (1 s and cut to 0.06 s), Lin & Parker N = 4 carrier spin, the NREL grid fault, and the seed grid
fault on NREL at 1.5 kHz (``transient_perf``'s case, issue 24's 0.003 CPU-s/DOF/s target).
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

import yaml

from mjdrive.description.case import LoadCase
from mjdrive.description.loader import load_model
from mjdrive.transient import run_case

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ("seed_two_stage_gearbox:seed_grid_fault", "seed_two_stage_gearbox:seed_grid_fault:0.06",
           "lin_parker_1999_n4:carrier_spin_60rpm", "nrel_5mw_drivetrain:nrel_grid_fault",
           "nrel_5mw_drivetrain:seed_grid_fault:-:1500")


def case_of(name: str, duration: float | None, band: float | None = None) -> LoadCase:
    data = yaml.safe_load((ROOT / "models" / "cases" / f"{name}.yaml").read_text())
    if band is not None:
        data.update(bandwidth_hz=band, output_rate_hz=max(2000.0, 4 * band))
    if duration is not None:
        data["duration"] = duration
        for term in data.get("generator", {}).get("torque_signal", {}).get("sum", []):
            if "grid_fault" in term:
                term["grid_fault"]["start"] = duration / 2
    return LoadCase.model_validate(data)


def measure(item: str) -> str:
    model, case, *rest = item.split(":")
    duration = float(rest[0]) if rest and rest[0] != "-" else None
    c = case_of(case, duration, float(rest[1]) if len(rest) > 1 else None)
    out = Path(tempfile.mkdtemp(prefix="mjdrive_whole_"))
    dm = load_model(ROOT / "models" / f"{model}.yaml")
    c0 = time.process_time()
    r = run_case(dm, c, case_dir=ROOT / "models" / "cases", out_dir=out)
    whole = time.process_time() - c0
    rec = json.loads((out / "run.json").read_text())
    v = rec["verification"]
    prep, ver = rec["preparation_cpu_s"], v.get("cpu_s", 0.0)
    rest_s = whole - prep - r.cpu_s - ver
    why = rec["step_choice"].get("whole_process", {}).get("why", "")
    return (f"{model} {case} {c.duration:g} s: {r.step.integrator} at {r.step.dt:.4g} s"
            f"{' (by construction)' if getattr(r.step, 'reference_run', False) else ''}; whole {whole:.3g} CPU-s = preparation {prep:.3g} "
            f"+ loop {r.cpu_s:.3g} + windows {ver:.3g} ({100 * v.get('cpu_share', 0.0):.3g} % of the loop) + summary "
            f"and files {rest_s:.3g}; {whole / (rec['n_dof'] * rec['time_reached_s']):.4g} CPU-s/DOF/s; stated error "
            f"{rec['response_error']['stated']:.3g}\n    why: {why}")


def main(argv=None) -> int:
    items = (sys.argv[1:] if argv is None else argv) or list(DEFAULT)
    for item in items:
        print(measure(item), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
