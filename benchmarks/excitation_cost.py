"""Cost of the gear-mesh excitation (issue 15): a grid-fault run of the NREL 5 MW model with every mesh
excited (rectangular TVMS wave from the contact ratio + 200 um backlash, models/nrel_5mw_drivetrain_excited.yaml)
against the constant-stiffness model (models/nrel_5mw_drivetrain.yaml), same case and bandwidth
(models/cases/nrel_grid_fault.yaml), measured side by side in one process.

    PYTHONPATH=$PWD python benchmarks/excitation_cost.py [--repeats 2] [--integrator midpoint]

The excited model is run once as a case runs (its step chosen by the probes), the constant one at the same
scheme and step (the excitation's own cost per step), then both ``--repeats - 1`` more times at that step;
the CPU time of the time loop (``RunResult.cpu_s``, without the step probes) is taken as the least over the
repeats, alternating the two models so that both see the same machine load. Prints the step, the CPU
seconds, their ratio (target <= 1.5), the constant model with its own choice (since the linear scheme follows
the carrier angles it takes this spinning case, which the excited model cannot), and the contact events of
the excited run.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from mjdrive.transient import run

ROOT = Path(__file__).resolve().parents[1]
MODELS = {"constant": ROOT / "models" / "nrel_5mw_drivetrain.yaml",
          "excited": ROOT / "models" / "nrel_5mw_drivetrain_excited.yaml"}
CASE = ROOT / "models" / "cases" / "nrel_grid_fault.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--case", default=str(CASE))
    ap.add_argument("--integrator", default=None, help="force a scheme (default: the probes' choice)")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_excost_"))
    cpu, steps = {k: [] for k in MODELS}, {}
    for rep in range(a.repeats):
        for name in ("excited", "constant"):  # the constant model at the excited run's scheme and step
            opts = {"integrator": a.integrator} if a.integrator else {}
            if rep or name == "constant":
                opts = {"time_step": steps["excited"][1], "integrator": steps["excited"][0], "unchecked": True}
            r = run(MODELS[name], a.case, tmp / f"{name}{rep}", **opts)
            if r.status != "completed":
                print(f"{name}: {r.status}: {r.message}")
                return 1
            steps.setdefault(name, (r.step.integrator, r.step.dt))
            cpu[name].append(r.cpu_s)
            print(f"{name:9s} run {rep}: {r.step.integrator} dt = {r.step.dt:.4g} s, time loop {r.cpu_s:.3f} CPU-s "
                  f"({r.cpu_s_per_dof_per_sim_s:.4g} CPU-s/DOF/sim-s)", flush=True)
    c, e = min(cpu["constant"]), min(cpu["excited"])
    print(f"CPU (least of {a.repeats}, the same scheme and step): constant stiffness {c:.3f} s, excited {e:.3f} s, "
          f"ratio {e / c:.3f} (target <= 1.5)")
    if not a.integrator:  # what the excitation costs a user: the constant model's own choice may be cheaper still
        r = run(MODELS["constant"], a.case, tmp / "constant_own")
        print(f"constant stiffness with its own choice: {r.step.integrator} dt = {r.step.dt:.4g} s, time loop "
              f"{r.cpu_s:.3f} CPU-s: the excited run costs {e / r.cpu_s:.3g}x that (the excitation is not linear: "
              "it takes the run off the linear scheme)")
    summary = json.loads((tmp / "excited0" / "summary.json").read_text())
    counts = {k: v for k, v in summary.get("contact_event_counts", {}).items() if v["changes"]}
    print(f"contact events of the excited run: {counts}")
    return 0 if e / c <= 1.5 else 1


if __name__ == "__main__":
    sys.exit(main())
