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
the drive-shaft spring scaled to OpenFAST's ring frequency, DTTorDmp scaled to OpenFAST's damping;
then the blades' modes in their pitched frame (`simulate_pitched`, `mjdrive.mechanics.blade_modes.PitchedModes`):
collective edge and first flap modal DOFs with ElastoDyn's twisted shape functions, their coupling to the hub
turning with the file's pitch (Lagrange's equations with the pitch prescribed), the torque and thrust of the Cq and
Ct surfaces on the sections' in-plane and out-of-plane speeds; its first row (pitch and twist zero, no flap) must
reproduce ``+ torque exact each step``. Each prints the modes' tip deflection at the ring against the file's
IPDefl1 / OoPDefl1 (raw 0.114 / 0.115 m per MN m at +162.5 / -57.9 deg, `benchmarks.grid_loss_file_modes`; high-passed at
0.8 Hz 0.0806 / 0.0007, `benchmarks.grid_loss_ring_budget`). The rows ``+ Cq beyond the table from the BEM`` and
``edge + flap turning, Cq, Ct beyond the table: BEM`` take the table extended by the quasi-steady BEM of the airfoils'
polars below lambda 2 and above 30 deg pitch (`extended_surfaces`, `bem_rotor`, `mjdrive.mechanics.bem`).

scipy's solve_ivp (RK45, rtol 1e-7, max step 5 ms); metrics of `mjdrive.loads.ring.compare_torque`."""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from benchmarks.grid_loss_aero_exact import grid_loss_inputs
from mjdrive import build, load_model
from mjdrive.analysis.channels import catalogue
from mjdrive.analysis.linear import linearise
from mjdrive.analysis.steady import rigid_rotation
from mjdrive.description.case import load_case
from mjdrive.io.elastodyn import read_aerodyn_blade, read_blade
from mjdrive.io.openfast import channel
from mjdrive.loads.ring import compare_torque
from mjdrive.mechanics.blade_modes import (aero_shares, edgewise_lift_damping, edgewise_mode, mode_shape,
                                          pitched_modes)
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


AIRFOILS = ("Cylinder1", "Cylinder2", "DU40_A17", "DU35_A17", "DU30_A17", "DU25_A17", "DU21_A17", "NACA64_A17")  # AFNames


def bem_rotor():
    """The NREL 5 MW rotor for `mjdrive.mechanics.bem`: AeroDyn's blade nodes (chord, twist, BlAFID into AeroDyn 15's
    AFNames, in this order) and the airfoils' static polars (models/inputs/airfoils, README there), tip radius 63 m,
    hub radius 1.5 m."""
    from mjdrive.io.elastodyn import read_polar
    from mjdrive.mechanics.bem import BEMRotor, BladeSections

    ad = read_aerodyn_blade(INPUTS / "NRELOffshrBsline5MW_AeroDyn_blade.dat")
    polars = [read_polar(INPUTS / "airfoils" / f"{name}.dat") for name in AIRFOILS]
    keep = np.concatenate([[True], np.diff(ad.span) > 1e-3])  # the file's 61.4999 / 61.5 m pair is one node
    return BEMRotor(BladeSections(HUB_RADIUS + ad.span[keep], ad.chord[keep], ad.twist_rad[keep],
                                  tuple((polars[i - 1].alpha, polars[i - 1].cl, polars[i - 1].cd)
                                        for i in ad.airfoil_id[keep]), HUB_RADIUS, HUB_RADIUS + SPAN, BLADES))


BEM_TSR = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75)  # below the ROSCO table's 2
BEM_PITCH_DEG = tuple(range(32, 92, 2))  # above its 30 deg


@lru_cache(maxsize=2)
def extended_surfaces(table_file):
    """The Cq and Ct surfaces of the rotor table with the quasi-steady BEM (`bem_rotor`) where the table has no data:
    tip-speed ratios ``BEM_TSR`` below it and pitch angles ``BEM_PITCH_DEG`` above it (the table's own values kept
    wherever it has them; bilinear across the seams)."""
    table = read_rotor_table(table_file)
    rotor = bem_rotor()
    tsr = np.concatenate([BEM_TSR, table.tsr])
    pitch = np.concatenate([table.pitch_rad, np.radians(BEM_PITCH_DEG)])
    _, ct, cq = rotor.table(tsr, pitch)
    n, m = len(BEM_TSR), len(table.pitch_rad)
    cq[n:, :m], ct[n:, :m] = table.cq, table.ct
    return CqSurface(tsr, pitch, cq), CqSurface(tsr, pitch, ct)


def induction_of(table_file):
    """(lambda, beta) -> the rotor's mean axial induction from the table's thrust coefficient (momentum theory,
    a = (1 - sqrt(1 - C_T)) / 2, C_T clipped to 0 ... 0.96: below the turbulent-wake state)."""
    table = read_rotor_table(table_file)
    ct = CqSurface(table.tsr, table.pitch_rad, table.ct)

    def a(lam: float, beta: float) -> float:
        c = float(np.clip(ct.coefficient(lam, beta, outside="linear"), 0.0, 0.96))
        return 0.5 * (1.0 - np.sqrt(1.0 - c))
    return a


def rotor_matrices(dt):
    """(compiled model, tie reduction T, the reduced (M, C, K), the reduced unit spins of (disc, hub, generator)) of
    an edgewise model (the hub: the other member of its ``blade_edgewise`` coupling)."""
    cdt = build(dt)
    edge = next(c for c in dt.couplings if c.name == "blade_edgewise")
    hub = next(n for n in edge.between if n != dt.drive.input)
    lin = linearise(cdt)
    T = lin.T
    unit = lambda name: T.T @ np.eye(cdt.nv)[cdt.components[name].dofs["spin"]]  # noqa: E731
    return cdt, T, tuple(T.T @ X @ T for X in (lin.M, lin.C, lin.K)), tuple(unit(n) for n in (dt.drive.input, hub,
                                                                                              dt.drive.output))


def _rings(M, C, K):
    """(frequency [Hz], damping ratio, eigenvector) of each complex mode, ascending."""
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, X = np.linalg.eig(A)
    keep = lam.imag > 1e-6
    return sorted(((abs(x) / (2 * np.pi), -x.real / abs(x), X[:n, k]) for k, x in zip(np.flatnonzero(keep), lam[keep])),
                  key=lambda m: m[0])


def flap_estimate(model: Path, case_path: Path, blade: Blade, t_s: float) -> list[str]:
    """Eigen estimate at the case's operating point at run time ``t_s``: the ring with the rotor's aerodynamic
    damping spread over the span, then with the blades' collective first flap mode (ElastoDyn's BldFl1Sh, FlpStff,
    centrifugal stiffening at the reference speed, BldFlDmp 0.477 %) coupled to the in-plane motion by the rotor's
    aerodynamic derivatives dQ/dOmega, dQ/dV, dT/dOmega, dT/dV (the Cq and Ct surfaces, spread over the span as
    chord x r: a flap velocity is a change of the section's axial inflow)."""
    case, _ = load_case(case_path)
    case_dir = case_path.resolve().parent
    aero = AeroRotor(case.rotor.aerodynamics, case_dir, 0.0)
    tt = np.array([t_s])
    Om, V, beta = float(aero.reference(tt)[0]), float(aero._wind(tt)[0]), float(aero.pitch(tt)[0])
    table = read_rotor_table(case.rotor.aerodynamics.file)
    surf = {k: CqSurface(table.tsr, table.pitch_rad, getattr(table, k)) for k in ("cq", "ct")}
    R, rho = aero.R, aero.rho
    Q = lambda w, v: 0.5 * rho * np.pi * R ** 3 * v * v * surf["cq"].coefficient(w * R / v, beta)  # noqa: E731
    Th = lambda w, v: 0.5 * rho * np.pi * R ** 2 * v * v * surf["ct"].coefficient(w * R / v, beta)  # noqa: E731
    dw, dv = 1e-3, 1e-2
    dQdW, dQdV = (Q(Om + dw, V) - Q(Om - dw, V)) / (2 * dw), (Q(Om, V + dv) - Q(Om, V - dv)) / (2 * dv)
    dTdW, dTdV = (Th(Om + dw, V) - Th(Om - dw, V)) / (2 * dw), (Th(Om, V + dv) - Th(Om, V - dv)) / (2 * dv)
    b = read_blade(INPUTS / "NRELOffshrBsline5MW_Blade.dat")
    m = b.mass_per_length * b.adj_mass
    flap = edgewise_mode(b.fraction, m, b.flap_stiffness * b.adj_flap, b.shapes["BldFl1Sh"], span=SPAN,
                         hub_radius=HUB_RADIUS)
    r, tr = blade.r, np.trapezoid
    x = (r - HUB_RADIUS) / SPAN
    phf, phe = mode_shape(b.shapes["BldFl1Sh"], x), mode_shape(blade.shape, x)
    mr = np.interp(x, b.fraction, m) * r
    outboard = np.concatenate([[tr(mr[k:], r[k:]) for k in range(len(r) - 1)], [0.0]])  # int_r^R m r' dr'
    Kf = flap.modal_stiffness + Om ** 2 * tr(outboard * np.gradient(phf, r) ** 2, r)
    dt = load_model(model)
    _, _, (M, C, K), (e_disc, e_hub, _) = rotor_matrices(dt)
    n = len(M)
    w = blade.chord * r
    # per-span derivatives, each scaled to its rigid-rotor total: dF_t = ktt w v_t - ktn w v_n, dF_n = knt w v_t - knn w v_n
    ktt, ktn = dQdW / (BLADES * tr(w * r * r, r)), dQdV / (BLADES * tr(w * r, r))
    knt, knn = dTdW / (BLADES * tr(w * r, r)), dTdV / (BLADES * tr(w, r))
    At = np.zeros((len(r), n + 1))
    At[:, :n] = np.outer(blade.a * phe, e_disc) + np.outer(r - blade.a * phe, e_hub)
    An = np.zeros((len(r), n + 1))
    An[:, n] = phf
    g = lambda B, c, A: BLADES * np.einsum("ri,r,rj->ij", B, c * np.gradient(r), A)  # noqa: E731
    Ca = -(g(At, ktt * w, At) - g(At, ktn * w, An) + g(An, knt * w, At) - g(An, knn * w, An))
    Mx, Cx, Kx = (np.zeros((n + 1, n + 1)) for _ in range(3))
    Mx[:n, :n], Cx[:n, :n], Kx[:n, :n] = M, C, K
    Mx[n, n], Kx[n, n] = BLADES * flap.modal_mass, BLADES * Kf
    Cx[n, n] = 2 * b.edge_damping_ratio * np.sqrt(Kx[n, n] * Mx[n, n])  # BldFlDmp(1) = BldEdDmp(1) in this file
    ring = lambda modes: max(modes, key=lambda md: md[0] if md[0] < 2.5 else -1)  # noqa: E731  the 1.5-2 Hz ring
    inplane = Ca.copy()
    inplane[n, :n] = inplane[:n, n] = 0.0
    out = [f"at run time {t_s:g} s: {Om:.4g} rad/s, {V:.3g} m/s, pitch {np.degrees(beta):.3g} deg, "
           f"D = -dQ/dOmega {-dQdW:.4g} N m s/rad; flap mode "
           f"{np.sqrt(Kf / flap.modal_mass) / (2 * np.pi):.3f} Hz spinning (aerodynamic damping ratio "
           f"{Ca[n, n] / (2 * np.sqrt(Kx[n, n] * Mx[n, n])):.2f})"]
    for label, CC in (("structure only", Cx), ("+ aerodynamic damping spread over the span", Cx + inplane),
                      ("+ the collective flap mode coupled by dQ/dV, dT/dOmega", Cx + Ca)):
        f, z, vec = ring(_rings(Mx, CC, Kx))
        qe = blade.a * (vec[:n] @ e_disc - vec[:n] @ e_hub) / float(e_disc @ e_disc)
        out.append(f"  {label:55s} {f:.3f} Hz, zeta {100 * z:.2f} %, flap / edge tip deflection {abs(vec[n] / qe):.3f}")
    return out


def rms_split(t_run, y_run, t_ref, y_ref, event: float, offset: float) -> str:
    """Where the RMS difference over the 10 s after the drop comes from: its mean square split by time (0-1, 1-4,
    4-10 s after the drop) and into the difference's slow part (below 0.8 Hz, zero-phase Butterworth: the mean level)
    and the rest (the ring: depth, phase, decay), as shares of the total."""
    from scipy.signal import butter, filtfilt

    keep = (t_ref > event) & (t_ref <= event + 10.0 + 1e-9)
    tf = t_ref[keep]
    diff = np.interp(tf, np.asarray(t_run) + offset, y_run) - y_ref[keep]
    total = float(np.sum(diff ** 2))
    dt = float(np.median(np.diff(tf)))
    slow = filtfilt(*butter(2, 0.8 * 2 * dt), diff)
    parts = [f"{a:g}-{b:g} s {np.sum(diff[(tf - event > a) & (tf - event <= b)] ** 2) / total:.2f}"
             for a, b in ((0, 1), (1, 4), (4, 10))]
    return (f"mean square of the difference: by time {', '.join(parts)}; below 0.8 Hz (the level) "
            f"{np.sum(slow ** 2) / total:.2f}, the rest (the ring) {np.sum((diff - slow) ** 2) / total:.2f}")


def coefficients_along(case_path: Path, blade: Blade, drop_s: float) -> list[str]:
    """D(t) and the edge lift damping at the drop and where the pitch first reaches 10, 20, 30 deg after it."""
    case, _ = load_case(case_path)
    aero = AeroRotor(case.rotor.aerodynamics, case_path.resolve().parent, 0.0)
    induction = induction_of(case.rotor.aerodynamics.file)
    t = np.linspace(drop_s, case.duration, 4001)
    pitch = np.degrees(aero.pitch(t))
    out = []
    for deg in (None, 10.0, 20.0, 30.0):
        k = 0 if deg is None else int(np.argmax(pitch >= deg))
        tt = t[k:k + 1]
        w, V, b = float(aero.reference(tt)[0]), float(aero._wind(tt)[0]), float(aero.pitch(tt)[0])
        D = float(aero_damping(aero.surface, np.array([w]), np.array([V]), np.array([b]), radius=aero.R,
                               density=aero.rho)[0])
        lift = blade.lift_damping(b, w, V, aero.rho, induction(w * aero.R / V, b))
        out.append(f"  {tt[0] - drop_s:5.2f} s after the drop, pitch {np.degrees(b):5.1f} deg: D {D:.3g}, edge lift "
                   f"damping {lift:.3g} N m s/rad")
    return out


def simulate(model: Path, case_path: Path, blade: Blade, *, spread=False, exact=False, lift=False, scale=None,
             bem=False):
    """(run times, the shaft torque) of the case on the model; ``scale``: {'generator'|'shaft_k'|'shaft_c': factor};
    ``bem``: the Cq surface extended by the BEM beyond the table (`extended_surfaces`)."""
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
    cdt, T, (M, C, K), (e_disc, e_hub, e_gen) = rotor_matrices(dt)
    disc = dt.drive.input
    g1 = blade.shares.torque if spread else 1.0
    u, v = g1 * e_disc + (1 - g1) * e_hub, e_disc - e_hub
    rel = (blade.shares.damping - blade.shares.torque ** 2) if spread else 0.0
    gen = generator_model(case.generator, dt.drive.output, case_dir)
    gen.attach(cdt)
    aero = AeroRotor(case.rotor.aerodynamics, case_dir, 0.0)
    if bem:
        aero.surface = extended_surfaces(str(case.rotor.aerodynamics.file))[0]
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


def pitched_rotor(blade: Blade, *, twist: bool = True):
    """The blades' first flap and edge modes with ElastoDyn's twisted shape functions (`pitched_modes`), and their
    parts in the pitched frame at the aerodynamic sections ``blade.r``."""
    b = read_blade(INPUTS / "NRELOffshrBsline5MW_Blade.dat")
    pm = pitched_modes(b.fraction, b.mass_per_length * b.adj_mass, b.flap_stiffness * b.adj_flap,
                       b.edge_stiffness * b.adj_edge, b.shapes["BldFl1Sh"], b.shapes["BldEdgSh"],
                       b.twist_rad * (1.0 if twist else 0.0), span=SPAN, hub_radius=HUB_RADIUS)
    at = lambda y: np.array([np.interp(blade.r, pm.radius, row) for row in y])  # noqa: E731
    return pm, at(pm.out_of_plane), at(pm.in_plane), b.flap_damping_ratio


def _smooth_pitch(aero, duration: float):
    """The file's pitch low-passed at 5 Hz (zero-phase) as a cubic spline: beta, beta', beta'' for the modes' frame."""
    from scipy.interpolate import CubicSpline
    from scipy.signal import butter, filtfilt

    t = np.linspace(0.0, duration, int(round(duration / 0.01)) + 1)
    beta = filtfilt(*butter(2, 5.0 * 2 * 0.01), aero.pitch(t))
    return CubicSpline(t, beta)


def simulate_pitched(model: Path, case_path: Path, blade: Blade, *, flap: bool = True, turns: bool = True,
                     twist: bool = True, linear_at=None, bem: bool = False):
    """(run times, the shaft torque) with the blades' collective edge (and with ``flap`` first flap) modal DOFs in
    their pitched, twisted frame (`PitchedModes.rotor_equations`: their coupling to the hub turns with the pitch,
    ``turns``; False: frozen at the start's, None: at zero) instead of the model's edge disc; the drive train (DTTorSpr, DTTorDmp,
    GBRatio, generator) and the edge spring and damper the model's. The blades' inertia scaled so that at zero pitch
    and twist the edge mode is the model's disc exactly (its modal inertia 3 S^2 / M). Aerodynamics on the sections
    (chord x r, as `aero_shares`): the torque Q(Omega, V, beta) and the thrust T(Omega, V, beta) of the Cq and Ct
    surfaces exact at the torque-weighted speed, distributed as chord x r^2 along the in-plane and out-of-plane
    parts; the rest linear: a section's tangential and axial loads' slopes in its in-plane and axial speeds from the
    surfaces' dQ/dOmega (at the state), dQ/dV, dT/dOmega, dT/dV (at the reference speed), spread as in
    `flap_estimate`. Flap: BldFlDmp, centrifugal stiffening at the start's speed. ``linear_at``: run times at which
    to return instead the ring's (frequency [Hz], damping ratio) of the equations linearised there (the pitch frozen,
    the aerodynamic slopes at the reference speed, the generator's torque signal left out: GenTq 0 after the drop);
    ``bem``: the Cq and Ct surfaces extended by the BEM beyond the table (`extended_surfaces`)."""
    case, _ = load_case(case_path)
    case_dir = case_path.resolve().parent
    dt = load_model(model)
    cdt, T, (My, Cy, Ky), (e_disc, e_hub, e_gen) = rotor_matrices(dt)
    gen = generator_model(case.generator, dt.drive.output, case_dir)
    gen.attach(cdt)
    aero = AeroRotor(case.rotor.aerodynamics, case_dir, 0.0)
    rho, R = aero.rho, aero.R
    table = read_rotor_table(case.rotor.aerodynamics.file)
    ct = CqSurface(table.tsr, table.pitch_rad, table.ct)
    if bem:
        aero.surface, ct = extended_surfaces(str(case.rotor.aerodynamics.file))
    pm, p_s, q_s, zeta_f = pitched_rotor(blade, twist=twist)
    pm0, _, _, _ = pitched_rotor(blade, twist=False)
    J_disc, J = My[0, 0], My[0, 0] + My[1, 1]
    S0, M0 = pm0.coupling(0.0)[1], pm0.mass_matrix[1, 1]
    a, lam = S0 / M0, J_disc / (BLADES * S0 ** 2 / M0)
    # z = (hub angle, q_flap, q_edge, the model's generator coordinate); the model's y = P z (disc = hub + q_e / a)
    P = np.array([[1.0, 0.0, 1.0 / a, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    Mz0, Cz0, Kz0 = (P.T @ X @ P for X in (My, Cy, Ky))
    rot = [0, 1, 2]
    Mr0, _, Kr0 = pm0.rotor_equations(J, 0.0, scale=lam)
    Mr0[1, :] = Mr0[:, 1] = 0.0
    Kr0[1, :] = Kr0[:, 1] = 0.0
    Om0 = float(aero.reference(np.zeros(1))[0])
    spline = _smooth_pitch(aero, case.duration)
    beta_frozen = float(spline(0.0)) if turns is not None else 0.0
    keep = [0, 1, 2, 3] if flap else [0, 2, 3]
    nz = len(keep)

    def assemble(b, Mr, Cr, Kr):  # the rotor rows (Mr, Cr, Kr) at pitch b put into the model's equations
        Mz, Cz, Kz = Mz0.copy(), Cz0.copy(), Kz0.copy()
        ix = np.ix_(rot, rot)
        Mz[ix] += Mr - Mr0
        Cz[ix] += Cr
        Kz[ix] += Kr - Kr0
        kf = lam * BLADES * (pm.stiffness[0] + Om0 ** 2 * pm.geometric[0, 0])
        Kz[1, 1] += kf - lam * BLADES * pm.stiffness[0]
        Cz[1, 1] += 2 * zeta_f * np.sqrt(kf * Mz[1, 1])
        sel = np.ix_(keep, keep)
        return b, Mz[sel], Cz[sel], Kz[sel]

    def structure(t):
        b, bd, bdd = (float(spline(t)), float(spline(t, 1)), float(spline(t, 2))) if turns else (beta_frozen, 0, 0)
        return assemble(b, *pm.rotor_equations(J, b, bd, bdd, scale=lam))

    def structure_frozen(t):  # the frame at t's pitch, not turning (for ``linear_at``): no turning terms
        b = float(spline(t))
        Mr, _, Kr = pm.rotor_equations(J, b, scale=lam)
        return assemble(b, Mr, 0.0, Kr)

    # sections: rows of A_t, A_n map the velocities z' to each section's in-plane and downwind speed
    r = blade.r
    Wt = BLADES * blade.chord * r * np.gradient(r)  # N w dr, w = chord x r

    def sections(b):
        c, sn = np.cos(b), np.sin(b)
        ut, un = q_s * c + p_s * sn, p_s * c - q_s * sn
        At = np.zeros((len(r), 4))
        An = np.zeros((len(r), 4))
        At[:, 0], At[:, 1], At[:, 2] = r, ut[0], ut[1]
        An[:, 1], An[:, 2] = un[0], un[1]
        return At[:, keep], An[:, keep]

    tg = np.linspace(0.0, case.duration, int(round(case.duration / 0.02)) + 1)
    Qf = lambda w, v, bb: 0.5 * rho * np.pi * R ** 3 * v * v * aero.surface.coefficient(w * R / v, bb, outside="linear")  # noqa: E731
    Tf = lambda w, v, bb: 0.5 * rho * np.pi * R ** 2 * v * v * ct.coefficient(w * R / v, bb, outside="linear")  # noqa: E731
    wg, vg, bg = aero.reference(tg), aero._wind(tg), aero.pitch(tg)
    dQdV = (Qf(wg, vg + 1e-2, bg) - Qf(wg, vg - 1e-2, bg)) / 2e-2
    dTdW = (Tf(wg + 1e-3, vg, bg) - Tf(wg - 1e-3, vg, bg)) / 2e-3
    dTdV = (Tf(wg, vg + 1e-2, bg) - Tf(wg, vg - 1e-2, bg)) / 2e-2
    sr2, sr1, sr0 = float(Wt @ (r * r)), float(Wt @ r), float(Wt.sum())
    e_g = np.zeros(4)
    e_g[3] = e_gen[2]
    e_g = e_g[keep]
    n = nz

    def force(t, z, zd):
        tt = np.array([t])
        b_raw = float(aero.pitch(tt)[0])
        b, Mz, Cz, Kz = structure(t)
        At, An = sections(b)
        gt = At.T @ (Wt * r) / sr2
        gn = An.T @ (Wt * r) / sr1
        w = float(gt @ zd)
        V = float(aero._wind(tt)[0])
        Q = float(aero.torque(tt, np.array([w]))[0])
        Th = float(Tf(w, V, b_raw))
        dQdW = -float(aero_damping(aero.surface, np.array([w]), np.array([V]), np.array([b_raw]), radius=R,
                                   density=rho)[0])
        k = lambda arr: float(np.interp(t, tg, arr))  # noqa: E731
        AtW, AnW = At.T * Wt, An.T * Wt
        Rm = (dQdW / sr2 * (AtW @ At) - dQdW * np.outer(gt, gt) + k(dTdW) / sr1 * (AnW @ At)
              - k(dTdW) * np.outer(gn, gt) - k(dQdV) / sr1 * (AtW @ An) - k(dTdV) / sr0 * (AnW @ An))
        F = gt * Q + gn * Th + Rm @ zd + e_g * float(gen.signal_torque(tt)[0])
        return F, Mz, Cz, Kz

    def rhs(t, y):
        z, zd = y[:n], y[n:]
        F, Mz, Cz, Kz = force(t, z, zd)
        return np.concatenate([zd, np.linalg.solve(Mz, F - Cz @ zd - Kz @ z)])

    if linear_at is not None:
        out = []
        for t in linear_at:
            tt = np.array([t])
            b_raw = float(aero.pitch(tt)[0])
            b, Ms, Cs, Ks = structure_frozen(t) if turns else structure(t)  # the frame frozen at t
            At, An = sections(b)
            AtW, AnW = At.T * Wt, An.T * Wt
            w0, V = float(aero.reference(tt)[0]), float(aero._wind(tt)[0])
            dQdW = -float(aero_damping(aero.surface, np.array([w0]), np.array([V]), np.array([b_raw]), radius=R,
                                       density=rho)[0])
            k = lambda arr: float(np.interp(t, tg, arr))  # noqa: E731
            Ca = (dQdW / sr2 * (AtW @ At) + k(dTdW) / sr1 * (AnW @ At) - k(dQdV) / sr1 * (AtW @ An)
                  - k(dTdV) / sr0 * (AnW @ An))
            modes = _rings(Ms, Cs - Ca, Ks)
            f, z, _ = min(modes, key=lambda md: abs(md[0] - 1.7))
            out.append((b_raw, f, z))
        return out

    ry = T.T @ rigid_rotation(cdt, dt.drive.input)
    rz = np.array([1.0, 0.0, 0.0, ry[2] / ry[1]])[keep]
    v0 = rz * Om0
    f0, Mz, Cz, Kz = force(0.0, np.zeros(n), v0)
    acc = float(rz @ f0) / float(rz @ Mz @ rz)
    z0 = np.linalg.lstsq(Kz, f0 - Mz @ rz * acc - Cz @ v0, rcond=None)[0]
    ts = np.linspace(0.0, case.duration, int(round(case.duration * case.output_rate_hz)) + 1)
    sol = solve_ivp(rhs, (0.0, case.duration), np.concatenate([z0, v0]), t_eval=ts, rtol=1e-7, atol=1e-10,
                    max_step=0.005)
    Pk = P[:, keep]
    ch = catalogue(cdt)[TORQUE]
    y = np.array([ch.value(T @ Pk @ sol.y[:n, j], T @ Pk @ sol.y[n:, j]) for j in range(len(ts))])
    tip = {"flap": sol.y[1] if flap else None, "edge": sol.y[2 if flap else 1]}
    return ts, y, tip


ROWS = [
    ("as the run (torque, D(start) on the disc)", {}),
    ("spread over the span", {"spread": True}),
    ("  + torque exact each step", {"spread": True, "exact": True}),
    ("  + edge lift damping as the blades pitch", {"spread": True, "exact": True, "lift": True}),
    ("  + Cq beyond the table from the BEM", {"spread": True, "exact": True, "bem": True}),
    ("sensitivity: generator side 4.44e6 kg m^2", {"spread": True, "exact": True, "lift": True,
                                                  "scale": {"generator": 4.437e6 / 5.0255e6}}),
    ("sensitivity: shaft spring x 0.925", {"spread": True, "exact": True, "lift": True, "scale": {"shaft_k": 0.925}}),
    ("sensitivity: DTTorDmp x 1.6", {"spread": True, "exact": True, "lift": True, "scale": {"shaft_c": 1.6}}),
    ("sensitivity: both", {"spread": True, "exact": True, "lift": True, "scale": {"shaft_k": 0.925, "shaft_c": 1.6}}),
]


PITCHED_ROWS = [
    ("frame: edge only, pitch, twist 0 (= exact)", {"flap": False, "twist": False, "turns": None}),
    ("edge turning with pitch + twist (no flap)", {"flap": False}),
    ("edge + flap, frame frozen at the start", {"turns": False}),
    ("edge + flap, frame turning with the pitch", {}),
    ("sensitivity: the same without structural twist", {"twist": False}),
    ("edge + flap turning, Cq, Ct beyond the table: BEM", {"bem": True}),
]


def tip_ring(t, y, tip, blade: Blade, aero, event: float, run) -> str:
    """The modes' tip deflection in and out of the rotor plane at the ring, per MN m of the torque's ring (the run's
    fitted frequency and damping over 4 s, `benchmarks.grid_loss_file_modes.ring_amplitude`), as the file's
    IPDefl1 / OoPDefl1 line; raw, and with the torque and the deflections high-passed at 0.8 Hz first (4th-order
    Butterworth, zero-phase: the 4 s fit on a quadratic trend takes part of the slow deflection, which follows the
    thrust as the blades feather, as ring; the file's numbers the same way: `benchmarks.grid_loss_ring_budget`)."""
    from scipy.signal import butter, filtfilt

    from benchmarks.grid_loss_file_modes import ring_amplitude

    _, p_s, q_s, _ = pitched_rotor(blade)
    b = aero.pitch(t)
    c, sn = np.cos(b), np.sin(b)
    ip = sum((q_s[k, -1] * c + p_s[k, -1] * sn) * tip[m] for k, m in enumerate(("flap", "edge")))
    oop = sum((p_s[k, -1] * c - q_s[k, -1] * sn) * tip[m] for k, m in enumerate(("flap", "edge")))
    dt = float(np.median(np.diff(t)))
    parts = []
    for hp in (None, 0.8):
        f = (lambda x: x) if hp is None else (lambda x: filtfilt(*butter(4, hp * 2 * dt, "high"), x))
        aT = ring_amplitude(t, f(y), event, run.frequency_hz, run.damping_ratio, 4.0)
        out = []
        for name, x in (("in-plane", ip), ("out-of-plane", oop)):
            a = ring_amplitude(t, f(x), event, run.frequency_hz, run.damping_ratio, 4.0) / aT
            out.append(f"{name} {abs(a) * 1e6:.4f} m per MN m at {np.degrees(np.angle(a)):+.1f} deg")
        parts.append(("raw " if hp is None else f"high-passed at {hp:g} Hz ") + ", ".join(out))
    return "tip deflection at the ring: " + "; ".join(parts)


SPLIT = (ROWS[0][0], ROWS[3][0], ROWS[4][0], ROWS[-1][0], PITCHED_ROWS[3][0], PITCHED_ROWS[-1][0])  # the rows whose RMS difference is split (`rms_split`)


def main(argv=None) -> int:
    a, sig, rec, event = grid_loss_inputs(argv)
    case, _ = load_case(Path(a.case))
    blade = Blade()
    s = blade.shares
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
        if label in SPLIT:
            print("    " + rms_split(t, y, rec.time, channel(rec, "RotTorq", "N-m"), event, sig.window[0]))
    aero = AeroRotor(case.rotor.aerodynamics, Path(a.case).resolve().parent, 0.0)
    print(f"the blades' flap and edge modes in their pitched, twisted frame (pitch at the start "
          f"{np.degrees(float(aero.pitch(np.zeros(1))[0])):.2f} deg, {np.degrees(float(aero.pitch(np.array([case.duration]))[0])):.1f} "
          f"deg at the end; simulate_pitched):")
    for label, kw in PITCHED_ROWS:
        t, y, tip = simulate_pitched(Path(a.model), Path(a.case), blade, **kw)
        c = compare_torque(t, y, rec.time, channel(rec, "RotTorq", "N-m"), event, run_offset_s=sig.window[0])
        r = c.run
        print(f"{label:44s} {r.frequency_hz:6.3f} {100 * r.damping_ratio:7.2f} {r.minimum / 1e3:9.0f} {r.reversals:4d} "
              f"{r.del_m4 / 1e3:9.0f} {c.rms_difference:9.3f}", flush=True)
        if label in SPLIT:
            print("    " + rms_split(t, y, rec.time, channel(rec, "RotTorq", "N-m"), event, sig.window[0]))
            print("    " + tip_ring(t, y, tip, blade, aero, event - sig.window[0], r))
    drop = event - sig.window[0]
    tl = np.linspace(drop, case.duration, 4001)
    pl = np.degrees(aero.pitch(tl))
    at = [drop + 0.01] + [float(tl[np.argmax(pl >= d)]) for d in (5.0, 10.0, 20.0, 30.0)]
    print("  the ring of the equations linearised with the frame frozen at the pitch of the time (eigenvalues):")
    for label, kw in PITCHED_ROWS[1:2] + PITCHED_ROWS[3:4]:
        est = simulate_pitched(Path(a.model), Path(a.case), blade, linear_at=at, **kw)
        print(f"  {label:42s} " + ", ".join(f"{np.degrees(b):.0f} deg {f:.3f} Hz {100 * z:.2f} %" for b, f, z in est))
    print(f"{'OpenFAST RotTorq':44s} {ref.frequency_hz:6.3f} {100 * ref.damping_ratio:7.2f} {ref.minimum / 1e3:9.0f} "
          f"{ref.reversals:4d} {ref.del_m4 / 1e3:9.0f}")
    print("acceptance (issue 26), one-DOF free rotor: frequency +-5 %, damping +-1 point, RMS difference <= 0.30")
    print("along the run (the reference speed, the file's wind and pitch): the rotor's D = -dQ/dOmega and the edge "
          "mode's lift damping, against the blades' structural edge damper 2.2067e6 N m s/rad")
    for line in coefficients_along(Path(a.case), blade, event - sig.window[0]):
        print(line)
    print("eigen estimate with the blades' collective flap mode (OpenFAST's file: OoPDefl1 / IPDefl1 = 1.00 at the "
          "ring in the raw fit, 0.01 high-passed at 0.8 Hz; benchmarks.grid_loss_ring_budget, part 5):")
    for line in flap_estimate(Path(a.model), Path(a.case), blade, event - sig.window[0]):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
