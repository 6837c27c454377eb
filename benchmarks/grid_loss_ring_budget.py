"""Where the grid-loss ring's damping goes: the file's evidence against the edgewise model's damping budget (issue 26,
the one-DOF free rotor's missing 1.4 points):

    python -m benchmarks.grid_loss_ring_budget [--model models/nrel_5mw_elastodyn_edgewise.yaml]
        [--case models/cases/openfast_grid_loss_free_rotor.yaml]

Printed, in order:
1. What the file's aerodynamic channels are: ``RotCq`` against RotTorq / (1/2 rho pi R_p^3 V^2) (WindVxi, R_p = TipRad
   cos PreCone = 63 cos 2.5 deg), before and after the drop, and ``TipSpdRat`` against RotSpeed R / WindVxi. Equal to
   the file's three digits: FAST's RotCq is the low-speed-shaft torque coefficient (its output list: "equivalent to the
   low-speed shaft torque coefficient"), not an aerodynamic torque; the file holds no aerodynamic torque of its own.
   The one route left, the rotor's angular momentum (Q = sum RootMxc + J_blades Omega' + the blades' modal
   accelerations), needs the hub's acceleration at the ring: its term J_blades w |Omega_hub| against the RotTorq ring,
   with RotSpeed's ring in steps of its output (0.1 rpm).
2. Where the case leaves the Cq table (pitch above 30 deg) against the ring fit's window (the drop + 4 s).
3. The model's damping budget at the ring: the undamped ring mode phi of (M, K) of the model's own linear equations,
   each damper's share zeta_i = phi^T C_i phi / (2 w phi^T M phi) (DTTorDmp, BldEdDmp's edge damper, the rotor's
   aerodynamic damper D on the blades' disc at the drop and at 10, 20, 30 deg pitch of the case's trajectory), their
   sum against the complex eigenvalue's, and what each would need to be alone to add the points OpenFAST's fit has
   over the edge + flap turning model (4.17 - 2.77); the ring's energy per (MN m)^2 of shaft-torque amplitude; beside
   the table's D, the rigid rotor's D of the BEM's sections with their inductions frozen (`BEMRotor.frozen_derivatives`:
   the ring at 1.7 Hz is far faster than the wake's R / V ~ 7 s).
4. The floating platform (the file is FAST v6.10a on a barge, 8 mooring lines): the ring in the platform's roll
   (PtfmRoll) and the tower-top and tower-base roll moments (YawBrMxp, TwrBsMxt) per MN m of RotTorq's ring, the
   power the measured moments put into the measured roll (|P| = w |M| |psi| |sin(phase)| / 2; a passive platform
   only takes power, so the sign follows from that, not from the channels' conventions) and its share of the ring's
   damping as P / (2 w E) with the model's E. The tower-top's own bending rotation is not in the file (no TTDspRoll);
   the bound for it from the nacelle IMU (NcIMUTAys minus the tower top's lateral acceleration, over the IMU's
   height 2.233 m) and a check of those kinematics (a least-squares fit of NcIMUTAys on the platform's and tower
   top's accelerations over 30-60 s, whose coefficients should be 1 and -87.6 m) are printed as well.
5. The blades' tip deflections at the ring (IPDefl, OoPDefl), raw and high-passed.
6. The file's own ring through the documented structural dampers (`file_budget`).
7. The file's aerodynamic torque from the drive train's angular momentum against the Cq table (edge value, pitch
   trend continued), the BEM and the BEM with Oye's dynamic inflow (`dynamic_inflow_torque`) along the file's own
   trajectory (`file_torque`).
8. RotTorq's ring resolved into damped sinusoids (ESPRIT, orders 2-6): whether the fit's 4.17 % is one mode's.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg import eig, eigh

from benchmarks.grid_loss_aero_exact import grid_loss_inputs
from benchmarks.grid_loss_file_modes import ring_amplitude, three_digits_step
from benchmarks.grid_loss_rotor_physics import TORQUE, rotor_matrices
from mjdrive import load_model
from mjdrive.analysis.channels import catalogue
from mjdrive.description.case import load_case
from mjdrive.io.openfast import channel
from mjdrive.loads.ring import ring_metrics
from mjdrive.mechanics.rotor_aero import aero_damping
from mjdrive.transient.rotor_aero import AeroRotor

TIP_RADIUS, PRECONE_DEG, RHO = 63.0, -2.5, 1.225  # ElastoDyn TipRad, PreCone; AeroDyn's air density (Jonkman 2009)
TOWER_HEIGHT, IMU = 87.6, (-3.09528, 2.23336)  # TowerHt; NcIMUxn, NcIMUzn (the ITI barge ElastoDyn input, r-test)
OPENFAST_MODEL_GAP = 4.17 - 2.77  # OpenFAST's fit against the edge + flap turning row of grid_loss_rotor_physics


def file_aerodynamics(rec, event: float) -> list[str]:
    """Part 1: RotCq and TipSpdRat against the shaft torque and the speed; the angular-momentum route's resolution."""
    t, C = rec.time, rec.channels
    T, V, W = channel(rec, "RotTorq", "N-m"), C["WindVxi"], channel(rec, "RotSpeed", "rad/s")
    Rp = TIP_RADIUS * np.cos(np.radians(PRECONE_DEG))
    q = 0.5 * RHO * np.pi * Rp ** 3 * V ** 2 * C["RotCq"]
    out = []
    for label, k in (("20 s before the drop", (t > event - 20) & (t < event)),
                     ("10 s after the drop", (t > event) & (t < event + 10) & (np.abs(T) > 1e5))):
        r = q[k] / T[k]
        out.append(f"  RotCq 1/2 rho pi R_p^3 V^2 / RotTorq, {label}: {r.mean():.5f} +- {r.std():.5f} "
                   f"(R_p = {Rp:.3f} m; three digits: +-0.005)")
    k = (t > event - 20) & (t < event + 10)
    lam = C["TipSpdRat"][k] / (W[k] * TIP_RADIUS / V[k])
    out.append(f"  TipSpdRat / (RotSpeed R / WindVxi), 20 s before to 10 s after the drop: {lam.mean():.4f} +- "
               f"{lam.std():.4f}")
    m = ring_metrics(t, T, event, fit_s=4.0)
    amp = lambda y: ring_amplitude(t, np.asarray(y, float), event, m.frequency_hz, m.damping_ratio, 4.0)  # noqa: E731
    w = 2 * np.pi * m.frequency_hz
    J_blades = 3.8677e7 - 115926.0  # the rotor less the hub (Jonkman 2009, Table 4-1)
    aT, aW = abs(amp(T)), abs(amp(W))
    kd = int(np.argmin(np.abs(t - event)))
    out.append(f"  angular momentum: J_blades w |Omega_hub| = {J_blades * w * aW / 1e6:.2f} MN m against the RotTorq "
               f"ring {aT / 1e6:.3f} MN m; RotSpeed's ring {aW:.4f} rad/s is {aW / three_digits_step(W[kd]):.2f} steps "
               f"of its output, while the aerodynamic damper's term D |Omega| (D = 2.2e6-1.4e7 N m s/rad) is "
               f"{2.2e6 * aW / 1e6:.3f}-{1.37e7 * aW / 1e6:.3f} MN m: not measurable from this file")
    return out


def ring_mode(M, K, target_hz: float = 1.75):
    """(w [rad/s], phi) of the undamped mode of (M, K) nearest ``target_hz``."""
    lam, X = eigh(K, M)
    w = np.sqrt(np.clip(lam, 0.0, None))
    k = int(np.argmin(np.abs(w / (2 * np.pi) - target_hz)))
    return float(w[k]), X[:, k]


def model_budget(model: Path, case_path: Path, event_run: float) -> tuple[list[str], float, float]:
    """Part 3: the damping budget at the ring; returns (lines, w, E per (MN m)^2)."""
    dt = load_model(model)
    cdt, T, (M, C, K), (u_disc, u_hub, u_gen) = rotor_matrices(dt)
    edge = next(c for c in dt.couplings if c.name == "blade_edgewise")
    v = u_disc - u_hub
    C_edge = edge.torsional_damping * np.outer(v, v)
    C_shaft = C - C_edge
    w, phi = ring_mode(M, K)
    m2 = 2 * w * float(phi @ M @ phi)
    ch = catalogue(cdt)[TORQUE]
    zero = np.zeros(cdt.nv)
    torque = ch.value(T @ phi, zero) - ch.value(zero, zero)
    E1 = 0.5 * w * w * float(phi @ M @ phi) / torque ** 2 * 1e12  # J per (MN m)^2 of the shaft-torque ring
    case, _ = load_case(case_path)
    aero = AeroRotor(case.rotor.aerodynamics, case_path.resolve().parent, 0.0)
    tl = np.linspace(event_run, case.duration, 4001)
    pitch = np.degrees(aero.pitch(tl))
    out = [f"  ring (undamped) {w / (2 * np.pi):.4f} Hz; its energy {E1:.0f} J per (MN m)^2 of DTTorSpr's torque ring"]
    zs = {"DTTorDmp (DTTorSpr's damper, 6.215e6 N m s/rad)": float(phi @ C_shaft @ phi) / m2,
          f"BldEdDmp (the edge damper, {edge.torsional_damping:.4g} N m s/rad)": float(phi @ C_edge @ phi) / m2}
    for name, z in zs.items():
        out.append(f"  {name:58s} {100 * z:5.2f} points; alone it would need x{1 + OPENFAST_MODEL_GAP / 100 / z:.2f} "
                   f"to add {OPENFAST_MODEL_GAP:.2f}")
    from benchmarks.grid_loss_rotor_physics import bem_rotor

    rotor = bem_rotor()
    per_D = float((phi @ u_disc) ** 2) / m2
    for deg in (None, 10.0, 20.0, 30.0):
        k = 0 if deg is None else int(np.argmax(pitch >= deg))
        tt = tl[k:k + 1]
        W, V, b = float(aero.reference(tt)[0]), float(aero._wind(tt)[0]), float(aero.pitch(tt)[0])
        D = float(aero_damping(aero.surface, aero.reference(tt), aero._wind(tt), aero.pitch(tt), radius=aero.R,
                               density=aero.rho)[0])
        d = rotor.frozen_derivatives(W * aero.R / V, b, V, density=aero.rho)
        r = rotor.s.radius
        D_frozen = -rotor.s.blades * float(np.trapezoid(d[0] * r * r, r))
        out.append(f"  aerodynamic damper on the disc at {tt[0] - event_run:4.2f} s after the drop (pitch "
                   f"{pitch[k]:4.1f} deg): D {D:.3g} N m s/rad, {100 * per_D * D:5.2f} points; the BEM's frozen-wake "
                   f"sections' D {D_frozen:.3g}")
    from benchmarks.grid_loss_rotor_physics import Blade

    sh = Blade().shares
    g1, g2 = sh.torque, sh.damping
    Dm = np.array([[g2, g1 - g2], [g1 - g2, 1 - 2 * g1 + g2]])  # the sections' dampers on (disc, hub) per unit D
    x = np.array([phi @ u_disc, phi @ u_hub])
    out.append(f"  the aerodynamic damper spread over the sections (chord x r, `aero_shares`: D [[{g2:.3f}, {g1 - g2:.3f}], "
               f"[{g1 - g2:.3f}, {1 - 2 * g1 + g2:.3f}]] on (disc, hub)): {100 * float(x @ Dm @ x) / m2 * 1e6:.4f} "
               f"points per 1e6 N m s/rad, against {100 * zs[next(iter(zs))] / 6.215:.4f} across DTTorSpr: in the ring "
               "the hub's rotation and the edge deflection largely cancel at the sections")
    out.append(f"  the aerodynamic damper: {100 * per_D * 1e6:.4f} points per 1e6 N m s/rad; "
               f"+{OPENFAST_MODEL_GAP:.2f} points would need D {OPENFAST_MODEL_GAP / 100 / per_D:.3g} N m s/rad more")
    Dd = float(aero_damping(aero.surface, aero.reference(tl[:1]), aero._wind(tl[:1]), aero.pitch(tl[:1]),
                            radius=aero.R, density=aero.rho)[0])
    Ct = C + Dd * np.outer(u_disc, u_disc)
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, Ct)]])
    lam = eig(A, right=False)
    lr = lam[np.argmin(np.abs(np.abs(lam) - w) + (lam.imag <= 0) * 1e9)]
    out.append(f"  sum of the three at the drop {100 * (zs[next(iter(zs))] + list(zs.values())[1] + per_D * Dd):.2f} "
               f"points; the complex eigenvalue's {100 * -lr.real / abs(lr):.2f} % at {abs(lr) / (2 * np.pi):.4f} Hz")
    return out, w, E1


def phasors(rec, event: float, highpass_hz: float | None):
    """(w [rad/s], ring exponent, channel name -> its ring's complex amplitude per MN m of RotTorq's) at RotTorq's ring
    (frequency and damping fitted over 4 s on the raw channel), each channel first high-passed at ``highpass_hz``
    (4th-order Butterworth, zero-phase) or raw (None): the 4 s fit on a quadratic trend takes part of the channels'
    slow content (the waves' platform motion at ~0.1 Hz, the blades' deflection following the gust and the pitch)
    as ring."""
    from scipy.signal import butter, filtfilt

    t = rec.time
    T = channel(rec, "RotTorq", "N-m")
    m = ring_metrics(t, T, event, fit_s=4.0)
    f, z = m.frequency_hz, m.damping_ratio
    w = 2 * np.pi * f
    hp = ((lambda y: y) if highpass_hz is None else
          (lambda y: filtfilt(*butter(4, highpass_hz * 2 * rec.dt, "high"), y)))
    aT = ring_amplitude(t, hp(T), event, f, z, 4.0)
    units = {n: u for n, u in rec.units_si.items()}
    out = {n: ring_amplitude(t, hp(np.asarray(rec.channels[n], float)), event, f, z, 4.0) / aT * 1e6
           for n in units if n in rec.channels}
    return w, complex(-z * w / np.sqrt(1 - z * z), w), out


def _deg(x: complex) -> str:
    return f"{np.degrees(np.angle(x)):+.1f} deg"


def platform(rec, event: float, E1: float) -> list[str]:
    """Part 4: the ring in the platform's roll, the moments' power into it and its share of the damping, raw and with
    the slow content removed; the tower top's roll from the nacelle IMU and the check of its kinematics."""
    t, C = rec.time, rec.channels
    out = []
    for hp in (None, 0.8):
        w, lam, P = phasors(rec, event, hp)
        psi = P["PtfmRoll"]
        out.append(f"  {'raw' if hp is None else f'high-passed at {hp:g} Hz'}: PtfmRoll {abs(psi):.3e} rad per MN m "
                   f"at {_deg(psi)}, TTDspSS {abs(P['TTDspSS']) * 1e3:.3f} mm per MN m at {_deg(P['TTDspSS'])}")
        for name in ("YawBrMxp", "TwrBsMxt"):
            Mm = P[name]
            Pw = 0.5 * w * abs(Mm) * abs(psi) * abs(np.sin(np.angle(psi) - np.angle(Mm)))
            out.append(f"    {name} {abs(Mm) / 1e6:.3f} N m per N m at {_deg(Mm)}: the roll at {_deg(psi / Mm)} to it, "
                       f"|P| {Pw:.0f} W per (MN m)^2, P / (2 w E) = {100 * Pw / (2 * w * E1):.2f} points")
        if hp is not None:
            J_p = 7.269e8  # PtfmRIner about the platform CM (the ITI barge's ElastoDyn input)
            H = TOWER_HEIGHT
            y_top = P["PtfmSway"] - H * psi + P["TTDspSS"]
            for name, F, y in (("YawBrFyp on the tower top's lateral motion", P["YawBrFyp"], y_top),
                               ("TwrBsFyt on the platform's sway", P["TwrBsFyt"], P["PtfmSway"])):
                Pw = 0.5 * w * abs(F) * abs(y) * abs(np.sin(np.angle(y) - np.angle(F)))
                out.append(f"    {name}: {abs(F) / 1e3:.1f} kN per MN m, the motion at {_deg(y / F)} to it, "
                           f"|P| {Pw:.1f} W per (MN m)^2, {100 * Pw / (2 * w * E1):.2f} points")
            L, Mt, Ft = TOWER_HEIGHT, abs(P["YawBrMxp"]), abs(P["YawBrFyp"])
            ratio = (Mt * L + Ft * L * L / 2) / (Mt * L * L / 2 + Ft * L ** 3 / 3)  # uniform cantilever, tip M and F
            psi_t = ratio * abs(P["TTDspSS"])
            out.append(f"    the tower top's bending rotation if the tower bent as a uniform cantilever under the top's "
                       f"moment and shear (quasi-static): {ratio:.4f} rad/m x TTDspSS = {psi_t:.2e} rad per MN m; with "
                       f"the platform's roll {psi_t + abs(psi):.2e}, a compliance "
                       f"{100 * (psi_t + abs(psi)) / Mt * 8.67637e8:.1f} % of DTTorSpr's (the tower's "
                       "own inertia, TwrBsMxt opposite the top's moment, bends it otherwise)")
            out.append(f"    the platform's roll inertia alone under TwrBsMxt: |M| / (J w^2) = "
                       f"{abs(P['TwrBsMxt']) / (J_p * w * w):.3e} rad per MN m (added mass left out)")
            xn, zn = IMU
            a_tt = P["PtfmTAyt"] - TOWER_HEIGHT * lam ** 2 * psi + lam ** 2 * P["TTDspSS"]
            top = (a_tt - P["NcIMUTAys"] + xn * lam ** 2 * P["PtfmYaw"]) / (zn * lam ** 2)
            Pt = 0.5 * w * abs(P["YawBrMxp"]) * abs(top) * abs(np.sin(np.angle(top) - np.angle(P["YawBrMxp"])))
            out.append(f"    the tower top's roll from the nacelle IMU ((a_top - NcIMUTAys) / NcIMUzn): {abs(top):.3e} "
                       f"rad per MN m at {_deg(top)} (a compliance {100 * abs(top) / abs(P['YawBrMxp']) * 8.67637e8:.1f} "
                       f"% of DTTorSpr's; YawBrMxp's |P| on it {Pt:.0f} W per (MN m)^2, {100 * Pt / (2 * w * E1):.2f} "
                       f"points), from |a_top| {abs(a_tt):.4f} and |NcIMUTAys| "
                       f"{abs(P['NcIMUTAys']):.4f} m/s^2 per MN m; TTDspTwst is {np.abs(C['TTDspTwst']).max():g} "
                       "throughout (no tower-torsion DOF)")
    acc = lambda y: CubicSpline(t, y)(t, 2)  # noqa: E731
    k = (t > 31) & (t < event - 0.2)
    X = np.column_stack([C["PtfmTAyt"][k], acc(C["PtfmRoll"])[k], acc(C["TTDspSS"])[k], np.ones(k.sum())])
    c = np.linalg.lstsq(X, C["NcIMUTAys"][k], rcond=None)[0]
    out.append(f"  check of those kinematics, 30-60 s: NcIMUTAys = {c[0]:.3g} PtfmTAyt {c[1]:+.3g} m PtfmRoll'' "
               f"{c[2]:+.3g} TTDspSS'' (expected 1, -{TOWER_HEIGHT:g} m, 1): the IMU estimate is not usable")
    return out


def blade_tips(rec, event: float) -> list[str]:
    """Part 5: the blades' tip deflections at the ring, raw and with the slow content removed."""
    out = []
    for hp in (None, 0.5, 0.8):
        _, _, P = phasors(rec, event, hp)
        ip = sum(P[f"IPDefl{i}"] for i in (1, 2, 3))
        oop = sum(P[f"OoPDefl{i}"] for i in (1, 2, 3))
        out.append(f"  {'raw' if hp is None else f'high-passed at {hp:g} Hz':22s} IPDefl1 {abs(P['IPDefl1']):.4f} at "
                   f"{_deg(P['IPDefl1'])}, OoPDefl1 {abs(P['OoPDefl1']):.4f} at {_deg(P['OoPDefl1'])}; sums of the "
                   f"three: in plane {abs(ip):.4f}, out of plane {abs(oop):.4f} m per MN m")
    return out


def file_budget(rec, event: float, model: Path, highpass_hz: float = 0.8) -> list[str]:
    """Part 6: the file's own ring through the documented structural dampers. FAST's RotTorq is DTTorSpr theta +
    DTTorDmp theta' of the drive-train DOF, so theta's ring is T / (k + lambda c) (lambda the ring's exponent); the
    blades' collective edge deflection is the three IPDefl's mean (high-passed). The ring's energy at its largest, the
    potential 1/2 k |theta|^2 + 3 1/2 K_e |q|^2 (the edge mode's bending stiffness; its centrifugal stiffening, +0.8 %,
    left out), and each damper's P / (2 w E): DTTorDmp, and BldEdDmp as ElastoDyn applies it (c = 2 zeta K_e / w_e on
    the modal DOF). The documented values: DTTorSpr, DTTorDmp from the model (ElastoDyn's), the blade from its file."""
    from benchmarks.grid_loss_rotor_physics import Blade

    dt = load_model(model)
    shaft = next(c for c in dt.couplings if c.name == "DTTorSpr")
    k, c = shaft.torsional, shaft.torsional_damping
    w, lam, P = phasors(rec, event, highpass_hz)
    theta = 1e6 / (k + lam * c)  # per MN m of RotTorq's ring
    q = sum(P[f"IPDefl{i}"] for i in (1, 2, 3)) / 3.0
    mode = Blade().mode
    Ke, we = mode.modal_stiffness, 2 * np.pi * mode.frequency_hz
    ce = 2 * 0.00477465 * Ke / we
    E = 0.5 * k * abs(theta) ** 2 + 3 * 0.5 * Ke * abs(q) ** 2
    P_shaft = 0.5 * c * w * w * abs(theta) ** 2
    P_edge = 3 * 0.5 * ce * w * w * abs(q) ** 2
    z = lambda p: 100 * p / (2 * w * E)  # noqa: E731
    return [f"  (channels high-passed at {highpass_hz:g} Hz) drive-train twist {abs(theta) * 1e3:.4f} mrad, the blades' "
            f"collective edge deflection {abs(q):.4f} m per MN m (edge mode K_e {Ke:.4g} N/m, {mode.frequency_hz:.4f} Hz, "
            f"BldEdDmp 0.477 %: c_e {ce:.4g} N s/m per blade)",
            f"  the ring's energy {E:.0f} J per (MN m)^2 (shaft {0.5 * k * abs(theta) ** 2:.0f}, blades "
            f"{1.5 * Ke * abs(q) ** 2:.0f}; the model's: 1113)",
            f"  DTTorDmp {z(P_shaft):.2f} points, BldEdDmp {z(P_edge):.2f} points: {z(P_shaft + P_edge):.2f} of the "
            f"fit's {100 * ring_metrics(rec.time, channel(rec, 'RotTorq', 'N-m'), event, fit_s=4.0).damping_ratio:.2f} %"]


def file_torque(rec, event: float, table_file, span: float = 1.0) -> list[str]:
    """Part 7: the file's own aerodynamic torque, from the drive train's angular momentum (GenTq 0 after the drop, the
    HSS brake 0): Q = d/dt (J_rotor RotSpeed + GenIner GBRatio^2 GenSpeed / GBRatio) + GBRatio GenTq, the slope of a
    straight line over windows of ``span`` s (the file's three digits: RotSpeed in 0.1 rpm steps); the blades' modal
    angular momentum 3 S IPDefl' (S = 1.257e5 kg m per blade), whose sign against RotSpeed the file does not say, is
    added with either sign and the spread printed. Against the quasi-steady torque along the file's own (RotSpeed R /
    WindVxi, BldPitch1, WindVxi), each window's mean: the Cq table with its edge value beyond it, with its last two
    pitch columns continued (the case's ``outside_table: linear``), and the BEM (`benchmarks.grid_loss_rotor_physics.
    bem_rotor`: the airfoils' polars)."""
    from benchmarks.grid_loss_rotor_physics import bem_rotor
    from mjdrive.io.rotor_performance import read_rotor_table
    from mjdrive.mechanics.rotor_aero import CqSurface

    t, C = rec.time, rec.channels
    Wr, Wg = channel(rec, "RotSpeed", "rad/s"), channel(rec, "GenSpeed", "rad/s") / 97.0
    J_r, J_g = 3.8677e7, 534.116 * 97.0 ** 2  # Jonkman 2009: rotor inertia; GenIner x GBRatio^2
    qd = CubicSpline(t, sum(C[f"IPDefl{i}"] for i in (1, 2, 3)))(t, 1)
    H = [J_r * Wr + J_g * Wg + sg * 1.257e5 * qd for sg in (0.0, 1.0, -1.0)]
    gen = 97.0 * channel(rec, "GenTq", "N-m")
    table = read_rotor_table(table_file)
    surf = CqSurface(table.tsr, table.pitch_rad, table.cq)
    rotor = bem_rotor()
    V, beta = C["WindVxi"], channel(rec, "BldPitch1", "rad")
    lam = Wr * TIP_RADIUS / V
    q = 0.5 * RHO * np.pi * TIP_RADIUS ** 3 * V ** 2
    Q_dyn = dynamic_inflow_torque(rotor, t, Wr, V, beta, start=event - 3.0)
    out = [f"  {'window':>13s} {'V m/s':>6s} {'lambda':>6s} {'pitch':>6s} {'file Q':>7s} {'+-':>5s} {'edge':>6s} "
           f"{'linear':>6s} {'BEM':>6s} {'BEM dyn':>7s}  [MN m]"]
    errs = {"edge": [], "linear": [], "BEM": [], "BEM dyn": []}
    errs_in = {"edge": [], "linear": [], "BEM": [], "BEM dyn": []}
    for a in np.arange(event - 2.05, event + 10.95 - span + 1e-9, span):
        k = (t >= a) & (t <= a + span + 1e-9)
        Qs = [np.polyfit(t[k], h[k], 1)[0] + gen[k].mean() for h in H]
        est = {"edge": float(np.mean(q[k] * surf.coefficient(lam[k], beta[k], outside="edge"))),
               "linear": float(np.mean(q[k] * surf.coefficient(lam[k], beta[k], outside="linear"))),
               "BEM": float(np.mean([qq * rotor.coefficients(x, b)[2] for qq, x, b in zip(q[k], lam[k], beta[k])])),
               "BEM dyn": float(np.mean(Q_dyn[k]))}
        for name, v in est.items():
            if np.degrees(beta[k].mean()) > 30.0:
                errs[name].append(v - Qs[0])
            elif a > event - 0.1:
                errs_in[name].append(v - Qs[0])
        out.append(f"  {a - event:5.2f}-{a - event + span:5.2f} s {V[k].mean():6.2f} {lam[k].mean():6.2f} "
                   f"{np.degrees(beta[k].mean()):6.1f} {Qs[0] / 1e6:7.2f} {(max(Qs) - min(Qs)) / 2e6:5.2f} "
                   + " ".join(f"{v / 1e6:6.2f}" for v in est.values()))
    out.append("  the windows after the drop within the table, RMS of (model - file): "
               + ", ".join(f"{n} {np.sqrt(np.mean(np.square(e))) / 1e6:.2f}" for n, e in errs_in.items()) + " MN m")
    out.append("  the windows above 30 deg pitch, RMS of (quasi-steady - file): "
               + ", ".join(f"{n} {np.sqrt(np.mean(np.square(e))) / 1e6:.2f}" for n, e in errs.items()) + " MN m")
    return out


def dynamic_inflow_torque(rotor, t, omega, wind, pitch, *, start: float, density: float = RHO) -> np.ndarray:
    """The BEM's torque [N m] along the samples (t, omega, wind, pitch) with Oye's first-order dynamic inflow: each
    section's induced velocities (a V, a' Omega r) relax to their quasi-steady values with tau_1 = 1.1 / (1 - 1.3 a_m)
    R / V (a_m the sections' mean axial induction, at most 0.5; OpenFAST's DBEMT time constant), exactly per step,
    from the quasi-steady state at ``start``; 0 before it."""
    R = rotor.s.tip_radius
    r = rotor.s.radius
    out = np.zeros(len(t))
    wn = wt = None
    for i in np.flatnonzero(t >= start):
        a, ap = rotor.inductions(omega[i] * R / wind[i], pitch[i])
        qn, qt = a * wind[i], ap * omega[i] * r
        if wn is None:
            wn, wt = qn, qt
        else:
            inner = (r > rotor.s.hub_radius + 1e-9) & (r < R - 1e-9)
            tau = 1.1 / (1.0 - 1.3 * min(float(np.mean(a[inner])), 0.5)) * R / wind[i]
            f = np.exp(-(t[i] - t[i - 1]) / tau)
            wn, wt = qn + (wn - qn) * f, qt + (wt - qt) * f
        out[i] = rotor.loads(omega[i], wind[i], pitch[i], wn, wt, density=density)[1]
    return out


def reference_modes(rec, event: float, span: float = 4.0) -> list[str]:
    """Part 8: is RotTorq's ring one mode? ESPRIT (the signal's Hankel matrix's leading singular vectors, their shift
    invariance; model orders 2-6) on RotTorq over the fit's window less a quadratic trend: each damped sinusoid's
    frequency, damping ratio and amplitude."""
    from scipy.linalg import hankel, lstsq, svd

    t = rec.time
    T = channel(rec, "RotTorq", "N-m")
    k = (t > event + 0.05) & (t <= event + span + 1e-9)
    y = T[k] - np.polyval(np.polyfit(t[k], T[k], 2), t[k])
    L = len(y) // 2
    U = svd(hankel(y[:L], y[L - 1:]), full_matrices=False)[0]
    out = []
    for p in (2, 4, 6):
        z = np.linalg.eigvals(lstsq(U[:-1, :p], U[1:, :p])[0])
        lam = np.log(z) / rec.dt
        c = lstsq(np.vander(z, len(y), increasing=True).T, y)[0]
        modes = sorted((abs(x.imag) / (2 * np.pi), -x.real / abs(x), abs(a)) for x, a in zip(lam, c) if x.imag > 0)
        out.append(f"  order {p}: " + ", ".join(f"{f:.3f} Hz {100 * zz:.2f} % {a / 1e3:.0f} kN m" for f, zz, a in modes))
    return out


def main(argv=None) -> int:
    a, sig, rec, event = grid_loss_inputs(argv)
    print("1. the file's aerodynamic channels:")
    for line in file_aerodynamics(rec, event):
        print(line)
    case, _ = load_case(Path(a.case))
    aero = AeroRotor(case.rotor.aerodynamics, Path(a.case).resolve().parent, 0.0)
    drop = event - sig.window[0]
    tl = np.linspace(drop, case.duration, 4001)
    beyond = tl[np.argmax(np.degrees(aero.pitch(tl)) > 30.0)] - drop
    print(f"2. the pitch leaves the Cq table (30 deg) {beyond:.2f} s after the drop; the ring fit's window is the 4 s "
          "after it")
    print("3. the model's damping budget at the ring (undamped mode, each damper's share):")
    lines, w, E1 = model_budget(Path(a.model), Path(a.case), drop)
    for line in lines:
        print(line)
    print("4. the floating platform's roll at the ring (the file's channels):")
    for line in platform(rec, event, E1):
        print(line)
    print("5. the blades' tip deflections at the ring (the file's channels, per MN m of RotTorq's ring):")
    for line in blade_tips(rec, event):
        print(line)
    print("6. the file's ring through the documented structural dampers (its own twist and edge deflection):")
    for line in file_budget(rec, event, Path(a.model)):
        print(line)
    print("7. the file's aerodynamic torque (the drive train's angular momentum) against the quasi-steady ones, times "
          "from the drop:")
    for line in file_torque(rec, event, case.rotor.aerodynamics.file):
        print(line)
    print("8. RotTorq's ring as damped sinusoids (ESPRIT over the 4 s fit window, less a quadratic trend):")
    for line in reference_modes(rec, event):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
