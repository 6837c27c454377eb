"""What each piece of rotor physics does to the free-rotor grid loss against OpenFAST's RotTorq, on the edgewise model
(the blades' collective edge mode as a disc on a spring to the hub), integrated outside the time loop from the model's
own linear equations (as `benchmarks.grid_loss_aero_exact`; the first row must reproduce
`python -m benchmarks.grid_loss_openfast --model models/nrel_5mw_elastodyn_edgewise.yaml`):

    python -m benchmarks.grid_loss_rotor_physics [--model models/nrel_5mw_elastodyn_edgewise.yaml]
        [--case models/cases/openfast_grid_loss_free_rotor.yaml]

Rows, each adding to the one before:
- ``as the run``: Q(Omega_ref) - D (Omega - Omega_ref) on the blades' disc, D = -dQ/dOmega at the start;
- ``spread over the span``: the same torque and damper on the sections (`mjdrive.mechanics.blade_modes.aero_shares`,
  section dampers chord x r from AeroDyn's blade file): the torque on g1 disc + (1 - g1) hub, the rank-one damper on
  the speed g1 psi' + (1 - g1) theta' and the rest, D (g2 - g1^2), on the edge spring;
- ``torque exact each step``: Q(Omega, V, beta) of the Cq surface and D(t) at the sections' own weighted speed (the
  damper then follows the pitch to feather: D rises 7x over the 4 s fit);
- ``+ edge lift damping``: the edge mode's direction leaves the rotor plane as the blades pitch (pitch + structural
  twist): the lift's damping of that component (`edgewise_lift_damping`, C_L,alpha 2 pi, no induction);
then sensitivities, not models: the generator-side inertia the file implies (4.44e6, `benchmarks.grid_loss_file_modes`),
the drive-shaft spring scaled to OpenFAST's ring frequency, DTTorDmp scaled to OpenFAST's damping.

scipy's solve_ivp (RK45, rtol 1e-7, max step 5 ms); metrics of `mjdrive.loads.ring.compare_torque`."""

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
from mjdrive.io.elastodyn import read_aerodyn_blade, read_blade
from mjdrive.io.openfast import channel, read_openfast
from mjdrive.loads.ring import compare_torque, drop_time
from mjdrive.mechanics.blade_modes import aero_shares, edgewise_lift_damping, edgewise_mode
from mjdrive.io.rotor_performance import read_rotor_table
from mjdrive.mechanics.rotor_aero import CqSurface, aero_damping
from mjdrive.transient.generators import generator_model
from mjdrive.transient.rotor_aero import AeroRotor

ROOT = Path(__file__).resolve().parents[1]
INPUTS = ROOT / "models" / "inputs"
SPAN, HUB_RADIUS, BLADES = 61.5, 1.5, 3  # Jonkman et al. 2009: rotor radius 63 m, hub radius 1.5 m
TORQUE = "coupling/DTTorSpr/torque_Nm"


class Blade:
    """The NREL 5 MW blade's edge mode (ElastoDyn's file) and sections (AeroDyn's chord, ElastoDyn's twist)."""

    def __init__(self):
        b = read_blade(INPUTS / "NRELOffshrBsline5MW_Blade.dat")
        self.mode = edgewise_mode(b.fraction, b.mass_per_length * b.adj_mass, b.edge_stiffness * b.adj_edge,
                                  b.shapes["BldEdgSh"], span=SPAN, hub_radius=HUB_RADIUS)
        self.shape, self.a = b.shapes["BldEdgSh"], self.mode.coupling / self.mode.modal_mass
        ad = read_aerodyn_blade(INPUTS / "NRELOffshrBsline5MW_AeroDyn_blade.dat")
        self.r = np.linspace(HUB_RADIUS, HUB_RADIUS + SPAN, 401)
        self.chord = np.interp(self.r - HUB_RADIUS, ad.span, ad.chord)
        self.twist = np.interp((self.r - HUB_RADIUS) / SPAN, b.fraction, b.twist_rad)
        self.shares = aero_shares(self.shape, span=SPAN, hub_radius=HUB_RADIUS, modal_ratio=self.a, radius=self.r,
                                  section_damping=self.chord * self.r)

    def lift_damping(self, pitch: float, omega: float, wind: float, density: float, induction: float) -> float:
        return edgewise_lift_damping(self.shape, span=SPAN, hub_radius=HUB_RADIUS, modal_ratio=self.a, blades=BLADES,
                                     radius=self.r, chord=self.chord, twist=self.twist, pitch=pitch,
                                     omega=max(omega, 0.0), wind=wind, density=density, induction=induction)


def induction_of(table_file):
    """(lambda, beta) -> the rotor's mean axial induction from the table's thrust coefficient (momentum theory,
    a = (1 - sqrt(1 - C_T)) / 2, C_T clipped to 0 ... 0.96: below the turbulent-wake state)."""
    table = read_rotor_table(table_file)
    ct = CqSurface(table.tsr, table.pitch_rad, table.ct)

    def a(lam: float, beta: float) -> float:
        c = float(np.clip(ct.coefficient(lam, beta, outside="linear"), 0.0, 0.96))
        return 0.5 * (1.0 - np.sqrt(1.0 - c))
    return a


def simulate(model: Path, case_path: Path, blade: Blade, *, spread=False, exact=False, lift=False, scale=None):
    """(run times, the shaft torque) of the case on the model; ``scale``: {'generator'|'shaft_k'|'shaft_c': factor}."""
    case, _ = load_case(case_path)
    case_dir = case_path.resolve().parent
    dt = load_model(model)
    scale = scale or {}
    if scale:
        data = dt.model_dump(mode="json")
        for c in data["components"]:
            if c["name"] == dt.drive.output and "generator" in scale:
                c["inertia"]["polar"] *= scale["generator"]
        for c in data["couplings"]:
            if c["name"] == "DTTorSpr":
                c["torsional"] *= scale.get("shaft_k", 1.0)
                c["torsional_damping"] *= scale.get("shaft_c", 1.0)
        from mjdrive.description.loader import parse_model
        dt = parse_model(data)
    cdt = build(dt)
    edge = next(c for c in dt.couplings if c.name == "blade_edgewise")
    disc, hub = dt.drive.input, next(n for n in edge.between if n != dt.drive.input)
    lin = linearise(cdt)
    T = lin.T
    M, C, K = (T.T @ X @ T for X in (lin.M, lin.C, lin.K))
    unit = lambda name: T.T @ np.eye(cdt.nv)[cdt.components[name].dofs["spin"]]  # noqa: E731
    e_disc, e_hub, e_gen = unit(disc), unit(hub), unit(dt.drive.output)
    g1 = blade.shares.torque if spread else 1.0
    u, v = g1 * e_disc + (1 - g1) * e_hub, e_disc - e_hub
    rel = (blade.shares.damping - blade.shares.torque ** 2) if spread else 0.0
    gen = generator_model(case.generator, dt.drive.output, case_dir)
    gen.attach(cdt)
    aero = AeroRotor(case.rotor.aerodynamics, case_dir, 0.0)
    D0, rho = aero.damping, aero.rho
    induction = induction_of(case.rotor.aerodynamics.file)
    Minv = np.linalg.inv(M)

    def force(t, qd):
        tt = np.array([t])
        w = float(u @ qd)
        if exact:
            Q = float(aero.torque(tt, np.array([w]))[0])
            D = float(aero_damping(aero.surface, np.array([w]), aero._wind(tt), aero.pitch(tt), radius=aero.R,
                                   density=rho)[0])
        else:
            Q, D = float(aero.torque(tt)[0]) - D0 * (w - float(aero.reference(tt)[0])), D0
        c_rel = D * rel
        if lift:
            V, beta = float(aero._wind(tt)[0]), float(aero.pitch(tt)[0])
            c_rel += blade.lift_damping(beta, w, V, rho, induction(w * aero.R / V, beta))
        return u * Q + e_gen * float(gen.signal_torque(tt)[0]) - v * c_rel * float(v @ qd)

    def rhs(t, y):
        n = len(M)
        return np.concatenate([y[n:], Minv @ (force(t, y[n:]) - C @ y[n:] - K @ y[:n])])

    r = T.T @ rigid_rotation(cdt, disc)
    v0 = r * float(aero.reference(np.zeros(1))[0])
    f0 = force(0.0, v0)
    acc = float(r @ f0) / float(r @ M @ r)
    x0 = np.linalg.lstsq(K, f0 - M @ r * acc - C @ v0, rcond=None)[0]
    ts = np.linspace(0.0, case.duration, int(round(case.duration * case.output_rate_hz)) + 1)
    sol = solve_ivp(rhs, (0.0, case.duration), np.concatenate([x0, v0]), t_eval=ts, rtol=1e-7, atol=1e-10,
                    max_step=0.005)
    n = len(M)
    ch = catalogue(cdt)[TORQUE]
    return ts, np.array([ch.value(T @ sol.y[:n, k], T @ sol.y[n:, k]) for k in range(len(ts))])


ROWS = [
    ("as the run (torque, D(start) on the disc)", {}),
    ("spread over the span", {"spread": True}),
    ("  + torque exact each step", {"spread": True, "exact": True}),
    ("  + edge lift damping as the blades pitch", {"spread": True, "exact": True, "lift": True}),
    ("sensitivity: generator side 4.44e6 kg m^2", {"spread": True, "exact": True, "lift": True,
                                                  "scale": {"generator": 4.437e6 / 5.0255e6}}),
    ("sensitivity: shaft spring x 0.925", {"spread": True, "exact": True, "lift": True, "scale": {"shaft_k": 0.925}}),
    ("sensitivity: DTTorDmp x 1.6", {"spread": True, "exact": True, "lift": True, "scale": {"shaft_c": 1.6}}),
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=str(ROOT / "models" / "nrel_5mw_elastodyn_edgewise.yaml"))
    ap.add_argument("--case", default=str(ROOT / "models" / "cases" / "openfast_grid_loss_free_rotor.yaml"))
    a = ap.parse_args(argv)
    case, _ = load_case(Path(a.case))
    sig = case.generator.torque_signal.openfast
    rec = read_openfast(sig.file)
    event = drop_time(rec.time, channel(rec, "GenTq", "N-m"))
    blade = Blade()
    s = blade.shares
    print(f"{Path(a.model).name} / {Path(a.case).name}, 10 s after the drop at file time {event:g} s")
    print(f"aero shares (section dampers chord x r): torque on the disc g1 = {s.torque:.4f}, g2 = {s.damping:.4f}, "
          f"on the edge spring D x {s.damping - s.torque ** 2:.4f}")
    ref = None
    print(f"{'':44s} {'Hz':>6s} {'zeta %':>7s} {'min kN m':>9s} {'rev':>4s} {'DEL kN m':>9s} {'RMS diff':>9s}")
    for label, kw in ROWS:
        t, y = simulate(Path(a.model), Path(a.case), blade, **kw)
        c = compare_torque(t, y, rec.time, channel(rec, "RotTorq", "N-m"), event, run_offset_s=sig.window[0])
        ref = c.reference
        r = c.run
        print(f"{label:44s} {r.frequency_hz:6.3f} {100 * r.damping_ratio:7.2f} {r.minimum / 1e3:9.0f} {r.reversals:4d} "
              f"{r.del_m4 / 1e3:9.0f} {c.rms_difference:9.3f}", flush=True)
    print(f"{'OpenFAST RotTorq':44s} {ref.frequency_hz:6.3f} {100 * ref.damping_ratio:7.2f} {ref.minimum / 1e3:9.0f} "
          f"{ref.reversals:4d} {ref.del_m4 / 1e3:9.0f}")
    print("acceptance (issue 26), one-DOF free rotor: frequency +-5 %, damping +-1 point, RMS difference <= 0.30")
    return 0


if __name__ == "__main__":
    sys.exit(main())
