"""The linear scheme with its carrier angles followed: the tendon coefficients that turn with a carrier (or a
flexible body's spin) taken at the angle each step reaches, not frozen at the start pose.

The drive train's fixed tendons are exact linear maps of the positions whose carrier-dependent entries are
c0 + cc cos(phi) + cs sin(phi) (``mjcf.compiled.RotatingCoefficients``): with q = q0 + v0 t + e, a rigid spin
strains nothing at any angle (J(phi) v0 = 0), so the force of the turning tendons is exactly

    F_turn(phi, e, e') = -J(phi)^T [k (J(phi) (q0 + e) - L0) + b J(phi) e'],

affine in (e, e') at a given angle. The equations of the start pose (``linear_map.LinearEquations``, in its
block coordinates w: x = Re(P w), the part of the start pose diagonal) hold F_turn(phi0, .) linearised; the
difference g = F_turn(phi, .) - F_turn(phi0, .) is a generalised force on the few DOFs the turning tendons touch
(42 of 247 in the NREL 5 MW gearbox), added to the loads. The equations are stepped by the trapezoidal rule, g
implicit: w_{k+1} = R w_k + T (f_k + g_k + f_{k+1} + g_{k+1}), R = (1 + s h/2) / (1 - s h/2) per root and
T = h/2 (1 - s h/2)^-1 B, the rigid block by its exact map; g_{k+1} depends on w_{k+1} = w* + T g_{k+1} through
the DOFs' displacements and velocities, so each step solves (I + H P) g = g*, H the stiffness and damping
differences at the step's angle, P = Re(O T) those DOFs' response to their own force over one step. The rule is
the same in any coordinates, so this is the trapezoidal rule of the equations of the angle reached: A-stable at
any step (no mode grows at a frozen angle: tests/test_angle_follow.py), its in-band error the rule's,
(omega h)^2 / 12 in frequency and none in amplitude (``trapezoid_errors``; the step choice bounds them). The
exact map of the start pose with g as a load is not stable: the stiffness difference is 6 to 170 times that of
the softest modes it touches in the NREL 5 MW gearbox, and it grew 1.14 to 1.56 per step at 1 to 4 ms. The angle
of each step is the one the state before it predicts (phi + phi' h: the carriers' angular acceleration times
h^2 is far below a micro-radian).

The steps run compiled (numba, ``_steps``): the recursion is sequential and its matrices small, so interpreted
numpy spends its time calling (about 45 calls, 140 us a step on the NREL 5 MW model; compiled 52 us, bound by the
two products with the modes).

The inertial terms turn too (docs/turning_linearisation.md): MuJoCo's mass matrix couples a carrier's ground-frame
translation to the carrier-frame motion of the bodies it carries by m R(phi), and the Coriolis / gyroscopic terms G,
the centripetal K_b and the bias force c (the centrifugal forces of the spin) are one identity with it: they cancel
only as a set, so they are taken together or not at all (``TurningInertia``: first harmonics of each turning angle
from MuJoCo, fitted once). Their difference from the start pose, g_inertia = -dM e'' - dG e' - dK_b e - dc, joins g;
it needs the accelerations e'' of the DOFs, whose response to g over a step (Re(MA Gb) + M0^-1) joins P, so the
solve (I + H P) g = g* holds (I + dM M0^-1) = M(phi) M0^-1 (well conditioned) and the step is the trapezoidal rule
of the equations M(phi) e'' + C(phi) e' + K(phi) e = F(phi) of the angle reached. The accelerations the outputs
give (``LinearEquations.states`` with g in the loads) are then M(phi)^-1 of the force with the turned bias.
Measured: the map's acceleration is MuJoCo's at turned states to 2e-9 (without the inertia 0.66 at 90 degrees,
Lin & Parker with a side load), and over one revolution of that case its element-scaled in-band error against
MuJoCo's RK4 falls as the rule's h^2 (5.9e-3, 1.5e-3, 3.7e-4 at 1e-5, 5e-6, 2.5e-6 s), where without the inertia
it stays at 4.5e-3 (tests/test_angle_follow.py). The solve is refined until its correction is below ``REFINED`` of
g: one refinement left 1e-6 of the 1e4 N mesh forces, a tenth of the carrier bearing's swing under that side load.

The velocity terms are MuJoCo's at the start speed v0 (G, K_b and the bias of the reference spin); where the spins'
speeds move (a grid fault: the NREL 5 MW high-speed shaft by 10 %), the bias's quadratic part with a spin in it is
added to each step's loads, explicitly (``SpinSpeedTerms``; docs/turning_linearisation.md section 6): at 2 % the
start pose's 91 / 94 Hz whirl modes move 3.5e-4 without it.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from ..mjcf.builder import CompiledDriveTrain
from .bearing_forces import law_force, law_tangent, no_laws
from .excitation import _harmonic_sum, _wave_cover  # the mesh laws, compiled, in one place


def trapezoid_errors(s: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of the trapezoidal rule at step h on the oscillating
    continuous roots s (complex, Im > 0): its root (1 + s h / 2) / (1 - s h / 2) against exp(s h)."""
    return root_errors((1 + 0.5 * s * h) / (1 - 0.5 * s * h), s, h)


def root_errors(mu: np.ndarray, s: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequency error, amplitude change per 100 periods) of a rule's root ``mu`` at step h of the continuous roots s
    (complex, Im > 0) against exp(s h)."""
    # over 100 periods, or the mode's decay time 1 / (zeta omega) when shorter (as ``probes.eigen_probe``)
    steps = np.minimum(200 * np.pi / s.imag, 1.0 / np.maximum(-s.real, 1e-300)) / h
    return np.angle(mu) / (s.imag * h) - 1, np.expm1(steps * (np.log(np.abs(mu)) - s.real * h))


# refinements of each step's solve at most (each divides its error by about H P's change since the last factorisation,
# ~1e-3 at 0.01 rad: one left 1e-6 of g, which on Lin & Parker's 1e4 N mesh forces is 0.01 N, a tenth of the carrier
# bearing's swing under a side load)
REFINEMENTS = 6
REFINED = 1e-12  # ... until the correction is below this fraction of g (compiled in: numba reads globals once)
REFACTOR_RAD = 0.01  # the step's solve refactorised once the turning angles move this far (``FollowingMap.run``)
TINY = 1e-200  # a decayed mode's coordinate below this is zeroed (every 256 steps) before it turns subnormal


class Turning:
    """The turning tendons: their coefficients at given angles (exact: c0 + cc cos + cs sin per entry), over the
    DOFs ``dofs`` they touch."""

    def __init__(self, cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray, extra=(), local=()):
        """``extra``: more DOFs to carry in ``dofs`` (the turning inertial terms', ``TurningInertia``); ``local``: more
        tendons to carry (the excited meshes and dead bands, ``local_forces.LocalForces``: their force is not the
        bulk's linear spring), turning or not. The tendons' stiffness, damping and free length are the model's as
        compiled (no dead band: the bulk's)."""
        m = cdt.model
        rot = cdt.rotating_coefficients()
        of_wrap = np.searchsorted(m.tendon_adr, np.arange(m.nwrap), side="right") - 1
        rot_wraps = rot.wrap_index if rot is not None else np.zeros(0, np.int64)
        tendons = np.union1d(of_wrap[rot_wraps], np.asarray(local, np.int64)).astype(np.int64)
        self.tendons = tendons
        wraps = np.concatenate([np.arange(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]) for t in tendons]
                               + [np.zeros(0, np.int64)]).astype(np.int64)
        dof = m.jnt_dofadr[m.wrap_objid[wraps]]
        self.dofs = np.union1d(dof, np.asarray(extra, np.int64)).astype(np.int64)
        nt, nr = len(tendons), len(self.dofs)
        self.rows, self.cols = np.searchsorted(tendons, of_wrap[wraps]), np.searchsorted(self.dofs, dof)
        self.shape = (nt, nr)
        self.angles = np.unique(rot.qpos_index) if rot is not None else np.zeros(0, np.int64)
        self.c0 = m.wrap_prm[wraps].astype(float)  # the fixed entries as they are; the turning ones below
        self.cc, self.cs = np.zeros(len(wraps)), np.zeros(len(wraps))
        self.which = np.zeros(len(wraps), np.int64)
        where = {int(w): i for i, w in enumerate(wraps)}
        for j, w in enumerate(rot_wraps):
            i = where[int(w)]
            self.c0[i], self.cc[i], self.cs[i] = rot.c0[j], rot.cc[j], rot.cs[j]
            self.which[i] = int(np.searchsorted(self.angles, rot.qpos_index[j]))
        self.k, self.b = m.tendon_stiffness[tendons].copy(), m.tendon_damping[tendons].copy()
        self.L0 = m.tendon_lengthspring[tendons, 0].copy()
        self.q0R, self.q0a, self.v0a = q0[self.dofs], q0[self.angles], v0[self.angles]
        J0 = self.J(self.q0a)
        self.Kv0, self.Cv0 = J0.T @ (self.k[:, None] * J0), J0.T @ (self.b[:, None] * J0)
        self.J0v = np.array([self.c0[e] + self.cc[e] * np.cos(self.q0a[self.which[e]]) + self.cs[e] *  # J0's entries
                             np.sin(self.q0a[self.which[e]]) if self.cc[e] or self.cs[e] else self.c0[e]
                             for e in range(len(wraps))], float)
        self.f0 = J0.T @ (self.k * (J0 @ self.q0R - self.L0))

    def J(self, phi: np.ndarray) -> np.ndarray:
        """(tendons, dofs) the coefficients at the angles ``phi`` (one per ``angles``)."""
        J = np.zeros(self.shape)
        _coefficients(J, np.asarray(phi, float), self.rows, self.cols, self.c0, self.cc, self.cs, self.which)
        return J

    def force(self, J: np.ndarray, e: np.ndarray, de: np.ndarray) -> np.ndarray:
        """g (dofs,): the turning tendons' force at coefficients J minus the start pose's linearised one, at the
        displacements e, e' (dofs,) from the start's rigid spin."""
        now = J.T @ (self.k * (J @ (self.q0R + e) - self.L0) + self.b * (J @ de))
        return self.f0 + self.Kv0 @ e + self.Cv0 @ de - now

INERTIA_ROUNDOFF = 1e-6  # a harmonic entry below this fraction of the term's largest change is round-off (K_b)
INERTIA_SAMPLES = 3  # angles per turning angle: a first harmonic, exact (M, G, K_b and the bias are first harmonics)


class TurningInertia:
    """The inertial terms that turn with the carriers, at the angles a step reaches: the mass matrix M, the Coriolis
    and gyroscopic G = d bias / dv, the centripetal K_b = d bias / dq and the bias force c(q, v0) itself, each its
    start value plus first harmonics of every turning angle (``INERTIA_SAMPLES`` MuJoCo evaluations per angle,
    ``analysis.turning.turning_terms``, the others at the start; docs/turning_linearisation.md: the four are one
    identity and must turn together). What the start pose's equations lack is the generalised force

        g_inertia = -dM(phi) e'' - dG(phi) e' - dK(phi) e - dc(phi),

    on the DOFs ``dofs`` these terms touch, d the difference from the start. The angle's own columns of K_b are
    left to c taken at the angle reached (dK there is minus the start's column), as the turning springs leave
    K_phi to their coefficients. ``residual``: the fit against MuJoCo with every angle turned off the sampling grid
    (relative to the term's largest entry)."""

    FIELDS = ("K_b", "G", "M")  # the blocks of H, acting on (e, e', e'')

    def __init__(self, cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray):
        from ..analysis.turning import turning_terms

        self.angles = np.asarray(cdt.turning_angles(), np.int64)
        self.p0 = np.asarray(q0, float)[self.angles].copy()
        na, nv = len(self.angles), cdt.nv

        def terms(delta):
            q = np.array(q0, float)
            q[self.angles] += delta
            T = turning_terms(cdt, q, v0)
            return {"K_b": T.K_b, "G": T.G, "M": T.M, "c": T.bias}

        base = terms(np.zeros(na))
        d = 2 * np.pi * np.arange(INERTIA_SAMPLES) / INERTIA_SAMPLES
        cos, sin = {}, {}
        for k in base:
            cos[k], sin[k] = np.zeros((na,) + base[k].shape), np.zeros((na,) + base[k].shape)
        for i in range(na):
            samples = [base] + [terms(np.where(np.arange(na) == i, dj, 0.0)) for dj in d[1:]]
            for k in base:
                X = np.array([s_[k] for s_ in samples])
                cos[k][i] = 2 / INERTIA_SAMPLES * np.tensordot(np.cos(d), X, axes=1)
                sin[k][i] = 2 / INERTIA_SAMPLES * np.tensordot(np.sin(d), X, axes=1)
        for k in base:  # round-off (K_b is a central difference) zeroed, so that it spreads to no DOF
            top = max(np.abs(cos[k]).max(initial=0.0), np.abs(sin[k]).max(initial=0.0))
            for X in (cos[k], sin[k]):
                X[np.abs(X) < INERTIA_ROUNDOFF * top] = 0.0
        Kb0 = base["K_b"][:, self.angles].copy()  # the start's angle columns, which c at the angle reached replaces
        Kb0[np.abs(Kb0) < INERTIA_ROUNDOFF * max(np.abs(Kb0).max(initial=0.0), 1e-300)] = 0.0
        cos["K_b"][:, :, self.angles], sin["K_b"][:, :, self.angles] = 0.0, 0.0
        touched = np.zeros(nv, bool)
        for k in self.FIELDS:
            nz = (cos[k] != 0) | (sin[k] != 0)
            touched |= nz.any(axis=(0, 1)) | nz.any(axis=(0, 2))
        touched |= ((cos["c"] != 0) | (sin["c"] != 0)).any(axis=0) | (Kb0 != 0).any(axis=1)
        touched[self.angles] |= touched.any()
        self.dofs = np.flatnonzero(touched)
        self._cos, self._sin, self._Kb0 = cos, sin, Kb0
        self.residual = {}
        if len(self.dofs):
            off = 0.3 + 0.4 * np.arange(na)
            T, H, c = terms(off), *self.at(off, self.dofs)
            D = np.ix_(self.dofs, self.dofs)
            for j, k in enumerate(self.FIELDS):
                X = T[k] - base[k]
                if k == "K_b":
                    X[:, self.angles] = -base["K_b"][:, self.angles]
                top = max(np.abs(T[k]).max(), 1e-300)
                n = len(self.dofs)
                self.residual[k] = float(np.abs(X[D] - H[:, j * n:(j + 1) * n]).max() / top)
            self.residual["c"] = float(np.abs(T["c"][self.dofs] - base["c"][self.dofs] - c).max()
                                       / max(np.abs(T["c"]).max(), 1e-300))

    def arrays(self, dofs: np.ndarray) -> "_Inertia":
        """The fit on the DOFs ``dofs`` (a superset of ``self.dofs``) for the compiled steps, on its nonzero rows
        (of g) and columns (of y = (e, e', e''), 3 len(dofs)) only: H(delta) = H0 + sum_a Hc[a] (cos delta_a - 1) +
        Hs[a] sin delta_a, and the bias difference the same with cc, cs."""
        n, na = len(dofs), len(self.angles)
        D = np.ix_(dofs, dofs)
        Hc, Hs = np.zeros((na, n, 3 * n)), np.zeros((na, n, 3 * n))
        H0 = np.zeros((n, 3 * n))
        H0[:, np.searchsorted(dofs, self.angles)] = -self._Kb0[dofs]
        for j, k in enumerate(self.FIELDS):
            for i in range(na):
                Hc[i][:, j * n:(j + 1) * n] = self._cos[k][i][D]
                Hs[i][:, j * n:(j + 1) * n] = self._sin[k][i][D]
        cc, cs = self._cos["c"][:, dofs], self._sin["c"][:, dofs]
        nz = (H0 != 0) | (Hc != 0).any(axis=0) | (Hs != 0).any(axis=0)
        rows = np.flatnonzero(nz.any(axis=1) | (cc != 0).any(axis=0) | (cs != 0).any(axis=0))
        cols = np.flatnonzero(nz.any(axis=0))
        c = np.ascontiguousarray
        return _Inertia(c(H0[np.ix_(rows, cols)]), c(Hc[:, rows][:, :, cols]), c(Hs[:, rows][:, :, cols]),
                        c(cc[:, rows]), c(cs[:, rows]), self.p0.copy(), rows.astype(np.int64), cols.astype(np.int64))

    def at(self, delta: np.ndarray, dofs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(H, dc) (n, 3 n), (n,) on ``dofs`` at the angles turned by ``delta`` from the start (``arrays``)."""
        a = self.arrays(dofs)
        H, dc = np.empty_like(a.H0), np.empty(len(a.rows))
        _inertia_at(H, dc, np.asarray(delta, float), a)
        Hf, dcf = np.zeros((len(dofs), 3 * len(dofs))), np.zeros(len(dofs))
        Hf[np.ix_(a.rows, a.cols)], dcf[a.rows] = H, dc
        return Hf, dcf


SPIN_ROUNDOFF = 1e-12  # an entry of dG / dv_s below this fraction of the largest is round-off
# ... of dM[:, s] / dq (central differences at analysis.turning.MASS_STEP: round-off ~1e-10 of the largest)
MASS_ROUNDOFF = 1e-9


class SpinSpeedTerms:
    """The velocity terms' change with the spins' speeds: the start-pose equations hold the bias linearised about the
    start speed v0, c(v0) + G(v0) e', while MuJoCo's bias is quadratic in v; with the spin speeds moved by a (the
    spins' part of e') it differs from that by e'^T Gamma e' (Gamma = G_s / 2 per DOF s, G_s = dG / dv_s,
    ``analysis.turning.bias_velocity_hessian``), whose part with a spin in it is

        c_spin = sum_s a_s G_s (e' - a / 2)     (s over the spin DOFs),

    the gyroscopic and Coriolis terms of the speed change (the high-speed shaft's whirl, the planets' Coriolis) and
    its centrifugal loads. After the NREL 5 MW grid fault the high-speed spins move by up to 10 % of their speed: at
    2 % the 91 and 94 Hz whirl modes of the start pose's equations move by 3.5e-4 (``LinearEquations`` at 1.02 v0),
    a phase error of 2 pi f delta per second in those lightly damped in-band modes. The followed map adds -c_spin
    to the loads, explicitly (extrapolated to the step's end: the coefficients a_s are the slow spin speeds, the
    term's rate |a| G_s / M far below 1 / h), the G_s at the angles reached (first harmonics of each turning angle,
    ``INERTIA_SAMPLES`` poses per angle, as ``TurningInertia``: a planet's Coriolis coupling to its carrier's
    ground-frame translation turns).

    With ``accelerations`` (the default) also the same change's acceleration terms: the spins' accelerations
    through the mass matrix's dependence on the displacements, (M(q) - M(phi)) a ~ sum_s a_s T_s e (T_s = dM[:, s] /
    dq, ``analysis.turning.mass_pose_derivative``, every DOF but the turning angles, whose M(phi) the turning inertia
    holds), the Euler force of an accelerating spin on the displaced masses, zero before a load change. The followed
    map adds -sum_s a_s T_s e with the same explicit step, a_s the spin DOFs' acceleration by the backward difference
    of their speed over the last step (``_spin_at``; zero on a run's first step). On the NREL 5 MW 1.5 kHz grid fault
    (``benchmarks.equation_residual``) this term, put into a replay, takes the error over 0.1 s windows after the
    fault from 2.8e-4 ... 1.3e-3 to 1.1e-5 ... 2.5e-5; the rest of the residual (stiffness, the speed terms' rest,
    loads) changes nothing.

    Entry k: ``value[k]`` (at the start pose; ``cc``, ``cs`` its harmonics) times x[s[k]] x[c[k]] (1 - ``half[k]``)
    into row ``rows[r[k]]`` (``_spin_force``), x = (the velocity deviations on ``dofs``, the displacements on
    ``edofs``, the accelerations of ``aspins``): a velocity entry is G_s[row, c] with s, c in ``dofs`` (``half`` 1/2
    where the column is a spin: the a / 2), an acceleration entry T_s[row, c] (s in ``aspins``, c in ``edofs``)."""

    def __init__(self, cdt: CompiledDriveTrain, q0: np.ndarray, v0: np.ndarray, accelerations: bool = True):
        from ..analysis.turning import bias_velocity_hessian, mass_pose_derivative

        labels = cdt.dof_labels
        spins = np.array([i for i, lb in enumerate(labels) if lb.endswith(":spin")], np.int64)
        self.angles = np.asarray(cdt.turning_angles(), np.int64)
        self.p0 = np.asarray(q0, float)[self.angles].copy()
        na = len(self.angles)

        def turned(fn):
            def at(delta):
                q = np.array(q0, float)
                q[self.angles] += delta
                return fn(q)
            return at

        vel = _harmonics(turned(lambda q: bias_velocity_hessian(cdt, q, v0, spins)), na, len(spins), cdt.nv)
        acc = _harmonics(turned(lambda q: mass_pose_derivative(cdt, q, spins, skip=self.angles)), na,
                         len(spins) if accelerations else 0, cdt.nv, MASS_ROUNDOFF)
        (sv, rv, cv), (sa, ra, ca) = vel[3], acc[3]
        self.aspins = np.unique(spins[sa]).astype(np.int64)
        self.edofs = np.unique(ca).astype(np.int64)
        self.dofs = np.union1d(np.union1d(spins[sv], cv), self.aspins).astype(np.int64)
        self.rows = np.union1d(rv, ra).astype(np.int64)
        self.spins = spins
        nd, ne = len(self.dofs), len(self.edofs)
        self.value = np.concatenate([vel[0], acc[0]])
        self.cc, self.cs = np.hstack([vel[1], acc[1]]), np.hstack([vel[2], acc[2]])
        self.s = np.concatenate([np.searchsorted(self.dofs, spins[sv]),
                                 nd + ne + np.searchsorted(self.aspins, spins[sa])]).astype(np.int64)
        self.r = np.searchsorted(self.rows, np.concatenate([rv, ra])).astype(np.int64)
        self.c = np.concatenate([np.searchsorted(self.dofs, cv), nd + np.searchsorted(self.edofs, ca)]).astype(np.int64)
        self.half = np.concatenate([np.where(np.isin(cv, spins), 0.5, 0.0), np.zeros(len(ca))])
        self.ai = np.searchsorted(self.dofs, self.aspins).astype(np.int64)  # the accelerated spins among ``dofs``

    def __len__(self) -> int:
        return len(self.value)

    def force(self, dv: np.ndarray, delta=None, e=None, a=None) -> np.ndarray:
        """(rows,) -c_spin at the velocity deviation dv (nv,) (the loads' sign), the turning angles turned by
        ``delta`` from the start (None: at the start), with the acceleration terms of the displacements e and the
        accelerations a (nv,) (None: left out)."""
        f, vals = np.zeros(len(self.rows)), np.empty(len(self.value))
        delta = np.zeros(len(self.angles)) if delta is None else np.asarray(delta, float)
        _spin_values(vals, self.value, self.cc, self.cs, delta)
        x = np.concatenate([np.asarray(dv, float)[self.dofs],
                            np.zeros(len(self.edofs)) if e is None else np.asarray(e, float)[self.edofs],
                            np.zeros(len(self.aspins)) if a is None else np.asarray(a, float)[self.aspins]])
        _spin_force(f, x, self.s, self.r, self.c, vals, self.half)
        return f


def _harmonics(at, na: int, ns: int, nv: int, roundoff: float = SPIN_ROUNDOFF):
    """(value, cc, cs, (s, r, c)) of the (ns, nv, nv) tensor ``at(delta)`` (the turning angles turned by delta) by first
    harmonics of each turning angle (``INERTIA_SAMPLES`` poses per angle), entries below ``roundoff`` of the
    largest dropped: the nonzero entries (s, r, c), their values at the start and their harmonics (na, entries)."""
    base = at(np.zeros(na)) if ns else np.zeros((0, nv, nv))
    d = 2 * np.pi * np.arange(INERTIA_SAMPLES) / INERTIA_SAMPLES
    turned = [[at(np.where(np.arange(na) == i, dj, 0.0)) for dj in d[1:]] for i in range(na if ns else 0)]
    # the harmonics on the entries nonzero in some pose only (hundreds of the 42 x 247 x 247 on NREL 5 MW: the dense
    # tensors' passes were half of the fit's CPU)
    nz = base != 0
    for X in (X for row in turned for X in row):
        nz |= X != 0
    s, r, c = np.nonzero(nz)
    b = base[s, r, c].astype(float)
    cos, sin = np.zeros((na, len(s))), np.zeros((na, len(s)))
    for i, row in enumerate(turned):  # first harmonics of each turning angle (a carrier's Coriolis terms)
        X = np.array([b] + [Y[s, r, c] for Y in row])
        cos[i] = 2 / INERTIA_SAMPLES * np.tensordot(np.cos(d), X, axes=1)
        sin[i] = 2 / INERTIA_SAMPLES * np.tensordot(np.sin(d), X, axes=1)
    top = max(np.abs(b).max(initial=0.0), np.abs(cos).max(initial=0.0), np.abs(sin).max(initial=0.0))
    for X in (b, cos, sin):
        X[np.abs(X) < roundoff * top] = 0.0
    keep = (b != 0) | (cos != 0).any(axis=0) | (sin != 0).any(axis=0)
    return (b[keep], np.ascontiguousarray(cos[:, keep]), np.ascontiguousarray(sin[:, keep]),
            (s[keep], r[keep], c[keep]))


@numba.njit(cache=True)
def _spin_values(vals, value, cc, cs, delta):
    """The entries of the G_s at the angles turned by delta: value + sum_a cc[a] (cos delta_a - 1) + cs[a] sin."""
    vals[:] = value
    for a in range(len(delta)):
        c, s = np.cos(delta[a]) - 1.0, np.sin(delta[a])
        for k in range(len(value)):
            vals[k] += c * cc[a, k] + s * cs[a, k]


@numba.njit(cache=True)
def _spin_force(f, x, s, r, c, value, half):
    """f[r] -= x[s] value (x[c] - half x[c]) over the entries (``SpinSpeedTerms``)."""
    f[:] = 0.0
    for k in range(len(value)):
        f[r[k]] -= x[s[k]] * value[k] * x[c[k]] * (1.0 - half[k])


class _Spin(NamedTuple):
    """``SpinSpeedTerms`` for ``_steps``: the entries, the velocity deviations of its DOFs and the displacements of its
    ``edofs`` from the state (Re(O w): Or, Oi) and its force's drive of the state over a step (the loads' Gb on its
    rows, real and imaginary, and Ga - Gb on the leading block coordinates where it is nonzero: the rigid block; the
    trapezoidal rule's Ga = Gb); the accelerated spins among the DOFs (ai) and the backward difference's memory
    (``_spin_at``: hist = (time of the last speeds, whether there are any, the map's step), vlast, alast), carried
    from one run of the map to the next."""

    s: np.ndarray
    r: np.ndarray
    c: np.ndarray
    value: np.ndarray
    cc: np.ndarray
    cs: np.ndarray
    p0: np.ndarray
    half: np.ndarray
    Or: np.ndarray
    Oi: np.ndarray
    DaR: np.ndarray
    DaI: np.ndarray
    GbR: np.ndarray
    GbI: np.ndarray
    ai: np.ndarray
    hist: np.ndarray
    vlast: np.ndarray
    alast: np.ndarray


def no_spin(nw: int, na: int) -> _Spin:
    """The empty ``_Spin`` (the speed terms left out) of nw block coordinates and na turning angles."""
    z, zi, m = np.zeros(0), np.zeros(0, np.int64), np.zeros((0, nw))
    e = np.zeros((0, 0))
    return _Spin(zi, zi, zi, z, np.zeros((na, 0)), np.zeros((na, 0)), np.zeros(na), z, m, m, e, e, np.zeros((nw, 0)),
                 np.zeros((nw, 0)), zi, np.zeros(3), z, z)


def spin_terms_of(lm, angles: np.ndarray):
    """``lm.spin_terms`` (``SpinSpeedTerms``: the velocity terms' change with the spin speeds) when it has entries,
    checked to turn with the turning tendons' ``angles``; None when left out. Both followed maps take them so."""
    sp = getattr(lm, "spin_terms", None)
    if sp is None or not len(sp):
        return None
    if not np.array_equal(sp.angles, angles):
        raise ValueError("the spin speed terms turn with other angles than the turning tendons")
    return sp


def spin_entries(sp, lm, Da: np.ndarray, Gb: np.ndarray, h: float) -> _Spin:
    """The kernels' ``_Spin`` of the terms ``sp`` (``spin_terms_of``) of the equations ``lm``: their entries, the
    velocity deviations of their DOFs and the displacements of their ``edofs`` (Re(MV w), Re(MQ w)), with a map's drive
    of their force (the trapezoidal map's Da, Gb, complex; the Gauss map's own ``_SpinDrive`` instead: empty), h the
    map's step (the accelerations' backward difference)."""
    c = np.ascontiguousarray
    O = np.vstack([lm.MV[sp.dofs], lm.MQ[sp.edofs]])
    na = len(sp.ai)
    return _Spin(sp.s, sp.r, sp.c, sp.value, c(sp.cc), c(sp.cs), sp.p0, sp.half, c(O.real), c(-O.imag),
                 c(Da.real), c(Da.imag), c(Gb.real), c(Gb.imag), sp.ai, np.array([0.0, 0.0, h]), np.zeros(na),
                 np.zeros(na))


def spin_load(sp, spin, w: np.ndarray, phi: np.ndarray, nv: int, a: np.ndarray | None = None) -> np.ndarray:
    """(nv,) the spin speed terms' force -c_spin of ``sp`` (``SpinSpeedTerms``; None: zeros) at the block state w
    whose turning angles are phi, ``spin`` its ``_Spin`` (the velocity deviations Re(MV w) of its DOFs and the
    displacements of its ``edofs``: Or, Oi), with the acceleration terms of the accelerations a (nv,) (None: left out,
    a state without a step before it); one formula for the trapezoidal and the Gauss followed maps' states they did not
    step to."""
    out = np.zeros(nv)
    if sp is None:
        return out
    x = spin.Or @ w.real + spin.Oi @ w.imag
    dv, e, nd = np.zeros(nv), np.zeros(nv), len(sp.dofs)
    dv[sp.dofs], e[sp.edofs] = x[:nd], x[nd:]
    out[sp.rows] = sp.force(dv, phi - sp.p0, e, a)
    return out


class FollowingMap:
    """The trapezoidal rule, step h, of the equations of ``lm`` (``LinearEquations``) with the turning tendons and the
    turning inertial terms (``lm.turning_inertia``, ``TurningInertia``; None: left out) at the angle each step
    reaches, in the block coordinates w of ``lm`` (module docstring).
    ``exact_below``: the roots with |s| h below it stepped by the exact map of the start pose instead (0, the
    default: none; the exact map with g as a load is not stable, tests/test_angle_follow.py shows it)."""

    def __init__(self, lm, h: float, exact, exact_below: float = 0.0):
        """``lm`` the equations (``LinearEquations.following``: its ``turning_parts``), ``exact`` their exact map
        of step h (``LinearMap``: the rigid block, and the roots below ``exact_below``)."""
        self.lm, self.h = lm, h
        self.tt = tt = lm.turning_parts
        r, ex = lm.r, exact
        exact = np.abs(lm.s) * h < exact_below
        self.R = np.where(exact, ex.mu, (1 + 0.5 * h * lm.s) / (1 - 0.5 * h * lm.s))
        T = (0.5 * h / (1 - 0.5 * h * lm.s))[:, None] * lm.B_w[r:]
        Ga, Gb = ex.Ga.copy(), ex.Gb.copy()
        Ga[r:] = np.where(exact[:, None], ex.Ga[r:], T)
        Gb[r:] = np.where(exact[:, None], ex.Gb[r:], T)
        self.R1 = ex.E1
        self.Ga, self.Gb, self.GaR, self.GbR = Ga, Gb, Ga[:, tt.dofs], Gb[:, tt.dofs]
        self.const = (Ga + Gb) @ lm.F0  # the start's force, at both ends of every step
        R_ = tt.dofs
        O = np.vstack([lm.MQ[R_], lm.MV[R_], lm.MQ[tt.angles], lm.MV[tt.angles]])
        self.O = np.hstack([O.real, -O.imag])  # Re(O w) = [Re O, -Im O] [Re w; Im w]
        nr, na = len(R_), len(tt.angles)
        self.nr, self.na = nr, na
        Gb2 = np.vstack([self.GbR.real, self.GbR.imag])
        self.Pfull = self.O @ Gb2  # Re(O Gb_R): the outputs' response to g
        self.Pq, self.Pv = self.Pfull[:nr], self.Pfull[nr:2 * nr]
        self.HP0 = tt.Kv0 @ self.Pq + tt.Cv0 @ self.Pv
        # the accelerations on the DOFs: e'' = Re(MA w) + Minv (F0 + F + g), their response to g over the step
        self.MinvR = lm.Minv[R_]
        self.OA = np.hstack([lm.MA[R_].real, -lm.MA[R_].imag])
        self.Pa = self.OA @ Gb2 + self.MinvR[:, R_]
        ti = getattr(lm, "turning_inertia", None)
        self.inertia = ti.arrays(R_) if ti is not None and len(ti.dofs) else None
        lf = getattr(lm, "local_forces", None)  # the excited meshes and dead bands (``local_forces.LocalForces``)
        self.local = lf.arrays(tt) if lf is not None else no_local(nr)
        # the velocity terms' change with the spin speeds (``SpinSpeedTerms``)
        self.spin_terms = sp = spin_terms_of(lm, tt.angles)
        if sp is None:
            self.spin = no_spin(len(lm.B_w), len(tt.angles))
        else:
            Ga_s, Gb_s = Ga[:, sp.rows], Gb[:, sp.rows]
            Da = Ga_s - Gb_s
            nz = np.flatnonzero(np.any(Da != 0, axis=1))
            nd = int(nz[-1]) + 1 if len(nz) else 0  # the rigid block (the exact roots too, ``exact_below``)
            self.spin = spin_entries(sp, lm, Da[:nd], Gb_s, h)
        bl = getattr(lm, "bearing_laws", None)  # the rolling bearings' laws (``bearing_forces.BearingForces``)
        self.laws = bl.arrays(tt) if bl is not None else no_laws()

    def _outputs(self, w: np.ndarray) -> np.ndarray:
        """Re(O w): e and e' on the DOFs, the angles and their rates (as displacements from the start spin)."""
        return self.O @ np.concatenate([w.real, w.imag])

    def _accelerations(self, F: np.ndarray) -> np.ndarray:
        """(k, dofs) the part of e'' on the DOFs that the loads F (k, nv) and the start's force give."""
        cols = np.flatnonzero(np.any(F != 0, axis=0))
        return F[:, cols] @ self.MinvR[:, cols].T + self.MinvR @ self.lm.F0

    def spin_force(self, w: np.ndarray, t: float) -> np.ndarray:
        """(nv,) the spin speed terms' force -c_spin (``SpinSpeedTerms``) at the state w at time t (zeros when left
        out): what ``run`` adds to the loads each step, for the accelerations of a state it did not step to."""
        phi = self.tt.q0a + self.tt.v0a * t + self._outputs(w)[2 * self.nr:2 * self.nr + self.na]
        return spin_load(self.spin_terms, self.spin, w, phi, self.lm.cdt.nv)

    def first(self, w: np.ndarray, t: float, f: np.ndarray | None = None) -> np.ndarray:
        """g (dofs,) of the state w at time t at its own angle, under the loads f (nv,) (the turning inertia's
        acceleration term takes them)."""
        x, tt, nr, na = self._outputs(w), self.tt, self.nr, self.na
        phi = tt.q0a + tt.v0a * t + x[2 * nr:2 * nr + na]
        g = tt.force(tt.J(phi), x[:nr], x[nr:2 * nr])
        if len(self.laws.d0):
            b = np.empty(nr)
            law_force(self.laws, np.ascontiguousarray(x[:nr]), b)
            g += b
        if self.inertia is None:
            return g
        f = np.zeros(self.lm.cdt.nv) if f is None else np.asarray(f, float)
        ti = self.inertia
        H, dc = np.empty_like(ti.H0), np.empty(len(ti.rows))
        _inertia_at(H, dc, phi - ti.p0, ti)
        a = self.OA @ np.concatenate([w.real, w.imag]) + self._accelerations(f[None])[0]
        y = np.concatenate([x[:nr], x[nr:2 * nr], a])[ti.cols]
        g[ti.rows] -= H @ y + dc
        A = np.eye(nr)  # g's own effect through the accelerations: (I + H Minv) g = g*
        acc = ti.cols >= 2 * nr
        A[ti.rows] += H[:, acc] @ self.MinvR[ti.cols[acc] - 2 * nr][:, tt.dofs]
        return np.linalg.solve(A, g)

    def run(self, w0: np.ndarray, F: np.ndarray, keep: np.ndarray, t: np.ndarray):
        """(W, G) at the step indices ``keep`` (ascending, 0 = the start w0) of len(F) - 1 steps under the
        generalised forces F (steps + 1, nv) at the step times t; G (len(keep), nv) the force g there (to be added
        to the loads for the outputs). Each step solves (I + H P) g = g* with the inverse of the angle last
        factorised (refreshed once the angles move ``REFACTOR_RAD``), refined with the step's own H until the
        correction is below ``REFINED`` of g (each refinement divides the error by about H P's change since the
        factorisation, ~1e-3 at 0.01 rad; at most ``REFINEMENTS``) (``_steps``)."""
        tt, lm = self.tt, self.lm
        cols = np.flatnonzero(np.any(F != 0, axis=0))
        Fc = F[:, cols]
        drive = Fc[:-1] @ self.Ga[:, cols].T + Fc[1:] @ self.Gb[:, cols].T + self.const
        w = np.array(w0, complex)
        g = self.first(w, t[0], F[0])
        nw, nk = len(w), len(keep)
        out = _Kept(np.zeros((nk, nw)), np.zeros((nk, nw)), np.zeros((nk, len(tt.dofs))),
                    np.zeros((nk, self.spin.GbR.shape[1])))
        c = np.ascontiguousarray
        step = _Step(self.R.real.copy(), self.R.imag.copy(), c(self.R1), lm.r,
                     *(c(x) for x in (self.GaR.real, self.GaR.imag, self.GbR.real, self.GbR.imag, self.O[:, :nw],
                                      self.O[:, nw:], self.Pfull, self.Pq, self.Pv, self.HP0)),
                     self.h, REFACTOR_RAD, TINY)
        tendons = _Tendons(tt.rows, tt.cols, tt.c0, tt.cc, tt.cs, tt.which, tt.k, tt.b, tt.L0, tt.q0R, tt.f0, tt.Kv0,
                           tt.Cv0, tt.q0a, tt.v0a)
        nr, na = self.nr, self.na
        if self.inertia is None:  # no acceleration rows: the compiled steps skip them
            inertia = _Inertia(np.zeros((0, 0)), np.zeros((na, 0, 0)), np.zeros((na, 0, 0)), np.zeros((na, 0)),
                               np.zeros((na, 0)), np.zeros(na), np.zeros(0, np.int64), np.zeros(0, np.int64))
            acc = _Acceleration(np.zeros((0, nw)), np.zeros((0, nw)), np.zeros((0, nr)), np.zeros((len(t), 0)),
                                np.zeros((0, self.spin.GbR.shape[1])))
        else:
            inertia = self.inertia
            Py = np.vstack([self.Pq, self.Pv, self.Pa])[inertia.cols]  # H's columns of y: their response to g
            ac = inertia.cols[inertia.cols >= 2 * nr] - 2 * nr  # the accelerations H acts on
            # the spin speed terms' force moves the accelerations the inertia takes, as it moves the state (it once
            # did not: on the 1.5 kHz NREL grid fault, contract_audit b1500_long, the map with them read 9.6e-3 against
            # RK4, without them 2.8e-3)
            sa = (self.MinvR[ac][:, self.spin_terms.rows] if self.spin_terms is not None
                  else np.zeros((len(ac), 0)))
            acc = _Acceleration(c(self.OA[ac, :nw]), c(self.OA[ac, nw:]), c(Py), c(self._accelerations(F)[:, ac]),
                                c(sa))
        _steps(step, tendons, _Inertial(inertia, acc), self.local, self.spin, self.laws, w.real.copy(),
               w.imag.copy(), g, _Drive(c(drive.real), c(drive.imag), np.asarray(t, float)),
               np.asarray(keep, np.int64), out)
        out_re, out_im, G, Gs = out
        Gf = np.zeros((nk, F.shape[1]))
        Gf[:, tt.dofs] = G
        if self.spin_terms is not None:  # the speed terms' force at the kept states (their accelerations)
            Gf[:, self.spin_terms.rows] += Gs
        return out_re + 1j * out_im, Gf


@numba.njit(cache=True)
def _coefficients(J, phi, rows, cols, c0, cc, cs, which):
    """J (tendons, dofs) at the angles phi: entry e of row ``rows[e]``, column ``cols[e]`` adds
    c0 + cc cos + cs sin of its angle ``which[e]`` (one formula for ``Turning.J`` and ``_steps``)."""
    J[:] = 0.0
    for e in range(len(rows)):
        if cc[e] == 0.0 and cs[e] == 0.0:  # a fixed entry (a local tendon that does not turn; maybe no angle at all)
            J[rows[e], cols[e]] += c0[e]
            continue
        a = phi[which[e]]
        J[rows[e], cols[e]] += c0[e] + cc[e] * np.cos(a) + cs[e] * np.sin(a)


class _Step(NamedTuple):
    """``FollowingMap``'s step for ``_steps``: the trapezoidal roots R (the rigid block's exact map R1, r rows), the
    loads' and g's maps onto the turning DOFs (Ga, Gb), the outputs' rows O, g's effect on them (P) and the start
    pose's H P0; the step h, the angle change that refactorises the solve, the floor below which a mode is zeroed."""

    Rr: np.ndarray
    Ri: np.ndarray
    R1: np.ndarray
    r: int
    GaRr: np.ndarray
    GaRi: np.ndarray
    GbRr: np.ndarray
    GbRi: np.ndarray
    Or: np.ndarray
    Oi: np.ndarray
    Pfull: np.ndarray
    Pq: np.ndarray
    Pv: np.ndarray
    HP0: np.ndarray
    h: float
    refactor: float
    tiny: float


class _Tendons(NamedTuple):
    """``Turning``'s arrays for ``_steps``: the coefficients' entries (``_coefficients``), the tendons' stiffness,
    damping and free length, the start pose's DOFs, force and linearisation, the start angles and their rates."""

    rows: np.ndarray
    cols: np.ndarray
    c0: np.ndarray
    cc: np.ndarray
    cs: np.ndarray
    which: np.ndarray
    k: np.ndarray
    b: np.ndarray
    L0: np.ndarray
    q0R: np.ndarray
    f0: np.ndarray
    Kv0: np.ndarray
    Cv0: np.ndarray
    q0a: np.ndarray
    v0a: np.ndarray


class _Inertia(NamedTuple):
    """``TurningInertia.arrays``: H(delta) = H0 + sum_a Hc[a] (cos delta_a - 1) + Hs[a] sin delta_a on (e, e', e'')
    of the DOFs, the bias difference sum_a cc[a] (cos delta_a - 1) + cs[a] sin delta_a, delta = phi - p0; on the
    rows ``rows`` of g and the columns ``cols`` of y = (e, e', e'') only (the rest is zero)."""

    H0: np.ndarray
    Hc: np.ndarray
    Hs: np.ndarray
    cc: np.ndarray
    cs: np.ndarray
    p0: np.ndarray
    rows: np.ndarray
    cols: np.ndarray


class _Acceleration(NamedTuple):
    """The accelerations for ``_steps`` on the DOFs H acts on: their rows of the state (Or, Oi), the response of H's
    columns of y to g over a step (P), the loads' and the start force's part of the accelerations at each step (a), the
    spin speed terms' force's part (S: M0^-1 on its rows; the force extrapolated to the step's end as in the state)."""

    Or: np.ndarray
    Oi: np.ndarray
    P: np.ndarray
    a: np.ndarray
    S: np.ndarray


class _Inertial(NamedTuple):
    """The turning inertia (``_Inertia``) and the accelerations it acts on (``_Acceleration``); empty (no columns)
    when the inertial terms are left out."""

    terms: _Inertia
    acc: _Acceleration


class _Drive(NamedTuple):
    """The loads' drive of the block coordinates per step (real, imaginary) and the step times."""

    dr: np.ndarray
    di: np.ndarray
    t: np.ndarray


class _Kept(NamedTuple):
    """What ``_steps`` keeps at the kept steps: the state's real and imaginary parts, the force g and the spin speed
    terms' force (``SpinSpeedTerms``)."""

    re: np.ndarray
    im: np.ndarray
    G: np.ndarray
    Gs: np.ndarray


@numba.njit(cache=True)
def _inertia_at(H, dc, delta, inertia):
    """H (rows, cols) and dc (rows,) of ``_Inertia`` at the angles turned by delta from the start (loops: no
    temporaries)."""
    H0, Hc, Hs, cc, cs = inertia.H0, inertia.Hc, inertia.Hs, inertia.cc, inertia.cs
    na = len(delta)
    c, s = np.cos(delta) - 1.0, np.sin(delta)
    for i in range(H0.shape[0]):
        d = 0.0
        for a in range(na):
            d += c[a] * cc[a, i] + s[a] * cs[a, i]
        dc[i] = d
        for j in range(H0.shape[1]):
            H[i, j] = H0[i, j]
    # the harmonics one angle at a time along contiguous rows (vectorised; the same sums in the same order per entry)
    for a in range(na):
        ca, sa = c[a], s[a]
        for i in range(H0.shape[0]):
            for j in range(H0.shape[1]):
                H[i, j] += ca * Hc[a, i, j] + sa * Hs[a, i, j]


@numba.njit(cache=True)
def _add_rows(X, rows, Y):
    """X[rows] += Y (rows distinct)."""
    for i in range(len(rows)):
        X[rows[i]] += Y[i]


LOCAL_ITERATIONS = 8  # a step's solves at most while a local force's contact state or event time settles
LOCAL_REFACTOR = 0.02  # the solve refactorised once a local tendon's stiffness moves this fraction of its bulk one


class _Local(NamedTuple):
    """``local_forces.LocalForces``'s arrays for ``_steps``: the local tendons' places ``idx`` in the tendon set, their
    bulk stiffness and damping, dead band (lo0, hi0), damping gated by contact (1.0) or not, the stiffness law (kind 0
    constant, 1 the rectangular wave (wf, wlo, whi), 2 harmonics hA, hB of hl), the transmission error's (eA, eB of
    el), the mesh angle theta = th0 + thv t + Wth e (cycles) over the DOFs. ``_steps`` reads a step's start deflection
    and force with the start angle's rows of J (``Jla``, the last step's end): with the end angle's they were off by
    (J(phi + h phi') - J(phi)) (q0 + e), a first-order error in the start force where a tendon turns with a carrier
    (tests/test_local_forces.py: 5.13e-4 -> 1.28e-5 on the toothed Lin & Parker stage). ``stats`` counts the steps,
    their solves (``LOCAL_ITERATIONS`` at most a step), the steps with a contact state changing inside them, the
    steps whose state did not settle and the solves of the steps with a change (``_tally``)."""

    idx: np.ndarray
    kmean: np.ndarray
    bmean: np.ndarray
    lo0: np.ndarray
    hi0: np.ndarray
    gated: np.ndarray
    kind: np.ndarray
    wf: np.ndarray
    wlo: np.ndarray
    whi: np.ndarray
    hA: np.ndarray
    hB: np.ndarray
    hl: np.ndarray
    eA: np.ndarray
    eB: np.ndarray
    el: np.ndarray
    Wth: np.ndarray
    th0: np.ndarray
    thv: np.ndarray
    stats: np.ndarray


def no_local(nr: int) -> _Local:
    """The empty ``_Local`` (no excited mesh, no dead band)."""
    z, zi = np.zeros(0), np.zeros(0, np.int64)
    return _Local(zi, z, z, z, z, z, zi, z, z, z, np.zeros((0, 0)), np.zeros((0, 0)), z, np.zeros((0, 0)),
                  np.zeros((0, 0)), z, np.zeros((0, nr)), z, z, np.zeros(5, np.int64))


@numba.njit(cache=True)
def _local_laws(loc, x, ts, h, nr, ka, kb, lo, hi):
    """The step's stiffness at its start (ka) and end (kb), and dead band (lo, hi) shifted by the transmission error at
    mid-step, at the angles the state predicts (theta linear over the step). A rectangular wave's jump inside the step
    at the share tau of it: ka = k1 tau + kbar (1 - tau), kb = k2 (1 - tau) + kbar tau (kbar the step's mean), which
    makes the trapezoidal rule's quadrature of k(t) over(t) exact for over(t) linear over the step; a smooth law: k at
    each end."""
    e, de = x[:nr], x[nr:2 * nr]
    tha = loc.th0 + loc.thv * ts + loc.Wth @ e
    thb = tha + h * (loc.thv + loc.Wth @ de)
    for i in range(len(loc.idx)):
        k = loc.kmean[i]
        mid = 0.5 * (tha[i] + thb[i])
        ka[i], kb[i] = k, k
        if loc.kind[i] == 1:
            c = _wave_cover(tha[i], thb[i], loc.wf[i])
            kbar = k * (loc.wlo[i] + (loc.whi[i] - loc.wlo[i]) * c)
            up_a = tha[i] - np.floor(tha[i]) < loc.wf[i]
            up_b = thb[i] - np.floor(thb[i]) < loc.wf[i]
            if up_a == up_b:  # no jump (or two: the mean at both ends)
                ka[i], kb[i] = kbar, kbar
            else:
                k1 = k * (loc.whi[i] if up_a else loc.wlo[i])
                k2 = k * (loc.whi[i] if up_b else loc.wlo[i])
                tau = c if up_a else 1.0 - c
                ka[i], kb[i] = k1 * tau + kbar * (1.0 - tau), k2 * (1.0 - tau) + kbar * tau
        elif loc.kind[i] == 2:
            ka[i] = k * (1.0 + _harmonic_sum(loc.hA, loc.hB, loc.hl, i, tha[i]))
            kb[i] = k * (1.0 + _harmonic_sum(loc.hA, loc.hB, loc.hl, i, thb[i]))
        shift = _harmonic_sum(loc.eA, loc.eB, loc.el, i, mid)
        lo[i], hi[i] = loc.lo0[i] + shift, loc.hi0[i] + shift


@numba.njit(cache=True)
def _region(d, lo, hi):
    return 1 if d > hi else (-1 if d < lo else 0)


@numba.njit(cache=True)
def _local_coefficients(loc, ka, kb, lo, hi, da, dva, db, kk, off, bb, sa):
    """The local tendons' force over a step from the deflections at its start (da, rate dva) and end (db): the
    contact state at each end, the time the gap's root is crossed inside the step (deflection linear over it) and the
    piecewise force's exact quadrature there: the start's force weighted by the share of the step before it leaves its
    state, the end's by the share after it enters its own (the force is 0 at the band's edge). Writes the end's
    tendon coefficients (kk d - off + bb d') into kk, off, bb at ``idx`` and the start's weighted force into sa.
    Returns the number of tendons whose state changes inside the step."""
    events = 0
    for i in range(len(loc.idx)):
        p = loc.idx[i]
        ra, rb = _region(da[i], lo[i], hi[i]), _region(db[i], lo[i], hi[i])
        wa, wb = 1.0, 1.0
        if ra != rb:
            events += 1
            span = db[i] - da[i]
            if ra != 0 and span != 0.0:
                wa = min(max(((hi[i] if ra > 0 else lo[i]) - da[i]) / span, 0.0), 1.0)
            if rb != 0 and span != 0.0:
                wb = 1.0 - min(max(((hi[i] if rb > 0 else lo[i]) - da[i]) / span, 0.0), 1.0)
        b = loc.bmean[i]
        if ra == 0:
            sa[i] = (1.0 - loc.gated[i]) * b * dva[i]
        else:
            ea = hi[i] if ra > 0 else lo[i]
            sa[i] = wa * ka[i] * (da[i] - ea) + (wa if loc.gated[i] > 0 else 1.0) * b * dva[i]
        if rb == 0:
            kk[p], off[p], bb[p] = 0.0, 0.0, (1.0 - loc.gated[i]) * b
        else:
            eb = hi[i] if rb > 0 else lo[i]
            kk[p], off[p], bb[p] = wb * kb[i], wb * kb[i] * eb, (wb if loc.gated[i] > 0 else 1.0) * b
    return events


@numba.njit(cache=True)
def _factor(J, kk, bb, Pq, Pv, HP0, hr, H, Py, eye, Dk):
    """(I + H P)^-1 of the step's tendon coefficients (kk, bb) at J, the turning inertia's rows ``hr`` of H (none:
    left out) and the rolling bearings' laws' stiffness beyond the bulk's, Dk (``bearing_forces.law_tangent``; (0, 0):
    none)."""
    HP = J.T @ (np.expand_dims(kk, 1) * (J @ Pq) + np.expand_dims(bb, 1) * (J @ Pv)) - HP0
    if len(hr):
        _add_rows(HP, hr, H @ Py)
    if Dk.shape[0]:
        HP += Dk @ Pq
    return np.ascontiguousarray(np.linalg.inv(eye + HP))


@numba.njit(cache=True)
def _solve(inv, gs, J, kk, bb, Pq, Pv, HP0, hr, H, Py):
    """g of (I + H P) g = g* with the inverse of the last factorisation, refined with the step's own H until the
    correction is below ``REFINED`` of g (at most ``REFINEMENTS``)."""
    g = inv @ gs
    for _ in range(REFINEMENTS):
        hg = J.T @ (kk * (J @ (Pq @ g)) + bb * (J @ (Pv @ g))) - HP0 @ g
        if len(hr):
            _add_rows(hg, hr, H @ (Py @ g))
        dg = inv @ (gs - g - hg)
        g = g + dg
        if np.abs(dg).max() <= REFINED * np.abs(g).max():
            break
    return g


LAW_ITERATIONS = 30  # a step's Newton iterations at most on the rolling bearings' laws (``_solve_laws``)
# ... until the correction is below this fraction of g (1e-9 of the NREL 5 MW gearbox's g, its turning mesh forces of
# ~1e6 N: a milli-newton, against the 1e-2 of each bearing's swing the shadow windows bound)
LAW_TOL = 1e-8
LAW_REFACTOR = 3  # the laws' tangent taken afresh (and the solve refactorised) once a step needed more iterations


class _System(NamedTuple):
    """The step's solve for the laws' iteration (``_law_solve``): the tendons' coefficients J, kk, bb (updated in place
    each step), g's response P (Pq, Pv), the start pose's H P0, the turning inertia's rows hr of H and Py."""

    J: np.ndarray
    kk: np.ndarray
    bb: np.ndarray
    Pq: np.ndarray
    Pv: np.ndarray
    HP0: np.ndarray
    hr: np.ndarray
    H: np.ndarray
    Py: np.ndarray


@numba.njit(cache=True)
def _solve_laws(inv, gs, sy, laws, xe, g):
    """g of g + H P g = g* + g_b(e + Pq g) (the rolling bearings' laws beyond the bulk, ``bearing_forces.law_force``,
    at the step's end e + Pq g, xe = e the end without g) by Newton's iteration, its Jacobian I + H P + Dk Pq that of
    the last factorisation (``_factor``), until the correction is below ``LAW_TOL`` of g (at most
    ``LAW_ITERATIONS``). Returns (g, the iterations it took; LAW_ITERATIONS + 1: not converged)."""
    J, kk, bb, Pq, Pv, HP0, hr, H, Py = sy
    b = np.empty(len(gs))
    for i in range(LAW_ITERATIONS):
        hg = J.T @ (kk * (J @ (Pq @ g)) + bb * (J @ (Pv @ g))) - HP0 @ g
        if len(hr):
            _add_rows(hg, hr, H @ (Py @ g))
        law_force(laws, xe + Pq @ g, b)
        dg = inv @ (gs + b - g - hg)
        g = g + dg
        if np.abs(dg).max() <= LAW_TOL * np.abs(g).max():
            return g, i + 1
    return g, LAW_ITERATIONS + 1


@numba.njit(cache=True)
def _law_tangent_due(laws, due, e, Dk):
    """Whether the laws' tangent is taken afresh (``due``), into Dk at the displacements e (``law_tangent``)."""
    if due:
        law_tangent(laws, e, Dk)
    return due


@numba.njit(cache=True)
def _law_solve(inv, gs, sy, eye, Dk, laws, xe, g0, fresh):
    """(g, iterations, the solve's inverse) of the step's solve (``_System`` sy): without laws ``_solve``'s; with them
    ``_solve_laws``'s from g0 (the force of the step before extrapolated) and, where it does not converge on an older
    tangent (not ``fresh``), the tangent taken at the end it reached, the solve refactorised and solved once more (a step
    that still does not converge is counted in ``laws.stats[2]``). Dk: the laws' stiffness beyond the bulk's."""
    J, kk, bb, Pq, Pv, HP0, hr, H, Py = sy
    if len(laws.d0) == 0:
        return _solve(inv, gs, J, kk, bb, Pq, Pv, HP0, hr, H, Py), 0, inv
    g, iters = _solve_laws(inv, gs, sy, laws, xe, g0)
    if iters > LAW_ITERATIONS and not fresh:
        law_tangent(laws, xe + Pq @ g, Dk)
        inv = _factor(J, kk, bb, Pq, Pv, HP0, hr, H, Py, eye, Dk)
        g, iters = _solve_laws(inv, gs, sy, laws, xe, g)
    if iters > LAW_ITERATIONS:
        laws.stats[2] += 1
    return g, iters, inv


@numba.njit(cache=True)
def _settled(db, guess, da, lo, hi, events):
    """Whether the local tendons' end deflections db confirm the guess the step was solved with: the same contact
    states, and where a state changes inside the step, the same end (so the same root of the gap) to 1e-9."""
    for i in range(len(db)):
        rb = _region(db[i], lo[i], hi[i])
        if rb != _region(guess[i], lo[i], hi[i]):
            return False
        if events and rb != _region(da[i], lo[i], hi[i]) and abs(db[i] - guess[i]) > 1e-9 * (abs(db[i] - da[i]) + 1e-300):
            return False
    return True


@numba.njit(cache=True)
def _tally(stats, solves, events, settled):
    """``_Local.stats`` of one step: its solves, whether a contact state changed inside it (and its solves then),
    whether it settled."""
    stats[0] += 1
    stats[1] += solves
    stats[2] += 1 if events else 0
    stats[3] += 0 if settled else 1
    stats[4] += solves if events else 0


@numba.njit(cache=True)
def _predict(br, bi, wr, wi, R1, Rr, Ri, r, dr, di):
    """(br, bi) = the step's map of the state (the rigid block's R1, the roots' Rr + i Ri) plus the loads' drive."""
    if r:
        br[:r] = R1 @ wr[:r]
        bi[:r] = 0.0
    br[r:] = Rr * wr[r:] - Ri * wi[r:]
    bi[r:] = Rr * wi[r:] + Ri * wr[r:]
    br += dr
    bi += di


@numba.njit(cache=True)
def _changed(idx, kk, kk_at, bb, bb_at, kmean, bmean):
    """Whether a local tendon's coefficients moved more than ``LOCAL_REFACTOR`` of its bulk's since the factorisation."""
    for i in range(len(idx)):
        p = idx[i]
        if abs(kk[p] - kk_at[p]) > LOCAL_REFACTOR * kmean[i] or abs(bb[p] - bb_at[p]) > LOCAL_REFACTOR * abs(bmean[i]) + 1e-300:
            return True
    return False


@numba.njit(cache=True)
def _take_rows(Jl, J, idx):
    for i in range(len(idx)):
        Jl[i] = J[idx[i]]


@numba.njit(cache=True)
def _flush(wr, wi, tiny):
    """Zero the coordinates below ``tiny`` (decayed modes, before they turn subnormal)."""
    for i in range(len(wr)):
        if abs(wr[i]) < tiny:
            wr[i] = 0.0
        if abs(wi[i]) < tiny:
            wi[i] = 0.0


@numba.njit(cache=True)
def _spin_at(f, spin, wr, wi, delta, dvs, svals, t):
    """f = -c_spin (``SpinSpeedTerms``) at the state (wr, wi) at time t, the turning angles turned by delta from the
    start; dvs (Or's rows, then the accelerated spins) its x: the velocity deviations, the displacements and the
    accelerated spins' accelerations, the backward difference of their speeds from the last time (0.5 to 1.5 steps
    before t; else zero: a run's first step) and the last one again within half a step of it (the same state: a kept
    state, then the next step's start or the next run's; the times' round-off far inside)."""
    _spin_values(svals, spin.value, spin.cc, spin.cs, delta)
    nx, ai, hist = spin.Or.shape[0], spin.ai, spin.hist
    dvs[:nx] = spin.Or @ wr + spin.Oi @ wi
    if len(ai):
        dt, known = t - hist[0], hist[1] > 0.0
        if known and abs(dt) <= 0.5 * hist[2]:
            dvs[nx:] = spin.alast
        else:
            for k in range(len(ai)):
                a = (dvs[ai[k]] - spin.vlast[k]) / dt if known and 0.0 < dt <= 1.5 * hist[2] else 0.0
                dvs[nx + k], spin.alast[k], spin.vlast[k] = a, a, dvs[ai[k]]
            hist[0], hist[1] = t, 1.0
    _spin_force(f, dvs, spin.s, spin.r, spin.c, svals, spin.half)


@numba.njit(cache=True)
def _spin_drive(br, bi, spin, fs_now, fs_prev, fs_end):
    """The spin speed terms' drive of a step: -c_spin at its start (``fs_now``) and extrapolated linearly to its end
    (``fs_end`` = 2 fs_now - fs_prev, also the accelerations' the turning inertia takes), through Ga, Gb (Ga = Gb off
    the rigid block: one product with their sum)."""
    fs_end[:] = 2.0 * fs_now - fs_prev
    fe = 3.0 * fs_now - fs_prev
    br += spin.GbR @ fe
    bi += spin.GbI @ fe
    nd = spin.DaR.shape[0]
    if nd:
        br[:nd] += spin.DaR @ fs_now
        bi[:nd] += spin.DaI @ fs_now
    fs_prev[:] = fs_now


@numba.njit(cache=True)
def _steps(step, tendons, inertial, local, spin, laws, wr, wi, g, drive, keep, out):  # pragma: no cover (compiled)
    """``FollowingMap.run``'s steps, compiled (per step a few products of (2 dofs + 2 angles) x modes and modes x
    dofs, the rest over the DOFs the turning tendons touch): from (wr, wi) and g under the drive (``_Drive``), the
    turning inertia (``_Inertial``), the local forces (``_Local``), the spin speed terms (``_Spin``, explicit) and the
    rolling bearings' laws beyond the bulk (``bearing_forces._Laws``, implicit), each empty: none; ``keep`` in ``out``."""
    Rr, Ri, R1, r, GaRr, GaRi, GbRr, GbRi, Or, Oi, Pfull, Pq, Pv, HP0, h, refactor, tiny = step
    rows, cols, c0, cc, cs, which, k, b, L0, q0R, f0, Kv0, Cv0, q0a, v0a = tendons
    terms, (Oar, Oai, Py, ad, As) = inertial
    (dr, di, t), (out_re, out_im, G, Gs) = drive, out
    fs_now, fs_prev, dvs = np.zeros(spin.GbR.shape[1]), np.zeros(spin.GbR.shape[1]), np.empty(len(spin.Or) + len(spin.ai))
    svals, fs_end = np.empty(len(spin.value)), np.zeros_like(fs_now)  # fs_end: at the step's end (``_spin_drive``)
    hr, hc = terms.rows, terms.cols
    turning = len(hr) > 0  # the inertial terms taken
    H, dc = np.empty_like(terms.H0), np.empty(len(hr))
    ned = int(np.sum(hc < 2 * len(q0R)))  # H's columns on (e, e'); the rest on the accelerations Oar, Oai
    y = np.empty(len(hc))
    nr, na = len(q0R), len(q0a)
    nt = int(rows.max()) + 1 if len(rows) else 0
    J = np.zeros((nt, nr))
    x = Or @ wr + Oi @ wi
    # the spin terms' force at the start (the step before it taken equal: first order for one step; none: no-ops)
    _spin_at(fs_prev, spin, wr, wi, q0a + v0a * t[0] + x[2 * nr:2 * nr + na] - spin.p0, dvs, svals, t[0])
    inv, at, eye = np.eye(nr), np.full(na, np.inf), np.eye(nr)
    kk, off, bb = k.copy(), k * L0, b.copy()  # the tendons' force kk d - off + bb d' over the step's end
    kk_at, bb_at = np.full(nt, np.inf), np.full(nt, np.inf)  # ... at the last factorisation
    idx, nl = local.idx, len(local.idx)
    ka, kb, lo, hi = np.empty(nl), np.empty(nl), np.empty(nl), np.empty(nl)
    sa, s_prev, db_guess = np.empty(nl), np.empty(nl), np.empty(nl)
    Jl = np.zeros((nl, nr))  # the local tendons' rows of J at the step's end angle
    nb, law_iters, g_last, Dk = len(laws.d0), LAW_ITERATIONS + 1, g.copy(), np.zeros((nr, nr) if len(laws.d0) else (0, 0))
    sy = _System(J, kk, bb, Pq, Pv, HP0, hr if turning else hr[:0], H, Py)
    if nl:  # g holds the bulk's linear spring on the local tendons at the start: their force before the first step
        phi0 = q0a + v0a * t[0] + x[2 * nr:2 * nr + na]
        _coefficients(J, phi0, rows, cols, c0, cc, cs, which)
        _take_rows(Jl, J, idx)
        s_prev[:] = local.kmean * (Jl @ (q0R + x[:nr]) - L0[idx]) + local.bmean * (Jl @ x[nr:2 * nr])
    Jla, j = Jl.copy(), 0  # Jla: at the step's start angle (the last step's end), for the start's deflection and force
    if len(keep) and keep[0] == 0:
        out_re[0], out_im[0], G[0], Gs[0] = wr, wi, g, fs_prev
        j = 1
    wsr, wsi, br, bi = np.empty_like(wr), np.empty_like(wi), np.empty_like(wr), np.empty_like(wi)
    gn, xs, events = g.copy(), x.copy(), 0
    for s in range(len(t) - 1):
        phi = q0a + v0a * (t[s] + h) + x[2 * nr:2 * nr + na] + h * x[2 * nr + na:]
        _coefficients(J, phi, rows, cols, c0, cc, cs, which)
        if turning:
            _inertia_at(H, dc, phi - terms.p0, terms)
        if nl:
            _take_rows(Jl, J, idx)
            _local_laws(local, x, t[s], h, nr, ka, kb, lo, hi)
            da, dva = Jla @ (q0R + x[:nr]), Jla @ x[nr:2 * nr]  # by the start angle's rows (the end's: first order)
            db_guess[:] = da + h * dva
        moved = na > 0 and np.abs(phi - at).max() > refactor
        _predict(br, bi, wr, wi, R1, Rr, Ri, r, dr[s], di[s])
        _spin_at(fs_now, spin, wr, wi, q0a + v0a * t[s] + x[2 * nr:2 * nr + na] - spin.p0, dvs, svals, t[s])
        _spin_drive(br, bi, spin, fs_now, fs_prev, fs_end)  # -c_spin at the step's start, extrapolated to its end
        settled = True
        for it in range(LOCAL_ITERATIONS if nl else 1):
            gst = g
            if nl:
                events = _local_coefficients(local, ka, kb, lo, hi, da, dva, db_guess, kk, off, bb, sa)
                gst = g + Jla.T @ (s_prev - sa)  # the start's local force with this step's law and weight
            wsr[:] = br + GaRr @ gst
            wsi[:] = bi + GaRi @ gst
            xs = Or @ wsr + Oi @ wsi
            fresh = _law_tangent_due(laws, nb > 0 and it == 0 and law_iters > LAW_REFACTOR, xs[:nr] + Pq @ g, Dk)
            if moved or _changed(idx, kk, kk_at, bb, bb_at, local.kmean, local.bmean) or (s == 0 and it == 0) or fresh:
                inv = _factor(J, kk, bb, Pq, Pv, HP0, hr if turning else hr[:0], H, Py, eye, Dk)
                at = phi.copy()
                kk_at[:], bb_at[:] = kk, bb
                moved = False
            e, de = xs[:nr], xs[nr:2 * nr]
            gs = f0 + Kv0 @ e + Cv0 @ de - J.T @ (kk * (J @ (q0R + e)) - off + bb * (J @ de))
            if turning:
                y[:ned] = xs[hc[:ned]]
                y[ned:] = Oar @ wsr + Oai @ wsi + ad[s + 1] + As @ fs_end
                _add_rows(gs, hr, -(H @ y + dc))
            gn, law_iters, inv = _law_solve(inv, gs, sy, eye, Dk, laws, xs[:nr], 2.0 * g - g_last if s else g, fresh)
            if not nl:
                break
            db = Jl @ (q0R + xs[:nr] + Pq @ gn)
            settled = _settled(db, db_guess, da, lo, hi, events)
            db_guess[:] = db
            if settled:
                break
        g_last, g = g, gn
        wr = wsr + GbRr @ g
        wi = wsi + GbRi @ g
        x = xs + Pfull @ g
        if nl:
            s_prev[:] = kk[idx] * (Jl @ (q0R + x[:nr])) - off[idx] + bb[idx] * (Jl @ x[nr:2 * nr])
            Jla[:] = Jl
            _tally(local.stats, it + 1, events, settled)
        if j < len(keep) and keep[j] == s + 1:
            out_re[j], out_im[j], G[j] = wr, wi, g
            _spin_at(Gs[j], spin, wr, wi, q0a + v0a * t[s + 1] + x[2 * nr:2 * nr + na] - spin.p0, dvs, svals, t[s + 1])
            j += 1
        if s % 256 == 0:  # modes decayed below any effect, zeroed before they turn subnormal (slow)
            _flush(wr, wi, tiny)


__all__ = ["FollowingMap", "SpinSpeedTerms", "Turning", "trapezoid_errors"]
