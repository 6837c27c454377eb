"""A rotor blade's first edgewise mode as the drive train sees it: the assumed-mode quantities ElastoDyn forms from
the distributed blade properties and its polynomial mode shape phi(x) (x = s / L, phi(1) = 1), and the torsional
two-inertia equivalent of a rotor whose blades bend edgewise.

With the hub angle theta and the edgewise tip deflection q of each of N blades (in the rotor plane, distance
r = r_hub + s from the shaft axis), T = 1/2 J theta'^2 + N S theta' q' + 1/2 N M q'^2, V = 1/2 N K q^2, with
M = int m phi^2 ds, K = int EI phi''^2 ds, S = int m r phi ds and J the rotor's polar inertia. The same energies
are those of a disc of inertia J_m = N S^2 / M on a torsional spring k_e = J_m K / M to a hub of J - J_m (the
disc's angle theta + (M / S) q): J_m is the blades' participating (modal) inertia, the rest turns rigidly with the
hub, and k_e / J_m is the blade's own edgewise frequency squared on a hub held still.

Aerodynamic loads act on the blade sections, whose in-plane velocity is the hub's plus the modal one:
v(r) = r theta' + phi(r) q' = a phi psi' + (r - a phi) theta' in the equivalent's angles (psi the disc's, a = S / M).
A quasi-steady section damper c(r) per unit span (-dF/dv) therefore reaches the disc and the hub as the matrix
int c [a phi, r - a phi]^T [a phi, r - a phi] dr (`AeroShares`), and a load f(r) as the torques
(int a phi f, int (r - a phi) f): the rigid rotor's aerodynamic damping D = -dQ/dOmega (int c r^2) is not one damper
on one inertia. When the edge mode's direction leaves the rotor plane (the blade's structural twist plus its pitch),
its motion also changes the sections' angle of attack: the lift's damping of that component
(`edgewise_lift_damping`), which the rigid rotor's Cq slope does not contain.

`PitchedModes` / `pitched_modes`: the first flap and edge modes together, with ElastoDyn's twisted shape functions
(each mode's curvature about the section's principal axes, turned by the structural twist, integrated twice), in the
blade's pitched frame: as the blades feather the edge mode turns out of the rotor plane and the flap mode into it, so
the hub couples to both through S_k(beta) = int m r u_t,k (cos beta, sin beta of the pitched-frame moments), and
`PitchedModes.rotor_equations` gives the collective (hub, flap, edge) equations with the pitch prescribed in time."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class EdgewiseMode:
    """One blade's first edgewise mode (per blade, SI) and its drive-train equivalent for ``blades`` blades."""

    blade_mass: float  # int m ds [kg]
    first_moment_root: float  # int m s ds [kg m]
    inertia_root: float  # int m s^2 ds [kg m^2]
    inertia_shaft: float  # int m r^2 ds [kg m^2], about the shaft axis
    modal_mass: float  # M [kg]
    modal_stiffness: float  # K [N/m], bending only
    coupling: float  # S = int m r phi ds [kg m]
    frequency_hz: float  # sqrt(K / M) / 2 pi, root held, not spinning
    blades: int

    @property
    def participation(self) -> float:
        """S^2 / (M J_blade): the share of a blade's polar inertia that takes part in its edgewise mode."""
        return self.coupling ** 2 / (self.modal_mass * self.inertia_shaft)

    def equivalent(self, rotor_inertia: float, hub_inertia: float, damping_ratio: float) -> dict:
        """The two-inertia equivalent of a rotor of polar inertia ``rotor_inertia`` whose hub alone has
        ``hub_inertia``: the blades' modal inertia (the participation of the blades' share J - J_hub), the rest on
        the hub, the edgewise spring and its damper c = 2 zeta J_m w_e (the blade's structural damping ratio)."""
        Jm = self.participation * (rotor_inertia - hub_inertia)
        w = 2 * np.pi * self.frequency_hz
        return {"modal_inertia": Jm, "hub_side_inertia": rotor_inertia - Jm, "stiffness": Jm * w * w,
                "damping": 2 * damping_ratio * Jm * w}


def _poly(c: np.ndarray, x: np.ndarray, derivative: int = 0) -> np.ndarray:
    """sum_k c_k x^(k+2) (c: the x^2 ... x^6 coefficients) or its first or second derivative in x."""
    out = np.zeros_like(x)
    for k, ck in enumerate(c):
        p = k + 2
        if derivative == 0:
            out += ck * x ** p
        elif derivative == 1:
            out += ck * p * x ** (p - 1)
        else:
            out += ck * p * (p - 1) * x ** (p - 2)
    return out


def edgewise_mode(fraction, mass_per_length, edge_stiffness, shape, *, span: float, hub_radius: float,
                  blades: int = 3) -> EdgewiseMode:
    """The first edgewise mode of a blade of flexible ``span`` [m] from ``hub_radius`` [m]: stations ``fraction``
    (n,) of the span, ``mass_per_length`` (n,) [kg/m] and ``edge_stiffness`` (n,) [N m^2] (the adjustment factors
    applied), ``shape`` the x^2 ... x^6 coefficients of phi (sum 1: phi(1) = 1). Trapezoidal rule over the stations
    with the properties linear between them."""
    x = np.asarray(fraction, float)
    c = np.asarray(shape, float)
    if abs(c.sum() - 1.0) > 1e-3:
        raise ValueError(f"edgewise mode shape: its coefficients sum to {c.sum():.6g}, not 1 (phi(1) = 1)")
    xf = np.unique(np.concatenate([x, np.linspace(0.0, 1.0, 2001)]))  # the polynomial resolved between stations
    m = np.interp(xf, x, mass_per_length)
    EI = np.interp(xf, x, edge_stiffness)
    s = xf * span
    r = hub_radius + s
    phi, d2 = _poly(c, xf), _poly(c, xf, 2) / span ** 2
    tr = np.trapezoid
    M, K = tr(m * phi * phi, s), tr(EI * d2 * d2, s)
    return EdgewiseMode(tr(m, s), tr(m * s, s), tr(m * s * s, s), tr(m * r * r, s), M, K, tr(m * r * phi, s),
                        float(np.sqrt(K / M) / (2 * np.pi)), blades)


def mode_shape(shape, x) -> np.ndarray:
    """phi at the span fractions ``x`` of the x^2 ... x^6 coefficients ``shape``."""
    return _poly(np.asarray(shape, float), np.asarray(x, float))


@dataclass(frozen=True)
class AeroShares:
    """How quasi-steady section loads spread over the span reach the two-inertia equivalent (disc of the blades'
    modal inertia, hub): ``torque`` = int a phi f / int r f, the share of the aerodynamic torque on the disc (the
    hub takes 1 - torque; > 1 where the tip's modal motion exceeds the rigid one, a phi > r), and
    ``damping`` = int c (a phi)^2 / int c r^2."""

    torque: float
    damping: float

    def damping_matrix(self, rotor_damping: float) -> np.ndarray:
        """(2, 2) on the (disc, hub) spins of the rigid rotor's aerodynamic damping D = -dQ/dOmega = int c r^2
        spread over the sections: D [[g2, g1 - g2], [g1 - g2, 1 - 2 g1 + g2]] (g1 = ``torque``, g2 = ``damping``;
        all entries sum to D: a rigid rotation sees D)."""
        g1, g2 = self.torque, self.damping
        return rotor_damping * np.array([[g2, g1 - g2], [g1 - g2, 1.0 - 2.0 * g1 + g2]])

    def relative_damping(self, rotor_damping: float) -> float:
        """The part of ``damping_matrix`` beyond the rank-one damper on the torque-weighted speed
        g1 psi' + (1 - g1) theta': D (g2 - g1^2) on the relative angle psi - theta (>= 0, Cauchy-Schwarz)."""
        return rotor_damping * (self.damping - self.torque ** 2)


def aero_shares(shape, *, span: float, hub_radius: float, modal_ratio: float, radius, section_damping) -> AeroShares:
    """`AeroShares` of section dampers ``section_damping`` (n,) (-dF/dv per unit span, any common scale) at the radii
    ``radius`` (n,) [m] from the shaft axis on the flexible span (hub_radius ... hub_radius + span), the load at
    each section c(r) r (a section's tangential force and its slope in the tangential speed scale alike);
    ``modal_ratio`` a = S / M [m] (`EdgewiseMode`), ``shape`` the mode's x^2 ... x^6 coefficients. Trapezoidal rule
    over the given sections."""
    r = np.asarray(radius, float)
    c = np.asarray(section_damping, float)
    if r.shape != c.shape or r.size < 1 or np.any(c < 0) or not np.any(c > 0):
        raise ValueError("aero shares: radius and section_damping need the same (n,) shape, dampers >= 0, one > 0")
    x = (r - hub_radius) / span
    if np.any(x < -1e-9) or np.any(x > 1 + 1e-9):
        raise ValueError(f"aero shares: radii {r.min():g}-{r.max():g} m leave the flexible span "
                         f"{hub_radius:g}-{hub_radius + span:g} m")
    u = modal_ratio * mode_shape(shape, x)
    integ = (lambda y: float(np.trapezoid(y, r))) if r.size > 1 else (lambda y: float(y[0]))
    d = integ(c * r * r)
    return AeroShares(integ(c * r * u) / d, integ(c * u * u) / d)


def edgewise_lift_damping(shape, *, span: float, hub_radius: float, modal_ratio: float, blades: int, radius, chord,
                          twist, pitch: float, omega: float, wind: float, density: float,
                          lift_slope: float = 2 * np.pi, induction: float = 0.0) -> float:
    """The lift's damping [N m s/rad] of the blades' edge mode on the equivalent's relative angle psi - theta when the
    mode's direction is at theta_e = pitch + twist(r) to the rotor plane: a section moving at u along it changes its
    angle of attack by u sin(theta_e - phi) / W (phi = atan(V (1 - a_i) / (Omega r)) the inflow angle, W its speed
    sqrt((Omega r)^2 + (V (1 - a_i))^2)), the lift 1/2 rho c W^2 C_L,alpha of that acts back along it with
    sin(theta_e - phi) (the edge direction lies along the chord: theta_e - phi is minus the angle of attack). Less
    the in-plane motion's own lift term (theta_e = 0, already in the rigid rotor's dQ/dOmega):
    N a^2 int 1/2 rho c W C_L,alpha phi_m^2 [sin^2(theta_e - phi) - sin^2(phi)] dr.
    Quasi-steady; ``induction`` a_i the rotor's mean axial induction factor, the same at every section (momentum
    theory from the thrust coefficient: a_i = (1 - sqrt(1 - C_T)) / 2); the lift slope ``lift_slope`` [1/rad]
    uniform (thin aerofoil 2 pi), no stall; the mode's coupling to the hub kept at its in-plane value. ``radius``,
    ``chord`` [m], ``twist`` [rad]: (n,) along the flexible span."""
    r, c, tw = (np.asarray(v, float) for v in (radius, chord, twist))
    if not (r.shape == c.shape == tw.shape) or r.size < 2:
        raise ValueError("edgewise lift damping: radius, chord and twist need the same (n,) shape, n >= 2")
    if omega < 0 or wind < 0 or density <= 0 or not 0.0 <= induction < 1.0:
        raise ValueError(f"edgewise lift damping: omega {omega:g}, wind {wind:g} must be >= 0, density > 0, "
                         f"induction {induction:g} in [0, 1)")
    phi_m = mode_shape(shape, (r - hub_radius) / span)
    axial = wind * (1.0 - induction)
    W = np.hypot(omega * r, axial)
    inflow = np.arctan2(axial, omega * r)
    lift = np.sin(pitch + tw - inflow) ** 2 - np.sin(inflow) ** 2
    return float(blades * modal_ratio ** 2 * np.trapezoid(0.5 * density * c * W * lift_slope * phi_m ** 2 * lift, r))


@dataclass(frozen=True)
class PitchedModes:
    """One blade's first flap and first edge modes (index 0 flap, 1 edge) with ElastoDyn's twisted shape functions:
    each mode's curvature phi''(s) acts about the section's principal axes, turned by the structural twist
    theta_s(s) (ElastoDyn's TwistedSF: flap curvature (cos, -sin) theta_s, edge (sin, cos) theta_s on (j1, j2)), and
    is integrated twice from the root, so a mode's deflection has an out-of-plane part ``out_of_plane`` p(s) and an
    in-plane part ``in_plane`` q(s) in the blade's pitched frame (at zero pitch: p downwind, q in the direction of
    rotation). The pitch beta turns that frame about the blade axis in the same sense as the twist (both towards
    feather): in the rotor plane u_t = q cos beta + p sin beta, out of it u_n = p cos beta - q sin beta, so the flap
    mode moves into the plane as the blades feather (theta = beta + theta_s: flap in-plane sin theta, edge cos theta
    in the untwisted limit). Per blade, SI; stations ``s`` along the flexible span, r = hub radius + s (no precone)."""

    s: np.ndarray  # (n,) [m] from the blade root
    radius: np.ndarray  # (n,) [m] from the shaft axis
    mass: np.ndarray  # (n,) [kg/m]
    out_of_plane: np.ndarray  # (2, n) p of (flap, edge) [m per m of the mode's coordinate]
    in_plane: np.ndarray  # (2, n) q
    stiffness: np.ndarray  # (2,) [N/m] bending: int FlpStff phi_f''^2, int EdgStff phi_e''^2 (ElastoDyn's KBF, KBE)
    geometric: np.ndarray  # (2, 2) [kg]: int (int_s^L m r ds') (p_j' p_k' + q_j' q_k') ds; x Omega^2: centrifugal stiffening
    blades: int

    def components(self, pitch: float) -> tuple[np.ndarray, np.ndarray]:
        """(u_t, u_n) (2, n) of the two modes at blade pitch ``pitch`` [rad]: in the rotor plane (direction of
        rotation) and out of it (downwind)."""
        c, sn = np.cos(pitch), np.sin(pitch)
        return self.in_plane * c + self.out_of_plane * sn, self.out_of_plane * c - self.in_plane * sn

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """(2, 2) int m (p_j p_k + q_j q_k) ds [kg] (pitch-independent: the pitch turns both parts)."""
        p, q = self.out_of_plane, self.in_plane
        return np.trapezoid(self.mass * (p[:, None] * p[None] + q[:, None] * q[None]), self.s, axis=-1)

    @cached_property
    def _moments(self) -> tuple[np.ndarray, np.ndarray]:
        mr = self.mass * self.radius
        return np.trapezoid(mr * self.in_plane, self.s, axis=-1), np.trapezoid(mr * self.out_of_plane, self.s, axis=-1)

    def coupling(self, pitch: float) -> np.ndarray:
        """(2,) S_k = int m r u_t,k ds [kg m]: each mode's coupling to the hub's rotation."""
        sq, sp = self._moments
        return sq * np.cos(pitch) + sp * np.sin(pitch)

    def coupling_rate(self, pitch: float) -> np.ndarray:
        """(2,) dS_k / dbeta = int m r u_n,k ds (d u_t / dbeta = u_n, d u_n / dbeta = -u_t)."""
        sq, sp = self._moments
        return sp * np.cos(pitch) - sq * np.sin(pitch)

    @cached_property
    def gyroscopic(self) -> np.ndarray:
        """(2, 2) int m (q_j p_k - p_j q_k) ds [kg] (antisymmetric, pitch-independent): the modes' velocities' coupling
        when the pitch turns their deflections about the blade axis."""
        p, q = self.out_of_plane, self.in_plane
        return np.trapezoid(self.mass * (q[:, None] * p[None] - p[:, None] * q[None]), self.s, axis=-1)

    def rotor_equations(self, rotor_inertia: float, pitch: float, rate: float = 0.0, acceleration: float = 0.0,
                        omega: float = 0.0, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, C, K) (3, 3) on (hub angle, collective flap q_f, collective edge q_e) of a rotor of total polar inertia
        ``rotor_inertia`` whose ``blades`` blades move alike, with the pitch beta(t) prescribed (value, ``rate``,
        ``acceleration``): M x'' + C x' + K x = generalized forces, from Lagrange's equations of
        T = 1/2 x'^T M(beta) x' + beta' x'^T G(beta) x + 1/2 beta'^2 x^T H x (a section's velocity r theta' t +
        sum_k q_k' u_k + beta' q_k du_k/dbeta), so C = dM/dt + beta' (G - G^T) (Coriolis of the turning deflection)
        and K = beta'' G + beta' dG/dt - beta'^2 H + the bending stiffness and the centrifugal stiffening at the
        rotor speed ``omega`` (the flexible modes' in-plane centrifugal softening, -omega^2 int m u_t^2, and the
        modes' structural damping are left out). The hub row is d/dt (J theta' + N sum_k d/dt (S_k(beta) q_k)): the
        rotor's angular momentum. ``scale`` multiplies the blades' inertia and stiffness alike (frequencies kept)."""
        N = self.blades
        S, dS, Mb, Gb = self.coupling(pitch), self.coupling_rate(pitch), self.mass_matrix, self.gyroscopic
        M = np.zeros((3, 3))
        M[0, 0] = rotor_inertia
        M[0, 1:] = M[1:, 0] = scale * N * S
        M[1:, 1:] = scale * N * Mb
        C = np.zeros((3, 3))
        C[0, 1:] = 2.0 * rate * scale * N * dS
        C[1:, 1:] = 2.0 * rate * scale * N * Gb
        K = np.zeros((3, 3))
        K[0, 1:] = scale * N * (acceleration * dS - rate ** 2 * S)
        K[1:, 1:] = scale * N * (acceleration * Gb - rate ** 2 * Mb + np.diag(self.stiffness) + omega ** 2 * self.geometric)
        return M, C, K


def pitched_modes(fraction, mass_per_length, flap_stiffness, edge_stiffness, flap_shape, edge_shape, twist, *,
                  span: float, hub_radius: float, blades: int = 3, points: int = 4001) -> PitchedModes:
    """`PitchedModes` from ElastoDyn's blade data (stations ``fraction`` (n,), ``mass_per_length``,
    ``flap_stiffness``, ``edge_stiffness`` with the adjustment factors applied, the structural ``twist`` [rad], the
    x^2 ... x^6 coefficients of BldFl1Sh and BldEdgSh), on ``points`` stations (properties linear between the file's);
    the twisted curvatures integrated twice by the trapezoidal rule. With the twist zero the parts are the
    polynomials themselves (flap all out of plane, edge all in plane)."""
    from scipy.integrate import cumulative_trapezoid as cum

    x = np.linspace(0.0, 1.0, points)
    s = x * span
    r = hub_radius + s
    m = np.interp(x, fraction, mass_per_length)
    th = np.interp(x, fraction, twist)
    c, sn = np.cos(th), np.sin(th)
    curv = {k: _poly(np.asarray(v, float), x, 2) / span ** 2 for k, v in (("flap", flap_shape), ("edge", edge_shape))}
    # (p, q) curvatures: flap (cos, sin) theta_s, edge (-sin, cos) theta_s (ElastoDyn's j1, -j2: q along the rotation)
    kp = np.array([curv["flap"] * c, -curv["edge"] * sn])
    kq = np.array([curv["flap"] * sn, curv["edge"] * c])
    twice = lambda k: cum(cum(k, s, axis=-1, initial=0.0), s, axis=-1, initial=0.0)  # noqa: E731
    slope = lambda k: cum(k, s, axis=-1, initial=0.0)  # noqa: E731
    p, q = twice(kp), twice(kq)
    dp, dq = slope(kp), slope(kq)
    EI = np.array([np.interp(x, fraction, flap_stiffness), np.interp(x, fraction, edge_stiffness)])
    K = np.trapezoid(EI * np.array([curv["flap"], curv["edge"]]) ** 2, s, axis=-1)
    mr = m * r
    outboard = np.trapezoid(mr, s) - cum(mr, s, initial=0.0)  # int_s^L m r ds'
    geo = np.trapezoid(outboard * (dp[:, None] * dp[None] + dq[:, None] * dq[None]), s, axis=-1)
    return PitchedModes(s, r, m, p, q, K, geo, blades)


__all__ = ["AeroShares", "EdgewiseMode", "PitchedModes", "aero_shares", "edgewise_lift_damping", "edgewise_mode",
           "mode_shape", "pitched_modes"]
