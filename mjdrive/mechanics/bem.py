"""Quasi-steady blade-element momentum theory of a rotor in axial inflow: the power, thrust and torque coefficients
Cp, Ct, Cq(lambda, beta) from the blades' sections (radius, chord, twist, static airfoil polars), where a rotor
performance table (`mechanics.rotor_aero.CqSurface`) has no data: pitched towards feather, at low tip-speed ratio.

Ning's single-residual form (S. A. Ning, "A simple solution method for the blade element momentum equations with
guaranteed convergence", Wind Energy 17, 2014): per section one equation in the inflow angle phi,
  f(phi) = sin(phi) / (1 - a) - cos(phi) (1 - k') / lambda_r     (momentum and empirical region, phi > 0)
  f(phi) = sin(phi) (1 - k) - cos(phi) (1 - k') / lambda_r       (propeller brake, phi < 0)
with lambda_r = Omega r / V, k = sigma' c_n / (4 F sin^2 phi), k' = sigma' c_t / (4 F sin phi cos phi),
sigma' = B c / (2 pi r), c_n = c_l cos phi + c_d sin phi, c_t = c_l sin phi - c_d cos phi, alpha = phi - (twist + pitch),
Prandtl's tip and hub losses F, a = k / (1 + k) up to k = 2/3 and Buhl's empirical correction above it, a' = k' / (1 - k');
solved by bracketing (scipy's brentq) on (0, pi/2], then [-pi/4, 0), then (pi/2, pi). The loads
dT = 1/2 rho W^2 B c c_n dr, dQ = 1/2 rho W^2 B c c_t r dr, W^2 = (V (1 - a))^2 + (Omega r (1 + a'))^2, trapezoidal over
the given sections; Cq = Q / (1/2 rho pi R^3 V^2), Ct = T / (1/2 rho pi R^2 V^2), Cp = lambda Cq. No precone, tilt,
shear or dynamic inflow: the axial-flow quasi-steady rotor."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import Akima1DInterpolator
from scipy.optimize import brentq

_EPS = 1e-6


@dataclass(frozen=True)
class BladeSections:
    """The aerodynamic sections of one blade: ``radius`` (n,) [m] from the shaft axis (rising, hub radius to tip),
    ``chord`` (n,) [m], ``twist`` (n,) [rad], ``polars`` a list of (alpha [rad] (m,), c_l (m,), c_d (m,)) per section;
    ``hub_radius``, ``tip_radius`` [m], ``blades``."""

    radius: np.ndarray
    chord: np.ndarray
    twist: np.ndarray
    polars: tuple
    hub_radius: float
    tip_radius: float
    blades: int = 3

    def __post_init__(self):
        r = np.asarray(self.radius, float)
        if r.ndim != 1 or r.size < 2 or np.any(np.diff(r) <= 0) or r[0] < self.hub_radius - 1e-9 \
                or r[-1] > self.tip_radius + 1e-9:
            raise ValueError("BEM sections: the radii must rise within hub_radius ... tip_radius")
        if len(self.polars) != r.size or np.shape(self.chord) != r.shape or np.shape(self.twist) != r.shape:
            raise ValueError("BEM sections: one chord, twist and polar per radius")


def _interp(alpha, values):
    alpha, values = np.asarray(alpha, float), np.asarray(values, float)
    if alpha.size < 3:
        return lambda x: np.interp(x, alpha, values)
    return Akima1DInterpolator(alpha, values)


class BEMRotor:
    """A rotor of three (``blades``) equal blades for `coefficients`."""

    def __init__(self, sections: BladeSections):
        self.s = sections
        self._last = None
        self._cl = [_interp(a, cl) for a, cl, _ in sections.polars]
        self._cd = [_interp(a, cd) for a, _, cd in sections.polars]

    def _section(self, k: int, lam_r: float, theta: float):
        """(c_n W^2 / V^2, c_t W^2 / V^2) of section ``k`` at local speed ratio ``lam_r`` and twist + pitch ``theta``
        (the loads per 1/2 rho V^2 c)."""
        s = self.s
        r, c, B = s.radius[k], s.chord[k], s.blades
        sigma = B * c / (2 * np.pi * r)

        def coeffs(phi):
            alpha = (phi - theta + np.pi) % (2 * np.pi) - np.pi
            cl, cd = float(self._cl[k](alpha)), float(self._cd[k](alpha))
            return cl * np.cos(phi) + cd * np.sin(phi), cl * np.sin(phi) - cd * np.cos(phi)

        def loss(phi):
            sp = abs(np.sin(phi))
            ft = 2 / np.pi * np.arccos(np.exp(-B / 2 * (s.tip_radius - r) / (r * sp)))
            fh = 2 / np.pi * np.arccos(np.exp(-B / 2 * (r - s.hub_radius) / (s.hub_radius * sp)))
            return max(ft * fh, 1e-9)

        def induction(phi):
            cn, ct = coeffs(phi)
            F = loss(phi)
            sp, cp = np.sin(phi), np.cos(phi)
            k = sigma * cn / (4 * F * sp * sp)
            kp = sigma * ct / (4 * F * sp * cp)
            if phi > 0:
                if k <= 2 / 3:
                    a = k / (1 + k)
                else:  # Buhl's empirical correction of the momentum equation
                    g1, g2, g3 = 2 * F * k - (10 / 9 - F), 2 * F * k - F * (4 / 3 - F), 2 * F * k - (25 / 9 - 2 * F)
                    a = 1 - 1 / (2 * np.sqrt(g2)) if abs(g3) < 1e-6 else (g1 - np.sqrt(max(g2, 0.0))) / g3
            else:
                a = k / (k - 1) if k > 1 else 0.0
            return a, kp, k, cn, ct

        def residual(phi):
            a, kp, k, _, _ = induction(phi)
            if phi > 0:
                return np.sin(phi) / (1 - a) - np.cos(phi) * (1 - kp) / lam_r
            return np.sin(phi) * (1 - k) - np.cos(phi) * (1 - kp) / lam_r

        phi = None
        for lo, hi in ((_EPS, np.pi / 2), (-np.pi / 4, -_EPS), (np.pi / 2, np.pi - _EPS)):
            try:
                if residual(lo) * residual(hi) < 0:
                    phi = brentq(residual, lo, hi, xtol=1e-10)
                    break
            except (ZeroDivisionError, FloatingPointError):
                continue
        if phi is None:
            return 0.0, 0.0
        a, kp, _, cn, ct = induction(phi)
        ap = kp / (1 - kp)
        self._last = (a, ap)
        w2 = (1 - a) ** 2 + (lam_r * (1 + ap)) ** 2  # W^2 / V^2
        return cn * w2, ct * w2

    def _frozen_loads(self, k: int, u_n: float, u_t: float, theta: float) -> tuple[float, float]:
        """(F_n, F_t) per unit span / (1/2 rho c) of section ``k`` in the relative inflow (u_n downwind, u_t against the
        rotation) [m/s]: the normal (thrust) and tangential (driving) components of lift and drag."""
        phi = np.arctan2(u_n, u_t)
        alpha = (phi - theta + np.pi) % (2 * np.pi) - np.pi
        cl, cd = float(self._cl[k](alpha)), float(self._cd[k](alpha))
        w2 = u_n * u_n + u_t * u_t
        return w2 * (cl * np.cos(phi) + cd * np.sin(phi)), w2 * (cl * np.sin(phi) - cd * np.cos(phi))

    def inductions(self, tsr: float, pitch: float) -> tuple[np.ndarray, np.ndarray]:
        """(a, a') (n,) at each section at tip-speed ratio ``tsr`` and pitch ``pitch`` [rad] (0 at the hub and tip and
        where no inflow angle solves the section)."""
        s = self.s
        a, ap = np.zeros(len(s.radius)), np.zeros(len(s.radius))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for k, r in enumerate(s.radius):
                if r >= s.tip_radius - 1e-9 or r <= s.hub_radius + 1e-9:
                    continue
                self._last = None
                self._section(k, tsr * r / s.tip_radius, s.twist[k] + pitch)
                if self._last is not None:
                    a[k], ap[k] = self._last
        return a, ap

    def loads(self, omega: float, wind: float, pitch: float, axial_induced, tangential_induced, *,
              density: float) -> tuple[float, float]:
        """(thrust [N], torque [N m]) with the sections' induced velocities given, not solved: ``axial_induced`` w_n
        (n,) [m/s] against the wind (the inflow V - w_n), ``tangential_induced`` w_t (n,) [m/s] with the rotation (the
        section's relative in-plane speed Omega r + w_t); a dynamic-inflow model's loads, its inductions lagging the
        quasi-steady ones (`inductions`)."""
        s = self.s
        n, t = np.zeros(len(s.radius)), np.zeros(len(s.radius))
        for k, r in enumerate(s.radius):
            if r >= s.tip_radius - 1e-9 or r <= s.hub_radius + 1e-9:
                continue
            n[k], t[k] = self._frozen_loads(k, wind - axial_induced[k], omega * r + tangential_induced[k],
                                            s.twist[k] + pitch)
        q = 0.5 * density * s.blades * s.chord
        return float(np.trapezoid(q * n, s.radius)), float(np.trapezoid(q * t * s.radius, s.radius))

    def frozen_derivatives(self, tsr: float, pitch: float, wind: float, *, density: float) -> np.ndarray:
        """(4, n) per unit span at each section [N s/m^2]: dF_t/dv_t, dF_t/dv_n, dF_n/dv_t, dF_n/dv_n of a section
        moving at v_t in the direction of rotation and v_n downwind, its inductions a, a' held at their BEM values
        (the frozen wake: the section's own quasi-steady aerodynamics at a frequency well above the wake's, R / V);
        F_t the driving (torque) force, F_n the thrust. Zero at the hub and tip (their losses)."""
        s = self.s
        R = s.tip_radius
        omega = tsr * wind / R
        out = np.zeros((4, len(s.radius)))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for k, r in enumerate(s.radius):
                if r >= R - 1e-9 or r <= s.hub_radius + 1e-9:
                    continue
                self._last = None
                self._section(k, tsr * r / R, s.twist[k] + pitch)
                if self._last is None:
                    continue
                a, ap = self._last
                un, ut = wind * (1 - a), omega * r * (1 + ap)
                h = 1e-3 * np.hypot(un, ut)
                q = 0.5 * density * s.chord[k]
                th = s.twist[k] + pitch
                dt = [(np.array(self._frozen_loads(k, un, ut + h, th)) - self._frozen_loads(k, un, ut - h, th)) / (2 * h)]
                dn = [(np.array(self._frozen_loads(k, un - h, ut, th)) - self._frozen_loads(k, un + h, ut, th)) / (2 * h)]
                (dFn_dvt, dFt_dvt), (dFn_dvn, dFt_dvn) = dt[0], dn[0]
                out[:, k] = q * np.array([dFt_dvt, dFt_dvn, dFn_dvt, dFn_dvn])
        return out

    def coefficients(self, tsr: float, pitch: float) -> tuple[float, float, float]:
        """(Cp, Ct, Cq) at tip-speed ratio ``tsr`` = Omega R / V (> 0) and blade pitch ``pitch`` [rad] (positive to
        feather), R the tip radius."""
        if not tsr > 0:
            raise ValueError(f"BEM: tip-speed ratio {tsr!r} must be > 0")
        s = self.s
        R, B = s.tip_radius, s.blades
        n = np.zeros(len(s.radius))
        t = np.zeros(len(s.radius))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for k, r in enumerate(s.radius):
                if r >= R - 1e-9 or r <= s.hub_radius + 1e-9:
                    continue  # the tip and hub losses take the loads to zero there
                n[k], t[k] = self._section(k, tsr * r / R, s.twist[k] + pitch)
        # per 1/2 rho V^2: dT = B c n dr, dQ = B c t r dr
        T = B * np.trapezoid(s.chord * n, s.radius)
        Q = B * np.trapezoid(s.chord * t * s.radius, s.radius)
        cq = Q / (np.pi * R ** 3)
        return tsr * cq, T / (np.pi * R ** 2), cq

    def table(self, tsr, pitch) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Cp, Ct, Cq), each (len(tsr), len(pitch)), on the grid ``tsr`` x ``pitch`` [rad]."""
        out = np.array([[self.coefficients(float(x), float(b)) for b in pitch] for x in tsr])
        return out[..., 0], out[..., 1], out[..., 2]


__all__ = ["BEMRotor", "BladeSections"]
