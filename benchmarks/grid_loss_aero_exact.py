"""Does the linearised aerodynamic torque limit the grid-loss agreement? The free-rotor case on a small torsional
model (default: the ElastoDyn drive train with the edgewise blades) integrated outside the time loop, from the
model's own linear equations (`mjdrive.analysis.linear.linearise`: M, C, K and the rigid ties), twice:

- ``linearised``: the case's torque as the run applies it (`mjdrive.transient.rotor_aero`): Q(Omega_ref) - D (Omega -
  Omega_ref), D = -dQ/dOmega at the start (must reproduce `benchmarks.grid_loss_openfast` on the same model);
- ``exact``: Q(Omega, V, beta) of the Cq surface at the drive input's own speed at every evaluation.

    python -m benchmarks.grid_loss_aero_exact [--model models/nrel_5mw_elastodyn_edgewise.yaml]
        [--case models/cases/openfast_grid_loss_free_rotor.yaml]

scipy's LSODA at rtol 1e-8 (max step 5 ms); the low-speed-shaft torque is the catalogue's DTTorSpr channel, compared
with RotTorq by `mjdrive.loads.ring.compare_torque`. For models with few DOFs only (a dense solve per evaluation)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from mjdrive import build, load_model
from mjdrive.analysis.channels import catalogue
from mjdrive.analysis.linear import linearise
from mjdrive.analysis.steady import rigid_rotation
from mjdrive.description.case import load_case
from mjdrive.io.openfast import channel, read_openfast
from mjdrive.loads.ring import compare_torque, drop_time
from mjdrive.transient.generators import generator_model
from mjdrive.transient.rotor_aero import AeroRotor

ROOT = Path(__file__).resolve().parents[1]


def simulate(model: Path, case_path: Path, *, exact: bool, channel_name: str = "coupling/DTTorSpr/torque_Nm"):
    """(run times (n,), the shaft torque (n,)) of the case on the model, its aerodynamic torque ``exact`` or
    linearised."""
    case, _ = load_case(case_path)
    case_dir = case_path.resolve().parent
    dt = load_model(model)
    cdt = build(dt)
    rot, gen = dt.drive.input, dt.drive.output
    lin = linearise(cdt)
    T = lin.T
    M, C, K = (T.T @ X @ T for X in (lin.M, lin.C, lin.K))
    e_rot, e_gen = np.zeros(cdt.nv), np.zeros(cdt.nv)
    e_rot[cdt.components[rot].dofs["spin"]] = 1.0
    e_gen[cdt.components[gen].dofs["spin"]] = 1.0
    r = T.T @ rigid_rotation(cdt, rot)  # unit spin of the drive input
    g = generator_model(case.generator, gen, case_dir)
    g.attach(cdt)
    w_ref0 = None
    aero = AeroRotor(case.rotor.aerodynamics, case_dir, 0.0)
    w_ref0 = float(aero.reference(np.zeros(1))[0])
    D = aero.damping
    a_rot, a_gen = T.T @ e_rot, T.T @ e_gen

    def force(t, v):
        w = float(a_rot @ v)
        if exact:
            q_aero = float(aero.torque(np.array([t]), np.array([w]))[0])
        else:
            q_aero = float(aero.torque(np.array([t]))[0]) - D * (w - float(aero.reference(np.array([t]))[0]))
        return a_rot * q_aero + a_gen * float(g.signal_torque(np.array([t]))[0])

    Minv = np.linalg.inv(M)

    def rhs(t, y):
        n = len(M)
        x, v = y[:n], y[n:]
        return np.concatenate([v, Minv @ (force(t, v) - C @ v - K @ x)])

    v0 = r * w_ref0
    f0 = force(0.0, v0)
    acc = float(r @ f0) / float(r @ M @ r)  # the rigid rotation's acceleration; the twist that carries it
    x0 = np.linalg.lstsq(K, f0 - M @ r * acc - C @ v0, rcond=None)[0]
    ts = np.linspace(0.0, case.duration, int(round(case.duration * case.output_rate_hz)) + 1)
    sol = solve_ivp(rhs, (0.0, case.duration), np.concatenate([x0, v0]), t_eval=ts, rtol=1e-8, atol=1e-12,
                    max_step=0.005, method="LSODA")
    n = len(M)
    ch = catalogue(cdt)[channel_name]
    y = np.array([ch.value(T @ sol.y[:n, k], T @ sol.y[n:, k]) for k in range(len(ts))])
    return ts, y


def grid_loss_inputs(argv=None):
    """The command line of a one-DOF grid-loss benchmark (--model, --case) and the case's OpenFAST file: (arguments,
    the case's openfast signal, the file's record, the generator-torque drop's file time); the heading printed."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=str(ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml"))
    ap.add_argument("--case", default=str(ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"))
    a = ap.parse_args(argv)
    case, _ = load_case(Path(a.case))
    sig = case.generator.torque_signal.openfast
    rec = read_openfast(sig.file)
    event = drop_time(rec.time, channel(rec, "GenTq", "N-m"))
    print(f"{Path(a.model).name} / {Path(a.case).name}, 10 s after the drop at file time {event:g} s")
    return a, sig, rec, event


def main(argv=None) -> int:
    a, sig, rec, event = grid_loss_inputs(argv)
    for exact in (False, True):
        t, y = simulate(Path(a.model), Path(a.case), exact=exact)
        c = compare_torque(t, y, rec.time, channel(rec, "RotTorq", "N-m"), event, run_offset_s=sig.window[0])
        r = c.run
        print(f"{'exact' if exact else 'linearised':10s} aero torque: {r.frequency_hz:.3f} Hz, zeta {100 * r.damping_ratio:.2f} %, "
              f"minimum {r.minimum / 1e3:.0f} kN m, {r.reversals} reversals, DEL {r.del_m4 / 1e3:.0f} kN m, "
              f"RMS difference / RMS of RotTorq {c.rms_difference:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
