"""The probes of the linear schemes (``linear.py``), sharing the run's linearised equations, their response
window and their motion over the whole run.

The map is exact, so its in-band roots have no frequency or amplitude error (the followed map's are the
trapezoidal rule's, ``angle_follow.trapezoid_errors``); it grows only where the linearised model does. What the
linearisation leaves out is measured instead: the angle probe (with carrier-dependent coefficients, the map frozen at
the start pose must not depend on the angle the carriers turn through) and the speed probe (the centrifugal and
gyroscopic forces linearised about the start's speed).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ...analysis.linear import LinearisationError
from ..angle_follow import trapezoid_errors
from ..bearing_forces import refusal
from ..gauss_follow import held_rule_errors
from ..linear_map import LinearEquations, LinearMap, NotLinear, loaded_equations, map_of, run_map
from ..probes import inband_error
from .base import Failure, ProbeResult, bound_ratio

ANGLE_FRACTIONS = (0.25, 0.5, 0.75, 1.0)  # the linear scheme's angle probe: these fractions of the angle a run turns
ANGLE_GRID = 4096  # steps of the linear map over the whole run that give the angles it reaches
ANGLE_NEGLIGIBLE_RAD = 1e-3  # a run whose parts turn less than this needs no angle probe
# the angle probe compares every force above this fraction of the largest (the response probe's 1 % floor hid the
# NREL carrier bearings' side forces, 0.6 % of the largest force, which a frozen map holds fixed in direction while
# they turn with the carrier: 200 % of their swing over a 600 s run, against MuJoCo's run)
ANGLE_FLOOR = 1e-4
# a rule whose errors are measured (``held_errors``) states the largest at the run's turns times this, for
# the angles between them (the exponential collocation on NREL 5 MW at 1e-3 s, the low-speed carrier at 0.7 and 2.0 rad:
# the fatigue case's accumulated phase 0.0306 and 0.0182 rad, a spread of 1.7; python -m benchmarks.exp_collocation)
HELD_SAFETY = 2.0


class LinearProver:
    """The linear schemes' probes on one run (``stepping.Prover.linear``): the equations about the run's starting
    state built once, the followed ones when asked for, each one's response window once per step."""

    def __init__(self, cdt, *, bandwidth_hz, bounds, duration, excitation, nonlinear=None, rest=None):
        self.cdt, self.band, self.bounds, self.duration, self.ex = cdt, bandwidth_hz, bounds, duration, excitation
        self.rest, self.nonlinear, self.laws = rest, nonlinear, cdt.nonlinear_bearings is not None  # laws: bearings'
        self._lm, self._followed, self._whole, self._window, self.angles = None, None, None, {}, {}  # angles: probed

    def frozen(self) -> LinearEquations:
        """The run's linearised equations about its starting state (built once, on the run's linearisation at rest
        when it starts there; the rolling bearings' laws' tangents there, ``loaded_equations``; NotLinear, ...)."""
        if self.nonlinear:
            raise NotLinear(self.nonlinear)
        if self.ex is None:
            raise NotLinear("no response window of the case to prove the linearised equations on")
        if self._lm is None:
            q, v = self.ex.state(0.0)  # the run's starting state
            at_rest = self.rest is not None and np.array_equal(q, self.rest.qpos) and np.array_equal(v, self.rest.qvel)
            self._lm = (loaded_equations if self.laws else LinearEquations)(self.cdt, q, v, lin=self.rest if at_rest else None)
        return self._lm

    def followed(self) -> LinearEquations:
        """The same equations with the carrier angles followed (``angle_follow.py``; built once; the laws beyond the bulk)."""
        if self._followed is None:
            self._followed = self.frozen().with_laws() if self.laws else self.frozen().following()
        return self._followed

    def _roots(self, h: float, n_run: int) -> ProbeResult:
        """The in-band roots of the linearised equations and the exact map's growth per step."""
        try:
            lm = self.frozen()
        except (NotLinear, LinearisationError) as exc:  # gear excitation alone: the linear-local scheme may take it
            local = {"local_forces_apply": True} if getattr(self.ex, "gears", None) is not None else {}
            return ProbeResult.fail(Failure.NOT_LINEAR, f"not linear: {exc}", local)
        f, z = lm.frequencies()
        inside = f <= self.band
        modes = [{"frequency_hz": float(a), "damping_ratio": float(b), "omega_h": float(2 * np.pi * a * h),
                  "frequency_error": 0.0, "amplitude_change_per_100_periods": 0.0} for a, b in zip(f[inside], z[inside])]
        mu = float(np.abs(np.exp(lm.s * h)).max(initial=0.0))
        tol = max(1e-8, min(1e-6, 0.01 / max(n_run, 1)))
        r = {"max_abs_mu": mu, "max_frequency_error": 0.0, "max_amplitude_change": 0.0,
             "growth_tolerance_per_step": tol, "rigid_block": int(lm.r)}
        if not mu <= 1 + tol:
            return ProbeResult.fail(Failure.UNSTABLE, f"unstable: the linearised equations grow, |mu| = {mu:.9g} per "
                                    f"step > 1 + {tol:.2g}", r, modes=modes)
        return ProbeResult(r, tuple(modes))

    def eigen(self, scheme, h: float, n_run: int) -> ProbeResult:
        """The frozen map: its roots, then the angle probe (a map that depends on the angle fails: ``ANGLES``)."""
        res = _refused(self, scheme) or self._roots(h, n_run)
        if res.failure:
            return res
        ra, frozen_bad = self.angle_probe(h)
        self.angles = ra | ({"carrier_angles_followed": frozen_bad.removeprefix("not linear: ")} if frozen_bad else {})
        r = res.measured | self.angles
        if frozen_bad:
            return ProbeResult.fail(Failure.ANGLES, frozen_bad, r, modes=res.modes)
        return ProbeResult(r, res.modes)

    def followed_eigen(self, scheme, h: float, n_run: int) -> ProbeResult:
        """The map that follows the carrier angles is the scheme's rule (``scheme.mode_errors``: the trapezoidal rule's,
        the Gauss-Legendre rule's): its in-band errors at h."""
        res = _refused(self, scheme) or self._roots(h, n_run)
        if res.failure:
            return res
        r = res.measured | self.angles
        f, z = self.frozen().frequencies()
        inside = f <= self.band
        fe, ae = (held_errors(self, h, scheme.exponential, f[inside], r) if getattr(scheme, "exponential", 0.0) else
                  getattr(scheme, "mode_errors", _trapezoid_mode_errors)(f[inside], z[inside], h))  # measured, or a formula
        for x, a, b in zip(res.modes, fe, ae):
            x.update(frequency_error=float(a), amplitude_change_per_100_periods=float(b))
        r.update(max_frequency_error=float(np.abs(fe).max(initial=0.0)),
                 max_amplitude_change=float(np.abs(ae).max(initial=0.0)))
        ratio = bound_ratio(self.bounds, r["max_frequency_error"], r["max_amplitude_change"])
        if ratio > 1:
            return ProbeResult.fail(Failure.ACCURACY, f"in-band frequency error {100 * r['max_frequency_error']:.3g} %, "
                                    f"amplitude change {100 * r['max_amplitude_change']:.3g} % per 100 periods (the "
                                    f"carrier angles followed: {getattr(scheme, 'rule', 'the trapezoidal rule')})", r, modes=res.modes, ratio=ratio)
        return ProbeResult(r, res.modes)

    def window(self, lm: LinearEquations, h: float, turn: np.ndarray | None = None, stages: int | None = None,
               exponential: float = 0.0):
        """(t, channels) of the response window stepped by the map of ``lm``; ``turn``: its start state turned rigidly
        by these positions (the angle probe); ``stages``, ``exponential``: the followed map's rule (``map_of``; None:
        the trapezoidal rule). The run's own windows (no turn) are computed once per step and rule: the probes share."""
        own = turn is None and (lm is self._lm or lm is self._followed)
        key = (lm is self._followed, h, stages if lm.follow else None, exponential)
        if own and key in self._window:
            return self._window[key]
        out = self._window_of(lm, h, turn, stages, exponential)
        if own:
            self._window[key] = out
        return out

    def _window_of(self, lm: LinearEquations, h: float, turn, stages: int | None = None, exponential: float = 0.0):
        ex = self.ex
        q, v = ex.state(ex.t0)
        q = q + turn if turn is not None else q
        n = int(round(ex.duration / h))
        t = h * np.arange(n + 1)
        W = _map_run(lm, h, lm.to_w(q, v, 0.0), lambda x: ex.loads(ex.t0 + x), t, stages, exponential)
        Q, V = lm.physical(W, t)
        return ex.t0 + t, ex.channels(Q, V, lm.frozen(Q))

    def whole_run(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, Q, V) of the linear map over the whole run on ``ANGLE_GRID`` steps (exact for loads linear between
        them): the motion the run makes, for the angle and speed probes (computed once)."""
        if self._whole is None:
            lm = self.frozen()
            t = np.linspace(0.0, self.duration, ANGLE_GRID + 1)
            W = LinearMap(lm, t[1]).run(lm.to_w(lm.q0, lm.v0, 0.0), self.ex.loads(t), np.arange(len(t)))
            self._whole = (t, *lm.physical(W, t))
        return self._whole

    def speed(self, scheme, h: float, n_run: int) -> ProbeResult:
        """The map keeps the start's centrifugal and gyroscopic forces, linearised in the speed: at the speed
        farthest from the start's that the run reaches (``whole_run``), MuJoCo's force at the start pose minus the
        linearised one, applied statically (the elastic modes), must move every force channel (above ``ANGLE_FLOOR``
        of the largest) by less than the response bound of its swing in the response window."""
        lm = self.frozen()
        _, Y0 = self.window(lm, h)
        if not Y0.shape[1]:  # no mesh or bearing force to move
            return ProbeResult()
        t, _, V = self.whole_run()
        Vr = lm.v0 + lm.rigid_part(V - lm.v0)  # the rigid spin at each time
        k = int(np.argmax(np.abs(Vr - lm.v0).max(axis=1)))
        dv = Vr[k] - lm.v0
        m = self.cdt.model
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:] = lm.q0, Vr[k]
        saved = m.wrap_prm.copy()
        try:
            if self.cdt.has_rotating_coefficients():
                self.cdt.refresh(d)
            mujoco.mj_forward(m, d)
            R = (d.qfrc_passive - d.qfrc_bias + _laws(self.cdt, d.qpos)) - (lm.F0 - lm.C @ dv)  # what it leaves out
        finally:
            m.wrap_prm[:] = saved
        elastic = ~np.isin(np.arange(lm.n), np.flatnonzero(np.abs(np.diag(lm.Km)) < 1e-9 * np.abs(lm.Km).max()))
        Ke = lm.Km[np.ix_(elastic, elastic)]
        e = lm.Phi[:, elastic] @ np.linalg.solve(Ke, lm.Phi[:, elastic].T @ R)
        q0 = lm.q0[None]
        dY = np.abs(self.ex.channels(q0 + e, lm.v0[None], lm.frozen(q0)) - self.ex.channels(q0, lm.v0[None],
                                                                                          lm.frozen(q0)))[0]
        scale = np.abs(Y0).max(axis=0)
        keep = scale >= ANGLE_FLOOR * max(scale.max(), 1e-300)
        worst = float((dY[keep] / scale[keep]).max()) if keep.any() else 0.0
        r = {"speed_change_rad_s": float(np.abs(dv).max()), "speed_residual_effect": worst}
        if not worst <= self.bounds.response_error:
            return ProbeResult.fail(Failure.NOT_LINEAR, f"not linear: the speed changes by up to {np.abs(dv).max():.4g} "
                                    f"rad/s at t = {t[k]:.4g} s, and the centrifugal and gyroscopic forces left out of "
                                    f"the linearisation move a force by {worst:.3g} of its swing "
                                    f"(> {self.bounds.response_error:g})", r)
        return ProbeResult(r)

    def turns(self) -> tuple[list[np.ndarray], float]:
        """The rigid turns at ``ANGLE_FRACTIONS`` of the largest angle the run reaches (``whole_run``), at most one
        revolution of the slowest turning part; [] when nothing turns more than ``ANGLE_NEGLIGIBLE_RAD``."""
        lm = self.frozen()
        q_start, turning = lm.q0, self.cdt.turning_angles()
        t, Q, _ = self.whole_run()
        R = np.outer(t, lm.v0) + lm.rigid_part(Q - q_start - np.outer(t, lm.v0))  # the rigid turn at each time
        reach = np.abs(R[:, turning]).max(axis=1)
        if reach.max() < ANGLE_NEGLIGIBLE_RAD:
            return [], float(reach.max())
        rates = np.abs(R[-1, turning]) / max(float(reach.max()), 1e-300)
        slow = float(rates[rates > 1e-9].min()) if np.any(rates > 1e-9) else 1.0
        top = min(reach.max(), 2 * np.pi / slow)  # the slowest part at most once round
        return [R[int(np.argmax(reach >= f * top))] for f in ANGLE_FRACTIONS], float(reach.max())

    def angle_probe(self, h) -> tuple[dict, str | None]:
        """With carrier-dependent coefficients: the map is frozen at the start pose, so the run's response must not
        depend on the angle its parts turn through (``turns``): at each turn the response window of the map frozen
        there against the one at the start pose."""
        cdt = self.cdt
        if not cdt.has_rotating_coefficients():
            return {}, None
        lm = self.frozen()
        q_start, turning = lm.q0, cdt.turning_angles()
        turns, reached = self.turns()
        r = {"angle_reached_rad": reached}
        if not turns:
            return r, None
        _, Y0 = self.window(lm, h)
        spread, worst, done = 0.0, 0.0, 0
        # largest turn first, ending at the first beyond the bound (same verdict; a turn is a linearisation: 3 of 5 in NREL's)
        for done, turn in enumerate(turns[::-1], 1):  # (LinearEquations leaves the model's coefficients as they were)
            tw, Yk = self.window(LinearEquations(cdt, q_start + turn, lm.v0), h, turn)
            e = inband_error(tw, Yk, tw, Y0, self.band, floor=ANGLE_FLOOR)[0]
            spread, worst = (e, float(np.abs(turn[turning]).max())) if e > spread else (spread, worst)
            if not spread <= self.bounds.response_error:
                break
        r.update(angle_spread=spread, angle_probe_turns_rad=[float(np.abs(x[turning]).max()) for x in turns],
                 angle_probe_turns_evaluated=done)
        if not spread <= self.bounds.response_error:
            return r, (f"not linear: the response depends on the carrier angle (turned {worst:.3g} rad: in-band "
                       f"difference {spread:.3g} > {self.bounds.response_error:g}); the map is frozen at the start")
        return r, None


def _laws(cdt, qpos: np.ndarray):
    """What MuJoCo's passive forces lack of the rolling bearings' laws at qpos (the callback's correction, as the
    bulk's F0 holds it: ``bearing_forces.BearingForces.loaded``), or 0 without laws."""
    nl = cdt.nonlinear_bearings
    return nl.correction(qpos) if nl is not None else 0.0


def held_errors(prover: LinearProver, h: float, exponential: float, f: np.ndarray, r: dict) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of the followed map of ``prover`` at h (the 2-stage Gauss
    nodes, ``exponential`` as ``gauss_follow.GaussFollowingMap``'s) on the in-band modes f [Hz] of the start: measured,
    not a formula. At each of the run's turns (``LinearProver.turns``; the start pose when nothing turns) the map's
    one-step matrix with H held there against the exact roots of those held equations (``gauss_follow.held_rule_errors``);
    per mode the root nearest f (within 5 %; else the turn's largest), the largest over the turns, times ``HELD_SAFETY``
    (magnitudes). The map's growth, its largest |eigenvalue| beyond the Gauss map's over the turns (into ``r``,
    ``held_growth_per_step``), counts as every mode's amplitude change over its 100 periods (at most 100 %): a map that
    grows where the equations do not fails the accuracy bound on it."""
    lm = prover.followed()
    if getattr(prover, "_held", None) is None:  # the turning angles at each turn, once
        turns = prover.turns()[0] if prover.cdt.has_rotating_coefficients() else []
        prover._held = [(lm.q0 + t)[lm.turning_parts.angles].copy() for t in turns] or [lm.q0[lm.turning_parts.angles]]
    fe, ae, growth = np.zeros(len(f)), np.zeros(len(f)), 0.0
    for angles in prover._held:
        s, de, da, g = held_rule_errors(lm, h, angles, exponential, 1.05 * prover.band)
        growth = max(growth, g)
        fs = s.imag / (2 * np.pi)
        for k, fk in enumerate(f):
            j = int(np.argmin(np.abs(fs - fk))) if len(fs) else -1
            near = j >= 0 and abs(fs[j] - fk) <= 0.05 * fk
            fe[k] = max(fe[k], abs(de[j]) if near else float(np.abs(de).max(initial=0.0)))
            ae[k] = max(ae[k], abs(da[j]) if near else float(np.abs(da).max(initial=0.0)))
    r["held_growth_per_step"] = growth
    with np.errstate(over="ignore"):  # over each mode's 100 periods, at most 100 % (a finite ratio for the search)
        grown = np.minimum(np.expm1(100 / np.maximum(f * h, 1e-300) * np.log1p(max(growth, 0.0))), 1.0)
    return HELD_SAFETY * fe, np.maximum(HELD_SAFETY * ae, grown)


def _refused(prover: LinearProver, scheme) -> ProbeResult | None:
    """The scheme's refusal of the run's rolling-bearing laws (``bearing_forces.refusal``), or None (the eigen probes'
    first check); where the laws apply (roller bearings) the frozen map's failure says so, so that the followed map
    takes them (``LinearScheme.follow_ups``)."""
    why = refusal(prover.cdt, scheme.name) if prover.laws else None
    if why is None:
        return None
    return ProbeResult.fail(Failure.NOT_LINEAR, f"not linear: {why}", {"bearing_laws_apply": refusal(prover.cdt) is None})


def _map_run(lm: LinearEquations, h: float, w0: np.ndarray, loads, t: np.ndarray, stages: int | None,
             exponential: float = 0.0) -> np.ndarray:
    """W at every step t of the map of ``lm`` from w0 under ``loads(t)``: the exact map, or with the angles followed the
    trapezoidal rule (``stages`` None) or the Gauss-Legendre rule of that many stages (its loads at the stage times)."""
    return run_map(map_of(lm, h, stages, exponential), w0, loads(t), np.arange(len(t)), t, loads)[0]


def _trapezoid_mode_errors(f: np.ndarray, z: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of the trapezoidal rule at h on the modes of natural
    frequency ``f`` [Hz] and damping ratio ``z``. An overdamped mode (zeta >= 1) does not oscillate: no frequency error
    to judge, and the rule is A-stable on its real roots (zero; its roots used to give NaN, which passed the bound
    check silently)."""
    fe, ae = np.zeros(len(f)), np.zeros(len(f))
    osc = z < 1
    if osc.any():
        s = 2 * np.pi * f[osc] * (-z[osc] + 1j * np.sqrt(1 - z[osc] ** 2))
        fe[osc], ae[osc] = trapezoid_errors(s, h)
    return fe, ae
