"""CPU cost of transient runs beside DADS (seed table E.1: 0.8 CPU-s per DOF per simulated second).

    python -m benchmarks.transient_perf [--duration 0.5]

Runs the seed's grid-fault case (generator torque ramp and fault, rotor held by a flywheel, seed
mesh damping) at the automatically chosen integrator and step, recording every channel, on
lin_parker_1999_n4 at rigid level, seed_two_stage_gearbox, mw_three_stage_drivetrain (74 DOF) and a
synthetic 72-DOF helical gear train.
The issue's target is <= 0.01 CPU-s per DOF per simulated second.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import yaml

from benchmarks.perf import synthetic_gear_train
from mjdrive.transient import run

ROOT = Path(__file__).resolve().parents[1]
DADS = 0.8


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=0.5)
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_perf_"))
    case = yaml.safe_load((ROOT / "models" / "cases" / "seed_grid_fault.yaml").read_text())
    case["duration"] = args.duration
    case["generator"]["torque_signal"]["sum"][1]["grid_fault"]["start"] = min(0.5, args.duration / 2)
    case_rigid = dict(case, level="rigid", name="perf_rigid")
    (tmp / "case.yaml").write_text(yaml.safe_dump(case))
    (tmp / "case_rigid.yaml").write_text(yaml.safe_dump(case_rigid))
    synth = synthetic_gear_train(72)
    synth["drive"] = {"input": "shaft0", "output": f"shaft{len(synth['components']) - 1}"}
    (tmp / "synthetic.yaml").write_text(yaml.safe_dump(synth))
    rows = [("lin_parker_1999_n4 (rigid)", ROOT / "models" / "lin_parker_1999_n4.yaml", tmp / "case_rigid.yaml"),
            ("seed_two_stage_gearbox", ROOT / "models" / "seed_two_stage_gearbox.yaml", tmp / "case.yaml"),
            ("mw_three_stage_drivetrain", ROOT / "models" / "mw_three_stage_drivetrain.yaml", tmp / "case.yaml"),
            (f"synthetic {synth['name']}", tmp / "synthetic.yaml", tmp / "case.yaml")]
    print(f"{'model':34s} {'DOF':>4s} {'integrator':>10s} {'dt [s]':>10s} {'CPU-s/DOF/sim-s':>16s} {'vs DADS':>8s}  status")
    worst = 0.0
    for label, model, case_file in rows:
        r = run(model, case_file, tmp / label.split()[0])
        info = json.loads((r.out_dir / "run.json").read_text())
        print(f"{label:34s} {info['n_dof']:4d} {r.step.integrator:>10s} {r.step.dt:10.3g} "
              f"{r.cpu_s_per_dof_per_sim_s:16.4g} {DADS / r.cpu_s_per_dof_per_sim_s:7.0f}x  {r.status}")
        worst = max(worst, r.cpu_s_per_dof_per_sim_s)
    print(f"DADS (seed table E.1): {DADS} CPU-s per DOF per simulated second; target here <= 0.01, worst {worst:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
