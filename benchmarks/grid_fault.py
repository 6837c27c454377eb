"""The seed's fig. 6.18 comparison: peaks of a grid-fault start-up against a normal start-up.

    python -m benchmarks.grid_fault [--model models/mw_three_stage_drivetrain.yaml] [--pinion pinion3]
        [--pinion-torque coupling/flexible_coupling/torque_Nm]

Runs models/cases/seed_startup.yaml and seed_grid_fault.yaml and prints the peak pinion torque,
pinion angular acceleration, pinion axial displacement, generator torque and their ratios
(seed: pinion torque peak 2.5 kN m, 3.5 x below the generator's 9.1 kN m; pinion acceleration
peak 30 x the start-up's, on the seed's own turbine).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from mjdrive.transient import load_run, run

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=str(ROOT / "models" / "mw_three_stage_drivetrain.yaml"))
    ap.add_argument("--pinion", default="pinion3")
    ap.add_argument("--pinion-torque", default="coupling/flexible_coupling/torque_Nm")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_gf_"))
    peaks = {}
    for case in ("seed_startup", "seed_grid_fault"):
        r = run(a.model, ROOT / "models" / "cases" / f"{case}.yaml", tmp / case)
        if r.status != "completed":
            print(f"{case}: {r.status}: {r.message}")
            return 1
        _, ch = load_run(tmp / case)
        gen = next(k for k in ch if k.startswith("generator/"))
        keys = {"pinion torque [N m]": a.pinion_torque, "pinion acceleration [rad/s^2]": f"body/{a.pinion}/alpha_rad_s2",
                "pinion axial displacement [m]": f"body/{a.pinion}/z_m", "generator torque [N m]": gen}
        peaks[case] = {label: float(np.max(np.abs(ch[k]))) for label, k in keys.items()}
        print(f"{case}: {r.step.integrator}, dt = {r.step.dt:.3g} s, {r.cpu_s_per_dof_per_sim_s:.4g} CPU-s/DOF/sim-s")
    print(f"{'peak':32s} {'start-up':>12s} {'grid fault':>12s} {'ratio':>8s}")
    for label in peaks["seed_startup"]:
        s, g = peaks["seed_startup"][label], peaks["seed_grid_fault"][label]
        print(f"{label:32s} {s:12.4g} {g:12.4g} {g / s:8.3g}")
    gf = peaks["seed_grid_fault"]
    print(f"generator peak / pinion torque peak (grid fault): "
          f"{gf['generator torque [N m]'] / gf['pinion torque [N m]']:.3g} (seed: 3.5)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
