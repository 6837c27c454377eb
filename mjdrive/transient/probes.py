"""The probes that prove a step on the run's own model (with its dampers, at its initial spin).

``eigen_probe``: the eigenvalues of the one-step map x_{n+1} = G x_n, from MuJoCo's finite-differenced
transition matrix (``mjd_transitionFD``) of the step (the core: of its ``discrete`` substep, composed with
the extrapolation), against the continuous eigenvalues s at the same state (a run's shared linearisation,
``analysis.linear.StateLinearisation``; with rigid ties those of mj_forward's accelerations, ``forward_eigenvalues``,
the ties' soft-constraint spring in). Every mode, damped or not, proportional damping or not: a discrete eigenvalue mu is the exact
per-step factor of its mode, so the numerical frequency (arg mu / h) and decay (log|mu| / h) need no fit,
and |mu| <= 1 is stability. In-band modes are paired with the continuous ones by least total distance.
The rigid-body motions (s = 0, a Jordan block that finite differences split) are left out.

``simulate`` integrates a window with a MuJoCo-stepped scheme (the loads given per step, the rotating
coefficients refreshed every step), ``inband_error`` compares two runs' force channels after a zero-phase low-pass
at the band edge: ``element_error`` the element-scaled in-band error (GUIDE section 4: the response probe, the
shadow windows of ``verify``, the benchmarks), ``inband_error`` the former max-over-largest metric with its floor, kept
for the angle probe of the linear schemes (a map against the same map turned: no element's swing to scale by). ``spin_growth``: the energy growth of a perturbed rigid spin. ``modal_probe``: the
former time-domain probe of MuJoCo's integrators (a free vibration of every mode, fitted), kept for comparison.

Every function takes the scheme as an object (``schemes.Scheme``: ``configure``, ``transition``, ``integrate``):
nothing here switches on a scheme's name.
"""

from __future__ import annotations

import contextlib

import mujoco
import numpy as np
import scipy.interpolate
import scipy.linalg
import scipy.optimize
import scipy.signal

from ..analysis.energies import joint_stiffness, kinetic_energies, spring_energies
from ..analysis.linear import forward_jacobian, mass_matrix, scaled_jacobian, unit_mass_scaling
from ..analysis.modes import normal_modes
from ..mjcf.builder import CompiledDriveTrain
from ..mjcf.nonlinear_bearings import bearing_laws
from .core import PoseAhead

MUJOCO_TOLERANCE = mujoco.MjOption().tolerance  # MuJoCo's default solver tolerance (1e-8)


class model_state:
    """Restore what a probe changes on the model: integrator, step, flags, the tie settings, the rotating
    coefficients; MuJoCo's warning printer silent meanwhile (a probe may try a step that blows up)."""

    def __init__(self, m: mujoco.MjModel):
        self.m = m

    def __enter__(self):
        m = self.m
        self._saved = (m.opt.timestep, m.opt.integrator, m.opt.disableflags, m.opt.tolerance, m.eq_solref.copy(),
                       m.eq_solimp.copy(), m.wrap_prm.copy())
        self._warning = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(lambda msg: None)
        return self

    def __exit__(self, *exc):
        m = self.m
        (m.opt.timestep, m.opt.integrator, m.opt.disableflags, m.opt.tolerance, m.eq_solref[:], m.eq_solimp[:],
         m.wrap_prm[:]) = self._saved
        mujoco.set_mju_user_warning(self._warning)
        return False


def set_method(m: mujoco.MjModel, h: float, scheme, *, ties_like: tuple[float, object] | None = None) -> None:
    """The model integrated by ``scheme`` (``schemes.Scheme``) at step h, rigid ties stiffened to the MuJoCo step it
    takes, no automatic reset. ``ties_like`` (h_run, run_scheme): the rigid ties as the run stiffens them instead (a
    reference of the run's own model: the ties' soft-constraint spring depends on the step, so RK4 at a quarter step
    with its own ties is another model). A linear map's ties are exact: then the reference's own, stiffest ties."""
    dt = scheme.configure(m, h)
    if ties_like is not None and m.neq:
        dt_run = ties_like[1].configure(m, ties_like[0])
        scheme.configure(m, h)
        # a scheme MuJoCo does not step (the linear map) holds its ties exact: the stiffest the reference takes
        dt = dt_run if dt_run is not None else dt
    if dt is not None:
        stiffen_ties(m, dt)


def stiffen_ties(m: mujoco.MjModel, dt: float) -> None:
    """Make the rigid ties (joint equalities) as stiff as MuJoCo's soft constraints allow at step ``dt``:
    time constant 2 dt (the stability limit of the explicit integrators), critical damping, impedance 0.9999. A tie
    then behaves like a spring far above any band of interest (omega ~ 1 / (2 dt))."""
    if m.neq:
        m.eq_solref[:] = [2.0 * dt, 1.0]
        m.eq_solimp[:] = [0.9999, 0.9999, 0.001, 0.5, 2.0]


class undamped:
    """The model's joint and tendon dampers set to zero meanwhile (``keep``: left as they are)."""

    def __init__(self, m: mujoco.MjModel, keep: bool = False):
        self.m, self.keep = m, keep

    def __enter__(self):
        self._saved = self.m.tendon_damping.copy(), self.m.dof_damping.copy()
        if not self.keep:
            self.m.tendon_damping[:], self.m.dof_damping[:] = 0.0, 0.0
        return self

    def __exit__(self, *exc):
        self.m.tendon_damping[:], self.m.dof_damping[:] = self._saved
        return False


def forward_eigenvalues(m: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, *,
                        ties_like: tuple[float, object] | None = None) -> np.ndarray:
    """The continuous eigenvalues of mj_forward's dynamics (``analysis.linear.forward_jacobian``): what a model with
    rigid ties needs, their soft-constraint spring part of the system, as the model holds them or ``ties_like``
    (h, scheme) as a run at step h with that scheme stiffens them. Without ties they are the shared linearisation's
    (``analysis.linear.StateLinearisation.eigenvalues``), which a run uses."""
    with model_state(m):
        if ties_like is not None:
            set_method(m, *ties_like)
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER  # qacc of mj_forward: the continuous acceleration
        return np.linalg.eigvals(forward_jacobian(m, qpos, qvel))


def step_map(m: mujoco.MjModel, h: float, scheme, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """The one-step map at (qpos, qvel), in unit-mass coordinates (``analysis.linear.unit_mass_scaling``), by central differences of one
    step as a run takes it (``scheme.transition``: ``mj_step``, the core's ``CoreStepper``): (2nv, 2nv) on (q, v),
    (3nv, 3nv) on (q, v, a) for the core with rho_inf < 1.

    MuJoCo leaves a tendon spring whose length is exactly zero (inside its dead band [0, 0]) out of the
    ``discrete`` metric, so the map is taken about qpos plus a tiny fixed random offset (no tendon at zero
    length; the springs are linear, so the map is the same)."""
    nv = m.nv
    qpos = qpos + 1e-9 * np.random.default_rng(12345).standard_normal(nv)
    d = mujoco.MjData(m)
    Tq, Tq_inv = unit_mass_scaling(m, qpos)
    with model_state(m):
        set_method(m, h, scheme)
        # the scheme's own map: the metric solved to MuJoCo's default tolerance (finite differences of a looser
        # solve are noise); what the core's solve tolerance leaves is in the response probe, which runs the run's
        m.opt.tolerance = MUJOCO_TOLERANCE
        f, extra = scheme.transition(m, d, h)
        x0 = np.concatenate([qpos, qvel] + [np.zeros(nv)] * extra)
        return scaled_jacobian(f, x0, Tq, Tq_inv, nv)


RIGID_ROOT = 1e-6  # a continuous root below this fraction of the largest |s| is a rigid-body motion


def rigid_roots(s: np.ndarray) -> np.ndarray:
    """(len(s),) bool: the rigid-body roots of the continuous eigenvalues ``s`` (their Jordan block, split by
    roundoff into a tiny real or imaginary pair)."""
    return np.abs(s) <= RIGID_ROOT * max(float(np.abs(s).max(initial=0.0)), 1e-300)


def _rigid_count(s: np.ndarray) -> int:
    return int(np.sum(rigid_roots(s)))


def eigen_probe(m: mujoco.MjModel, h: float, scheme, *, qpos: np.ndarray, qvel: np.ndarray,
                bandwidth_hz: float, s_cont: np.ndarray | None = None) -> dict:
    """Per in-band mode (natural frequency |s| <= 2 pi ``bandwidth_hz``): frequency error and amplitude change of the
    step against the continuous system (over 100 periods, or over the mode's decay time 1 / (zeta omega)
    when that is shorter: a damped mode's amplitude matters only while it lasts); the largest |mu| of every other mode (stability).
    ``s_cont``: the continuous eigenvalues when already known (a run's: ``stepping.Prover``; default: from
    ``forward_eigenvalues`` of the bare model)."""
    s = forward_eigenvalues(m, qpos, qvel) if s_cont is None else s_cont
    mu = np.linalg.eigvals(step_map(m, h, scheme, qpos, qvel))
    n0 = _rigid_count(s)
    s = s[np.argsort(np.abs(s))][n0:]
    mu = mu[np.argsort(np.abs(mu - 1.0))][n0:]  # the rigid motions: the eigenvalues closest to 1
    mu = mu[np.abs(mu) > 1e-300]
    wb = 2 * np.pi * bandwidth_hz
    # in band by the natural frequency |s|: a nearly critically damped pole far above the band (a rigid tie's
    # soft-constraint spring stiffened to the step, |s| ~ 1 / h) has a small imaginary part, not an in-band mode
    cont = s[(s.imag >= 0) & (np.abs(s) <= wb)]
    disc = np.log(mu[mu.imag >= 0].astype(complex)) / h
    modes = []
    if len(cont) and len(disc):
        cost = np.abs(disc[None, :] - cont[:, None]) / np.abs(cont[:, None])
        rows, cols = scipy.optimize.linear_sum_assignment(cost)
        for i, j in zip(rows, cols):
            c, dd = cont[i], disc[j]
            if c.imag > 0:  # over 100 periods, or the mode's decay time 1 / (zeta omega) when shorter
                per100 = min(100 * 2 * np.pi / c.imag, 1.0 / max(-c.real, 1e-300))
                modes.append({"frequency_hz": float(c.imag / (2 * np.pi)), "damping_ratio": float(-c.real / abs(c)),
                              "omega_h": float(abs(c) * h), "frequency_error": float(dd.imag / c.imag - 1),
                              "amplitude_change_per_100_periods": float(np.expm1((dd.real - c.real) * per100))})
            else:  # an overdamped (real) pole: its rate error
                modes.append({"frequency_hz": 0.0, "decay_rate_s": float(-c.real), "omega_h": float(abs(c) * h),
                              "frequency_error": float(dd.real / c.real - 1), "amplitude_change_per_100_periods": 0.0})
    modes.sort(key=lambda e: e["frequency_hz"])
    return {"modes": modes, "max_abs_mu": float(np.abs(mu).max()) if len(mu) else 0.0,
            "n_modes_in_band": len(modes), "n_rigid_eigenvalues": n0,
            "stiffest_hz": float(np.abs(s).max() / (2 * np.pi)) if len(s) else 0.0}


def midpoint_refresh(cdt: CompiledDriveTrain, span_s: float):
    """The turning coefficients refreshed at the pose the carriers reach halfway to the next refresh (``span_s``
    later: qpos + span_s / 2 qvel), for a reference. Refreshed at the start pose and held, the coefficients lag
    the turning by half a span on average, a first-order error: RK4 refreshed every step at the start pose converges
    as h, not h^4, on a turning side load (Lin & Parker at 60 rpm: 4.4e-2, 1.1e-2 of a planet mesh's ripple at
    1.25e-5, 3.1e-6 s against 7.8e-7 s); at the midpoint pose the lag's error is second order."""
    m = cdt.model
    if m.nq != m.nv:  # not scalar joints: the start pose
        return cdt.refresh
    half, pose = 0.5 * span_s, PoseAhead(m.nq)

    def refresh(d):
        cdt.refresh(pose.of(d, half))

    return refresh


def simulate(cdt: CompiledDriveTrain, scheme, h: float, n: int, qpos: np.ndarray,
             qvel: np.ndarray, loads, t0: float = 0.0, *, refresh_every: int = 1,
             bias_correction: bool = False, ties_like: tuple[float, object] | None = None,
             laws: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(Q, V) (n + 1, nv) at t0 + k h of ``n`` steps of ``scheme`` (a ``schemes.SteppedScheme``) from (qpos, qvel);
    ``loads(t)`` (k,) -> (k, nv) applied generalised forces (evaluated at the scheme's load times: the core's, the
    steps' middles for MuJoCo's integrators, which hold them constant over a step: the midpoint rule of the step's
    impulse). ``ties_like``: the rigid ties of that run (``set_method``); the turning coefficients refreshed as a run
    of the scheme refreshes them: at the midpoint pose of each refresh span (``midpoint_refresh``; MuJoCo's
    integrators, ``core.MujocoStepper``'s ``predict``; a reference, MuJoCo's RK4, the same way) or at the positions
    the core predicts itself (``predicts_refresh``). ``laws``: the rolling bearings' own laws act (the run's
    ``cdt.nonlinear_bearings``, `mjcf.nonlinear_bearings`; False: their compiled tangent springs alone)."""
    m = cdt.model
    d = mujoco.MjData(m)
    refresh = None
    if cdt.has_rotating_coefficients():
        refresh = cdt.refresh if scheme.predicts_refresh else midpoint_refresh(cdt, refresh_every * h)
    with model_state(m), (bearing_laws(cdt) if laws else contextlib.nullcontext()):
        set_method(m, h, scheme, ties_like=ties_like)
        d.qpos[:], d.qvel[:] = qpos, qvel
        if refresh is not None:
            refresh(d)
        return scheme.integrate(m, d, h, n, loads, t0, refresh=refresh, refresh_every=refresh_every,
                                bias_correction=bias_correction)


def lowpass(y: np.ndarray, fs: float, f_hz: float) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass of ``y`` (n, channels) sampled at ``fs`` [Hz] (none when the
    band edge is at or above Nyquist); the ends padded over 3 / f_hz of time (odd extension), whatever fs."""
    if f_hz >= 0.5 * fs or len(y) < 30:
        return y
    sos = scipy.signal.butter(4, f_hz, fs=fs, output="sos")
    return scipy.signal.sosfiltfilt(sos, y, axis=0, padlen=min(len(y) - 1, int(round(3 * fs / f_hz))))


DECIMATED_RATE_BANDS = 160.0  # a decimated stream keeps at least this many times the band edge
ANTI_ALIAS_ORDER, ANTI_ALIAS_BANDS = 8, 36.0  # its causal Butterworth: order, cut-off in band edges (every side's)
FILTERED_BANDS = 80.0  # a side is put through that filter only at a rate of at least this many band edges
WARM_LAGS = 20  # the filter warmed up over this many of its delays of odd extension before the first sample
WINDOW_SIDE_BYTES = 16 * 2**20  # a window side beyond this is decimated (``held_decimated``; its low-pass takes ~10x)


def held_decimated(samples: int, channels: int, rates=(), bandwidth_hz: float = 0.0) -> bool:
    """Whether a window's sides (the larger ``samples`` x ``channels``) are kept decimated (``Decimated``): beyond
    ``WINDOW_SIDE_BYTES``, and only where the sides' ``rates`` [Hz] are one rate (then one filter treats both alike:
    the full-rate error to 1e-3) that takes the anti-alias filter (``FILTERED_BANDS`` x ``bandwidth_hz``): a converged
    run's own windows (its RK4 at half the step kept at every other step, the run's grid). Shorter windows, and sides
    at different rates, keep every sample, as they always did: filtered at different rates (or one side filtered, one
    not) the sides' first samples differ where a mode rings hard at the window's start, and the band's low-pass reads
    that as error, up to 10x or more (tests/test_verification.py)."""
    rates = [float(r) for r in rates]
    one = bool(rates) and max(rates) - min(rates) <= 1e-9 * max(rates)
    return (samples * channels * 8 > WINDOW_SIDE_BYTES and one and min(rates) >= FILTERED_BANDS * bandwidth_hz)


class Decimated:
    """A signal (n, channels) pushed in chunks at ``fs`` [Hz] from time ``t0`` and, with ``decimate``, put through a
    causal anti-alias Butterworth (``ANTI_ALIAS_ORDER``, cut-off ``ANTI_ALIAS_BANDS`` x ``bandwidth_hz``: the same for
    every side of a window, whatever its rate, so that their phases in the band agree) streamed across the chunks
    (``sosfilt`` with its state, warmed up on the odd extension before the first sample, as the band's low-pass pads)
    and kept at fs / D (D the largest whole factor leaving at least ``DECIMATED_RATE_BANDS`` x the band edge, 1 at a
    lower rate), its group delay in the band taken off the times; without ``decimate``, every sample, unfiltered.
    In the band the filter is that delay (gain 1 to 1e-14 at the band edge, its phase within 5e-6 rad of the delay),
    and a mode that would fold into the band (above the decimated rate less the band edge) is taken down by 1e-5 or
    more first (tests/test_verification.py: the element-scaled error of two decimated sides against the full-rate
    one's)."""

    def __init__(self, fs: float, bandwidth_hz: float, t0: float = 0.0, *, decimate: bool = True):
        if decimate and fs < FILTERED_BANDS * bandwidth_hz:
            raise ValueError(f"Decimated: a rate of {fs:.4g} Hz is below {FILTERED_BANDS:g} x the band edge "
                             f"{bandwidth_hz:g} Hz (``held_decimated`` keeps such windows whole)")
        self.D = max(1, int(fs // (DECIMATED_RATE_BANDS * bandwidth_hz))) if decimate else 1
        self.fs, self.t0, self.chunks, self.n, self.zi, self.first = fs, t0, [], 0, None, None
        self.sos, self.delay = None, 0.0
        if decimate:
            self.sos = scipy.signal.butter(ANTI_ALIAS_ORDER, ANTI_ALIAS_BANDS * bandwidth_hz, fs=fs, output="sos")
            f = np.linspace(0.05, 1.0, 20) * bandwidth_hz  # the in-band phase's slope: its delay
            phase = np.unwrap(np.angle(scipy.signal.sosfreqz(self.sos, worN=f, fs=fs)[1]))
            self.delay = float(-np.polyfit(2 * np.pi * f, phase, 1)[0])

    def push(self, Y: np.ndarray) -> None:
        Y = np.asarray(Y, dtype=float)
        if not len(Y):
            return
        if self.first is None:
            self.first = Y[0].copy()
        if self.sos is not None:
            if self.zi is None:  # warmed up on the odd extension before the start, as the band's low-pass pads
                warm = 2.0 * Y[0] - Y[min(len(Y) - 1, WARM_LAGS * max(self.lag, 1)):0:-1]
                zi = scipy.signal.sosfilt_zi(self.sos)[:, :, None] * warm[:1][None, :, :]
                _, self.zi = scipy.signal.sosfilt(self.sos, warm, axis=0, zi=zi)
            Y, self.zi = scipy.signal.sosfilt(self.sos, Y, axis=0, zi=self.zi)
        # kept: the samples from the delay on (the first stands for t0, not for a time before it: a side's first
        # sample where the other's is, so that the band's low-pass pads both alike) every D-th
        first = max(self.lag - self.n, (self.lag - self.n) % self.D)
        self.chunks.append(Y[first::self.D].copy())
        self.n += len(Y)

    @property
    def lag(self) -> int:
        """The filter's delay in samples, rounded: the first sample kept."""
        return int(round(self.delay * self.fs))

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """(t, Y) at the decimated rate, the filter's delay taken off t (the first sample within half a step of t0;
        filtered as the rest: a window's ``start_error`` on decimated sides compares filtered first samples)."""
        Y = np.concatenate(self.chunks) if self.chunks else np.zeros((0, 0 if self.first is None else len(self.first)))
        return self.t0 + (self.lag - self.delay * self.fs + self.D * np.arange(len(Y))) / self.fs, Y


def _inband(t, Y, t_ref, Y_ref, bandwidth_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Both signals low-passed at ``bandwidth_hz`` on their own uniform grids, the reference interpolated (cubic) to
    ``t``, the first and last 2 / bandwidth (where the filter's ends differ with the sampling rate) left out."""
    return inband_pair(t, Y, t_ref, Y_ref, bandwidth_hz)[1:]


def inband_pair(t, Y, t_ref, Y_ref, bandwidth_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(the times kept, Y, Y_ref there): ``_inband`` with its times (the shadow windows' in-band sides)."""
    a = lowpass(Y, 1.0 / (t[1] - t[0]), bandwidth_hz)
    b = lowpass(Y_ref, 1.0 / (t_ref[1] - t_ref[0]), bandwidth_hz)
    if len(t_ref) != len(t) or not np.allclose(t_ref, t, rtol=0, atol=1e-9 * max(abs(t[-1]), 1.0)):
        b = scipy.interpolate.CubicSpline(t_ref, b, axis=0)(t)
    edge = 2.0 / bandwidth_hz
    inner = (t >= t[0] + edge) & (t <= t[-1] - edge)
    if inner.sum() < 2:
        inner[:] = True
    return np.asarray(t)[inner], a[inner], b[inner]


def inband_error(t: np.ndarray, Y: np.ndarray, t_ref: np.ndarray, Y_ref: np.ndarray, bandwidth_hz: float,
                 *, floor: float = 1e-2) -> tuple[float, int]:
    """The former metric, kept only for the linear schemes' angle probe (``schemes.linear_probes``: a map against the
    same map frozen at a turned pose, its own ``ANGLE_FLOOR``); everything that judges accuracy takes
    ``element_error``. (max over channels of max|y - y_ref| / max|y_ref|, the channel where it is) after a low-pass at
    ``bandwidth_hz`` of both on their own uniform grids; the reference is interpolated (cubic) to ``t``; the
    first and last 2 / bandwidth of the window, where the filter's ends differ with the sampling rate, are
    left out. Channels whose reference stays below ``floor`` x the largest channel's are left out: unloaded ones,
    and the cross-axis residuals of balanced forces (a planet bearing's radial force in a torque-loaded stage,
    0.1 % of its tangential force, is the difference of two mesh forces' components and carries their
    error magnified a thousandfold)."""
    if Y.shape[1] == 0:
        return 0.0, -1
    a, b = _inband(t, Y, t_ref, Y_ref, bandwidth_hz)
    scale = np.abs(b).max(axis=0)
    if not scale.max() > 0:  # every channel of the reference unloaded: nothing to compare (the floor below)
        return (0.0 if np.all(np.isfinite(a)) else float("inf")), 0
    keep = scale >= floor * scale.max()
    err = np.where(keep, np.abs(a - b).max(axis=0) / np.where(keep, scale, 1.0), 0.0)
    if not np.all(np.isfinite(a)):
        return float("inf"), -1
    k = int(np.argmax(err))
    return float(err[k]), k


# an element whose force swing (peak to peak) is below this fraction of the largest element's force (max |F|) is a
# numerical zero: a balanced stage's bearings, a steady element's solver-level ripple (a fraction of the largest
# *swing* would judge noise by noise in a steady window, where nothing swings). 1e-5, not 1e-6: Lin & Parker spinning
# steadily at 60 rpm, the sun-planet mesh force (155.49 N) ripples by 3e-4 N (2e-6 of it), and the linear map's channel
# maps at its frozen pose differ from MuJoCo's at the same state by 4e-4 N: at 1e-6 that read 1.07 of the "swing"
ZERO_SWING = 1e-5


def force_elements(names) -> dict[str, list[int]]:
    """The mesh and bearing force channels among ``names`` grouped by element, {element: [column, ...]}:
    ``mesh/<m>/force_N`` and ``bearing/<b>/Fx_N|Fy_N|Fz_N`` (the other channels are not judged)."""
    out: dict[str, list[int]] = {}
    for i, n in enumerate(names):
        kind, _, rest = n.partition("/")
        element, _, quantity = rest.rpartition("/")
        if (kind == "mesh" and quantity == "force_N") or (kind == "bearing" and quantity in ("Fx_N", "Fy_N", "Fz_N")):
            out.setdefault(f"{kind}/{element}", []).append(i)
    return out


def swing(y: np.ndarray) -> np.ndarray:
    """(channels,) the force swing of each column of ``y`` (n, channels; NaN ignored): its peak-to-peak range,
    max y - min y. The one definition of an element's swing (the error scale of ``element_error``: the response
    probe, the shadow windows, the tests, the benchmarks). Not the range with zero included: that scales a
    steadily loaded element by its load, so a 10 kN error on the 10 kN ripple of a 1 MN bearing would read 1 %,
    while fatigue is driven by the ranges; peak to peak it reads 100 %."""
    y = np.asarray(y, dtype=float)
    if not np.isfinite(y).any():
        return np.zeros(y.shape[1])
    with np.errstate(invalid="ignore"):
        hi, lo = np.nanmax(y, axis=0), np.nanmin(y, axis=0)
    return np.nan_to_num(hi - lo, nan=0.0)


def element_swings(Y: np.ndarray, names) -> dict[str, float]:
    """{element: its largest force swing} over the samples ``Y`` (n, channels): the largest ``swing`` of its force
    components (``force_elements``)."""
    return {e: float(swing(np.asarray(Y[:, cols])).max()) for e, cols in force_elements(names).items()}


def element_error(t: np.ndarray, Y: np.ndarray, t_ref: np.ndarray, Y_ref: np.ndarray, names, bandwidth_hz: float,
                  *, swings: dict[str, float] | None = None, zero: float = ZERO_SWING,
                  zero_level: float | None = None) -> tuple[float, str]:
    """The element-scaled in-band error (GUIDE section 4), the one metric of the response probe, the shadow windows
    and the benchmarks: (error, the worst channel's name, "" when nothing was judged).

    Each mesh and bearing force channel (``force_elements`` of ``names``, the columns of ``Y`` (n, channels) at
    ``t`` and of ``Y_ref`` at ``t_ref``, both uniform) low-passed at ``bandwidth_hz`` (``lowpass``), the reference
    interpolated (cubic) to ``t``, the first and last 2 / bandwidth left out (the filter's ends); max |y - y_ref|
    over the rest divided by its element's largest force swing (``swing``, peak to peak; a bearing: the largest of
    its three components; a mesh: its force), max over elements. No floor relative to the largest element (it hid the carrier bearings'
    side forces) beyond skipping numerical zeros: elements whose swing is below ``zero`` x the largest element's force
    (max |F| of the reference over the span; ``zero_level``: that force taken elsewhere).
    ``swings``: {element: swing} taken elsewhere (a shadow window: over the whole run); default: the reference's
    low-passed swing over the span judged. A non-finite ``Y``: inf."""
    groups = force_elements(names)
    if not groups:
        return 0.0, ""
    cols = [c for cs in groups.values() for c in cs]
    if not np.all(np.isfinite(np.asarray(Y)[:, cols])):
        return float("inf"), names[cols[0]]
    a, b = _inband(t, np.asarray(Y, dtype=float), t_ref, np.asarray(Y_ref, dtype=float), bandwidth_hz)
    if swings is None:
        swings = {e: float(swing(b[:, cs]).max()) for e, cs in groups.items()}
    top = float(np.abs(b[:, cols]).max()) if zero_level is None else zero_level
    dev = np.zeros(len(names))
    dev[cols] = np.abs(a[:, cols] - b[:, cols]).max(axis=0)
    return element_scaled(dev, names, swings, top, zero)


def element_scaled(dev: np.ndarray, names, swings: dict[str, float], top: float,
                   zero: float = ZERO_SWING) -> tuple[float, str]:
    """(max over elements of the largest deviation ``dev`` (channels,) of its force channels divided by its swing,
    the worst channel; "" when nothing was judged): ``element_error``'s scaling of deviations found elsewhere (a shadow
    window's, whose swings are known only once every window is stepped). Elements whose swing is at most ``zero`` x
    ``top`` (the largest force) are numerical zeros, skipped."""
    groups = force_elements(names)
    if not top > 0 or not max((swings.get(e, 0.0) for e in groups), default=0.0) > zero * top:
        return 0.0, ""  # every element unloaded or still: nothing to compare
    worst, where = 0.0, ""
    for e, cs in groups.items():
        sw = swings.get(e, 0.0)
        if not sw > zero * top:
            continue
        d = np.asarray(dev)[cs] / sw
        j = int(np.argmax(d))
        if d[j] > worst or not where:
            worst, where = float(d[j]), names[cs[j]]
    return worst, where


def spin_growth(cdt: CompiledDriveTrain, scheme, h: float, *, qvel0: np.ndarray, duration: float,
                probe_s: float = 0.5, max_steps: int = 30000) -> float:
    """Energy growth of a small perturbation of the rigid spin, extrapolated over ``duration`` (the scheme as a
    spinning run takes it: refresh every step, the bias forces extrapolated where the scheme does). The undamped perturbation
    energy (springs plus the kinetic energy of the deviation from the rigid spin, constant mass matrix) is
    compared between the first and the last fifth of the probe and its rate extrapolated: explicit
    gyroscopic terms pump energy slowly, at any step."""
    from .block import tendon_map

    m = cdt.model
    n = int(min(max_steps, max(2000, probe_s / h)))
    with model_state(m), undamped(m):
        # without gravity: a constant load, which the unloaded start would turn into a sag growing from the
        # perturbation's 1e-7 (a gravity model's every scheme 'grew' here: midpoint inf, RK4 70 % on NREL rolling)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        Jc_s = unit_mass_scaling(m, np.zeros(m.nq))[1]  # columns: unit-mass perturbations of every DOF
        q0 = Jc_s @ (1e-7 * np.random.default_rng(7).standard_normal(m.nv))
        # the scheme's growth on the compiled model (the rolling bearings' tangents: a perturbation of the rigid spin
        # about the unloaded pose, where a law without preload holds nothing)
        Q, V = simulate(cdt, scheme, h, n, q0, qvel0, lambda t: np.zeros((len(t), m.nv)),
                        bias_correction=scheme.bias_corrected, laws=False)
    tm = tendon_map(cdt)
    k = 25
    Qs, Vs = Q[::k], V[::k] - qvel0
    L = tm.apply(Qs, Qs)
    e = spring_energies(L, Qs, m.tendon_stiffness, joint_stiffness(m)) + kinetic_energies(mass_matrix(cdt), Vs)
    if not np.all(np.isfinite(e)) or e[0] <= 0:
        return float("inf")
    w = max(1, len(e) // 5)
    ratio, span = e[-w:].mean() / e[:w].mean(), h * k * (len(e) - w)
    slope = np.log(ratio) / span if ratio > 0 and span > 0 else 0.0
    return float(np.expm1(min(max(slope, 0.0) * duration, 700.0)))


def modal_probe(cdt: CompiledDriveTrain, dt: float, scheme, *, steps: int = 600, damped: bool = False,
                modes=None) -> list[dict]:
    """The time-domain probe of a MuJoCo integrator (``scheme``: a ``schemes.MujocoScheme``), kept beside the
    eigenvalue probe: a short undamped free vibration of every elastic mode at step ``dt``, whose modal coordinates
    give each mode's numerical frequency and amplitude change per step (a two-term linear-prediction fit, exact for a
    sampled undamped or proportionally damped sinusoid; with non-proportional damping the modal coordinates couple and
    the fit breaks down, which is why the step choice uses ``eigen_probe``).

    ``damped``: keep the run's dampers (explicit tendon damping narrows a step's stability region);
    the frequency error is then relative to the undamped frequency. Modes with omega*dt < 2e-3 turn too little in
    the probe to resolve their (tiny) error; for them the integrator's leading error term is reported
    (``scheme.leading_frequency_error``), marked ``measured: false``."""
    m = cdt.model
    res = modes if modes is not None else normal_modes(cdt)
    lin = res.linear
    elastic = [i for i, f in enumerate(res.frequencies_hz) if f > 0]
    Phi = res.shapes[:, elastic]
    amp = 1e-7 / np.maximum(np.abs(Phi).max(axis=0), 1e-300)
    hist = np.empty((steps + 1, len(elastic)))
    proj = Phi.T @ lin.M
    with model_state(m), undamped(m, keep=damped):
        set_method(m, dt, scheme)
        d = mujoco.MjData(m)
        d.qpos[:] = lin.qpos + Phi @ amp
        hist[0] = proj @ (d.qpos - lin.qpos)
        for n in range(steps):
            mujoco.mj_step(m, d)
            hist[n + 1] = proj @ (d.qpos - lin.qpos)
    out = []
    if not np.all(np.isfinite(hist)):
        return [{"frequency_hz": float(res.frequencies_hz[i]), "omega_dt": float(2 * np.pi * res.frequencies_hz[i] * dt),
                 "frequency_error": float("nan"), "amplitude_growth_per_step": float("inf"),
                 "amplitude_loss_per_100_periods": float("-inf"), "measured": True} for i in elastic]
    for j, i in enumerate(elastic):
        w = 2 * np.pi * res.frequencies_hz[i]
        if w * dt < 2e-3:
            # a few hundred steps resolve no error this small: report the integrator's leading term
            err = scheme.leading_frequency_error(w * dt)
            out.append({"frequency_hz": float(res.frequencies_hz[i]), "omega_dt": float(w * dt),
                        "frequency_error": float(err), "amplitude_growth_per_step": 1.0,
                        "amplitude_loss_per_100_periods": 0.0, "measured": False})
            continue
        x = hist[:, j] / amp[j]
        X = np.column_stack([x[1:-1], x[:-2]])
        a1, a2 = np.linalg.lstsq(X, x[2:], rcond=None)[0]
        rho = np.sqrt(max(-a2, 0.0))
        c = np.clip(a1 / (2 * rho), -1.0, 1.0) if rho > 0 else 1.0
        theta = float(np.arccos(c))
        per100 = 100 * 2 * np.pi / theta if theta > 0 else np.inf
        out.append({
            "frequency_hz": float(res.frequencies_hz[i]),
            "omega_dt": float(w * dt),
            "frequency_error": float(theta / (w * dt) - 1.0),
            "amplitude_growth_per_step": float(rho),
            "amplitude_loss_per_100_periods": float(1.0 - rho**per100) if np.isfinite(per100) else 0.0,
            "measured": True,
        })
    return out
