"""Gear-mesh excitation inside the time loop: time-varying mesh stiffness k(theta), static transmission
error e(theta) and backlash (docs/excitation.md).

The mesh angle theta (mesh cycles) is the actual relative rotation of the pair read from ``qpos``, so the
mesh frequency follows every speed change: z_a phi_a / 2 pi for a parallel pair (gear A), and for a
planet's meshes the sun's / ring's rotation relative to the carrier, z_s (phi_s - phi_c) / 2 pi and
z_r (phi_c - phi_r) / 2 pi, minus the planet's phase (Parker's phasing, `mechanics.iso6336`). Before each
step, :meth:`MeshExcitation.update` writes ``model.tendon_stiffness`` = k(theta) of each varying mesh and
shifts the dead band ``model.tendon_lengthspring`` = [lo + e, hi + e] by the transmission error; a mesh
with backlash has its damping only while in contact. Each mesh force is then k(theta) (delta - e -/+ b/2)
outside the dead band and exactly zero inside it (MuJoCo's two-valued tendon springlength).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from ..description.gearing import mesh_iso6336
from ..mechanics.iso6336 import planet_mesh_phases
from ..mjcf.elements import ElementKind

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class MeshTerm:
    """One mesh's periodic terms: tendon, angle (theta = wa q[ia] - wc q[ic] - lag), relative stiffness
    (rectangular wave (frac, lo, hi) or harmonics (L, 2)), transmission error (L, 2) in m, dead band."""

    name: str
    tendon: int
    ia: tuple[int, int]  # (qpos, dof) addresses
    wa: float
    ic: tuple[int, int]
    wc: float
    lag: float
    k_mean: float
    damping: float
    wave: tuple[float, float, float] | None
    harmonics: np.ndarray | None
    te: np.ndarray | None
    band: tuple[float, float]


def _spin_qpos(cdt, component: str | None) -> tuple[int, int] | None:
    """(qpos, dof) address of a component's spin, None when it has none (held rigidly: angle 0)."""
    info = cdt.components.get(component) if component else None
    if info is None or "spin" not in info.dofs:
        return None
    dof = info.dofs["spin"]
    return int(cdt.model.jnt_qposadr[cdt.model.dof_jntid[dof]]), int(dof)


def _relative_wave(stage, role: str) -> tuple[float, float, float]:
    """(fraction of the cycle with n + 1 pairs, low / mean, high / mean) of the ISO 6336 wave."""
    eps = mesh_iso6336(stage, role).epsilon_alpha
    n = np.floor(eps)
    mean = 0.75 * eps + 0.25
    return float(eps - n), float((0.75 * n + 0.25) / mean), float((0.75 * (n + 1) + 0.25) / mean)


def _term(cdt, name, mesh, stage, role, a, wa, c, wc, lag) -> MeshTerm | None:
    if mesh.variation is None and mesh.transmission_error is None and mesh.backlash_um is None:
        return None
    t = cdt.elements[name].tendons[0]
    ia, ic = _spin_qpos(cdt, a), _spin_qpos(cdt, c)
    var = mesh.variation
    wave = _relative_wave(stage, role) if var is not None and var.wave else None
    harm = np.asarray(var.harmonics, float).reshape(-1, 2) if var is not None and var.harmonics else None
    te = np.asarray(mesh.transmission_error.harmonics_um, float).reshape(-1, 2) * 1e-6 if mesh.transmission_error else None
    half = 0.5e-6 * (mesh.backlash_um or 0.0)
    return MeshTerm(name, int(t), ia or (0, 0), wa if ia is not None else 0.0, ic or (0, 0), wc if ic is not None else 0.0,
                    float(lag), float(cdt.model.tendon_stiffness[t]), float(cdt.model.tendon_damping[t]),
                    wave, harm, te, (-half, half))


def mesh_terms(cdt, dt) -> list[MeshTerm]:
    """The meshes of a drive train that carry a variation, a transmission error or backlash, in model order
    (the compiled meshes' records, ``ElementInfo.geometry``; ``dt`` gives each stage's mesh data)."""
    stages = {s.name: s for s in (*dt.parallel_stages, *dt.planetary_stages)}
    phases = {}
    out = []
    for name, e in cdt.elements.items():
        if e.kind != ElementKind.MESH:
            continue
        g, s = e.geometry, stages[e.geometry.stage]
        mesh = getattr(s, g.role)
        if g.planet is None:  # a parallel pair: gear A's rotation
            z = s.pinion_gear.teeth or 0
            out.append(_term(cdt, name, mesh, s, g.role, g.a, z / TWO_PI, None, 0.0, 0.0))
            continue
        if s.name not in phases:
            excited = any(m.variation or m.transmission_error for m in (s.sun_planet, s.ring_planet))
            phases[s.name] = planet_mesh_phases(sun_teeth=s.sun_gear.teeth, ring_teeth=s.ring_gear.teeth,
                                                planet_angles_rad=s.planets.angles()) if excited else None
        ph = phases[s.name]
        if g.role == "sun_planet":  # the sun's rotation relative to the carrier
            z = s.sun_gear.teeth or 0
            lag = ph.sun_planet[g.planet] if ph is not None else 0.0
            out.append(_term(cdt, name, mesh, s, g.role, g.a, z / TWO_PI, g.carrier, z / TWO_PI, lag))
        else:  # the carrier's rotation relative to the ring
            z = s.ring_gear.teeth or 0
            lag = ph.ring_planet[g.planet] if ph is not None else 0.0
            out.append(_term(cdt, name, mesh, s, g.role, g.carrier, z / TWO_PI, g.a, z / TWO_PI, lag))
    return [t for t in out if t is not None]


def clearance_bands(cdt) -> list[tuple[str, int, float, float]]:
    """(bearing, tendon, low, high) of each bearing's radial clearance (``SupportGeometry.clearance``): the
    tendons whose coefficients are the bearing's x or y row (a clearance bearing always gets its own x, y
    tendons)."""
    out = []
    C = None
    for name, info in cdt.elements.items():
        if info.kind != ElementKind.BEARING or not info.geometry.clearance:
            continue
        C = cdt.tendon_coefficients() if C is None else C
        half = info.geometry.clearance
        for t in info.tendons:
            for j in (0, 1):
                r = info.rows[j]
                if np.allclose(C[t], r, rtol=0, atol=1e-12 * max(np.abs(r).max(), 1e-300)) and np.any(r):
                    out.append((name, int(t), -half, half))
    return out


def dead_bands(cdt, dt) -> dict[int, tuple[float, float]]:
    """Tendon index -> (low, high) of every dead band of the drive train: the backlash meshes' (+-backlash/2 on
    the mesh deflection) and the clearance bearings' (+-clearance/2 on their x and y rows)."""
    out = {t.tendon: t.band for t in mesh_terms(cdt, dt) if t.band[1] > t.band[0]}
    out.update({t: (lo, hi) for _, t, lo, hi in clearance_bands(cdt)})
    return out


def _harmonic_table(terms, field: str):
    """(rows, (n, L) cos and sin coefficient arrays, zero-padded) of the terms that have ``field``."""
    rows = [i for i, t in enumerate(terms) if getattr(t, field) is not None]
    L = max((len(getattr(terms[i], field)) for i in rows), default=0)
    A, B = np.zeros((len(rows), L)), np.zeros((len(rows), L))
    for r, i in enumerate(rows):
        h = getattr(terms[i], field)
        A[r, :len(h)], B[r, :len(h)] = h[:, 0], h[:, 1]
    return np.asarray(rows, int), A, B, np.arange(1, L + 1) * TWO_PI


# The arrays of a ``MeshExcitation`` that its compiled update's ``_Terms`` copies (``_kernel_terms``, at the
# first ``update``): read-only from then on, so an edit raises instead of being ignored by the compiled kernel; one
# replaced (``ex.c = ...``) drops the copy, rebuilt from it at the next ``update``.
_KERNEL_SOURCES = frozenset(("tendon", "ia", "ic", "va", "vc", "wa", "wc", "lag", "k_mean", "c", "lo", "hi", "w_rows",
                             "w_tab", "h_rows", "hA", "hB", "h_l", "e_rows", "eA", "eB", "e_l", "gated", "_wraps",
                             "_wstart", "_wq", "_wv"))


class MeshExcitation:
    """Vectorised mesh excitation of a compiled drive train (call :meth:`update` before each step).

    Building it writes each backlash mesh's and each bearing clearance's dead band into
    ``model.tendon_lengthspring`` (idempotent with a model whose tendons already carry it). Its term arrays (``c``,
    ``k_mean``, ``lo``, ...) may be edited until the first :meth:`update`, which copies them into the compiled
    update's arrays and makes them read-only (an edit after it raises ``ValueError``: read-only); an array replaced
    by a new one is taken by the compiled update at the next :meth:`update`. The dead bands (``lo``, ``hi``) are the
    exception on the model's side: construction writes them into ``tendon_lengthspring`` (``install``) and derives
    ``gated`` from them, and only a mesh with a transmission error has its band rewritten at each update; a changed
    band needs a new ``MeshExcitation``."""

    def __init__(self, cdt, dt):
        self.model = cdt.model
        self.terms = mesh_terms(cdt, dt)
        T = self.terms
        self.names = [t.name for t in T]
        self.tendon = np.array([t.tendon for t in T], int)
        ia, ic = np.array([t.ia for t in T], int).reshape(-1, 2), np.array([t.ic for t in T], int).reshape(-1, 2)
        self.ia, self.ic, self.va, self.vc = ia[:, 0], ic[:, 0], ia[:, 1], ic[:, 1]
        self.wa, self.wc = np.array([t.wa for t in T]), np.array([t.wc for t in T])
        self.lag = np.array([t.lag for t in T])
        self.k_mean = np.array([t.k_mean for t in T])
        self.c = np.array([t.damping for t in T])
        self.lo, self.hi = np.array([t.band[0] for t in T]), np.array([t.band[1] for t in T])
        w = [i for i, t in enumerate(T) if t.wave is not None]
        self.w_rows = np.asarray(w, int)
        self.w_tab = np.array([T[i].wave for i in w]).reshape(-1, 3)
        self.h_rows, self.hA, self.hB, self.h_l = _harmonic_table(T, "harmonics")
        self.e_rows, self.eA, self.eB, self.e_l = _harmonic_table(T, "te")
        self.gated = np.flatnonzero(self.hi > self.lo)  # backlash meshes: damping only in contact
        self._gmask = self.hi > self.lo
        m = cdt.model
        self.Wq, self.Wv = np.zeros((len(T), m.nq)), np.zeros((len(T), m.nv))  # theta = Wq q + dt/2 Wv v - lag
        for i in range(len(T)):
            self.Wq[i, self.ia[i]] += self.wa[i]
            self.Wq[i, self.ic[i]] -= self.wc[i]
            self.Wv[i, self.va[i]] += self.wa[i]
            self.Wv[i, self.vc[i]] -= self.wc[i]
        self.all_wave = self.w_rows.size == len(T)
        self._saved = (m.tendon_stiffness.copy(), m.tendon_damping.copy(), m.tendon_lengthspring.copy())
        gt = self.tendon[self.gated]  # the gated tendons' wrap entries (joint qpos / dof addresses)
        self._wraps = np.concatenate([np.arange(m.tendon_adr[i], m.tendon_adr[i] + m.tendon_num[i]) for i in gt]
                                     ).astype(int) if gt.size else np.zeros(0, int)
        self._wstart = np.concatenate([[0], np.cumsum(m.tendon_num[gt])[:-1]]).astype(int) if gt.size else np.zeros(0, int)
        jid = m.wrap_objid[self._wraps]
        self._wq, self._wv = m.jnt_qposadr[jid].astype(int), m.jnt_dofadr[jid].astype(int)
        self.clearances = clearance_bands(cdt)
        self.install()

    def install(self) -> None:
        """Write the dead bands (backlash, clearance) into ``model.tendon_lengthspring``: at construction, and
        again wherever MuJoCo steps the excited model after :meth:`restore` took them out (a shadow window,
        ``verify.py``: without them its meshes push k b/2 harder than the run's)."""
        self.model.tendon_lengthspring[self.tendon, 0] = self.lo
        self.model.tendon_lengthspring[self.tendon, 1] = self.hi
        for _, tb, lo, hi in self.clearances:
            self.model.tendon_lengthspring[tb] = (lo, hi)

    def __len__(self) -> int:
        return len(self.terms)

    def __setattr__(self, name, value) -> None:
        if name in _KERNEL_SOURCES:
            self.__dict__.pop("_kernel_arrays", None)  # built again from the new array at the next update
        object.__setattr__(self, name, value)

    def __getstate__(self) -> dict:
        """Without the compiled update's arrays: a copy's or an unpickled excitation's arrays are writable again,
        so they are copied afresh at its first ``update``."""
        state = self.__dict__.copy()
        state.pop("_kernel_arrays", None)
        return state

    def angles(self, qpos: np.ndarray, qvel: np.ndarray | None = None, ahead: float = 0.0) -> np.ndarray:
        """Mesh angles theta (cycles), shape (n,); with ``qvel``, extrapolated ``ahead`` seconds (update: to
        the middle of the coming step, so the k and e held over the step are second-order accurate)."""
        th = self.Wq @ qpos - self.lag
        if qvel is not None:
            th += ahead * (self.Wv @ qvel)
        return th

    def stiffness(self, theta: np.ndarray) -> np.ndarray:
        """k(theta) of every term (N/m): k_mean times the relative wave or series (k_mean where neither);
        ``theta`` (..., n): one state or a block of samples."""
        if self.all_wave:  # the common case, without indexing
            f, lo, hi = self.w_tab.T
            return self.k_mean * np.where(theta - np.floor(theta) < f, hi, lo)
        k = np.broadcast_to(self.k_mean, np.shape(theta)).copy()
        if self.w_rows.size:
            u = np.mod(theta[..., self.w_rows], 1.0)
            f, lo, hi = self.w_tab.T
            k[..., self.w_rows] *= np.where(u < f, hi, lo)
        if self.h_rows.size:
            ph = np.multiply.outer(theta[..., self.h_rows], self.h_l)
            k[..., self.h_rows] *= 1.0 + (np.cos(ph) * self.hA).sum(-1) + (np.sin(ph) * self.hB).sum(-1)
        return k

    def transmission_error(self, theta: np.ndarray) -> np.ndarray:
        """e(theta) of every term (m; 0 where none); ``theta`` (..., n)."""
        e = np.zeros(np.shape(theta))
        if self.e_rows.size:
            ph = np.multiply.outer(theta[..., self.e_rows], self.e_l)
            e[..., self.e_rows] = (np.cos(ph) * self.eA).sum(-1) + (np.sin(ph) * self.eB).sum(-1)
        return e

    def update(self, model, data, ahead: float | None = None, span: float = 0.0) -> None:
        """Set k(theta), the TE-shifted dead band and the contact-gated damping from the state in ``data``,
        all at the state extrapolated ``ahead`` seconds (default half of ``model.opt.timestep``: the middle of
        a step of MuJoCo's own integrators; the time loop passes its load time, ``TimeLoop.load_shift``).
        ``span`` (s): a rectangular wave's stiffness is its mean over the angles swept in ``span`` about that time
        (the step), not its value there: held at one angle, a jump lands anywhere in the step, which makes even
        MuJoCo's RK4 first order in the wave (a spur pair with backlash: 1.23e-2, 4.3e-3, 2.7e-3 at 2e-5, 1e-5,
        5e-6 s against 2e-6 s); 0: the value at the angle.

        Compiled (``_update``): it runs before every step of MuJoCo's stepping of an excited model (the converged
        stepping, the shadow windows, the probes' RK4), where the vectorised numpy form (``angles``, ``stiffness``,
        ``wave_mean``, ``transmission_error``: about 30 small-array calls) cost about half as much again as MuJoCo's own
        stepping of the excited NREL 5 MW model (cProfile of its grid fault: 181.6 s in ``update`` against 350.0 s in
        ``mj_step``, 52 %); compiled, 7.2-7.7 us a call against 68-80 (``benchmarks.excitation_hook``)."""
        if not self.terms:
            return
        ahead = 0.5 * model.opt.timestep if ahead is None else ahead
        _update(self._kernel, data.qpos, data.qvel, float(ahead), float(span), model.wrap_prm, model.tendon_stiffness,
                model.tendon_damping, model.tendon_lengthspring)

    @property
    def _kernel(self) -> "_Terms":
        k = getattr(self, "_kernel_arrays", None)
        if k is None:
            k = self._kernel_arrays = _kernel_terms(self)
        return k

    def _gated_deflection(self, model, data, ahead: float) -> np.ndarray:
        """The deflections of the backlash meshes at the state ``ahead`` seconds on (their tendons' current
        coefficients, which turn with a carrier, times qpos + ahead qvel)."""
        w = self._wraps
        q = data.qpos[self._wq] + ahead * data.qvel[self._wv]
        return np.add.reduceat(model.wrap_prm[w] * q, self._wstart) if w.size else np.zeros(0)

    def hook(self, ahead: float, span: float = 0.0):
        """The per-step callable ``before_step(d)`` of the steppers (``core.CoreStepper``): ``update`` at the
        step's load time ``ahead`` seconds after the step's start, a wave's stiffness its mean over ``span``."""
        m = self.model
        return lambda d: self.update(m, d, ahead, span)

    def restore(self) -> None:
        """The model's tendon stiffness, damping and spring lengths as they were before this excitation was
        built (after a run: the step probes, quasi-static references and the channel catalogue read them)."""
        k, c, ls = self._saved
        self.model.tendon_stiffness[:] = k
        self.model.tendon_damping[:] = c
        self.model.tendon_lengthspring[:] = ls

    def strain(self, Q: np.ndarray, L: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(k(theta), deflection beyond the TE-shifted dead band, contact state), each (n, terms), at the
        samples of a block: positions ``Q`` (n, nq), tendon lengths ``L`` (n, ntendon)."""
        th = Q @ self.Wq.T - self.lag
        e = self.transmission_error(th)
        d, lo, hi = L[:, self.tendon], self.lo + e, self.hi + e
        state = (d > hi).astype(int) - (d < lo).astype(int)
        over = np.where(state > 0, d - hi, np.where(state < 0, d - lo, 0.0))
        return self.stiffness(th), over, state

    def block(self, Q: np.ndarray, L: np.ndarray, Ld: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(forces (n, terms) N, contact states (n, terms)) at the samples of a block (``strain``; ``Ld`` the
        tendon velocities): k(theta) (delta - e -/+ b/2) outside the dead band plus c delta' (a backlash
        mesh: only in contact), exactly 0 inside it."""
        k, over, state = self.strain(Q, L)
        c = np.where(self._gmask, self.c * (state != 0), self.c)
        return k * over + c * Ld[:, self.tendon], state

    def contact(self, model, data) -> np.ndarray:
        """Per term: +1 drive flank, 0 separated (inside the dead band), -1 back flank."""
        return contact_state(data.ten_length[self.tendon], model.tendon_lengthspring[self.tendon])

    def forces(self, model, data) -> np.ndarray:
        """Mesh force per term (N, positive compressing the drive flank): k (delta - band edge) + c delta'
        outside the dead band, c delta' inside (0 for a gated backlash mesh)."""
        t = self.tendon
        d, band = data.ten_length[t], model.tendon_lengthspring[t]
        over = np.where(d > band[:, 1], d - band[:, 1], np.where(d < band[:, 0], d - band[:, 0], 0.0))
        return model.tendon_stiffness[t] * over + model.tendon_damping[t] * data.ten_velocity[t]


def wave_mean(a: np.ndarray, b: np.ndarray, f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The mean relative stiffness of the rectangular wave (hi where the cycle's fraction is below f, else lo) over
    the mesh angles from a to b (cycles, either order); the value at a where b = a."""
    def cum(x):
        return np.floor(x) * f + np.minimum(x - np.floor(x), f)
    d = b - a
    tiny = np.abs(d) < 1e-12
    share = np.where(tiny, (a - np.floor(a) < f).astype(float), (cum(b) - cum(a)) / np.where(tiny, 1.0, d))
    return lo + (hi - lo) * share


class _Terms(NamedTuple):
    """``MeshExcitation``'s arrays for the compiled ``_update``: per term its tendon, angle DOFs (qpos ia, ic; qvel
    va, vc) and weights (theta = wa q[ia] - wc q[ic] - lag + ahead (wa v[va] - wc v[vc])), mean stiffness, damping,
    dead band, stiffness law (kind 0 constant, 1 the rectangular wave (wf, wlo, whi), 2 harmonics hA, hB of hl),
    transmission error (eA, eB of el; ``te``: any), the gated (backlash) terms and their tendons' wrap entries."""

    tendon: np.ndarray
    ia: np.ndarray
    ic: np.ndarray
    va: np.ndarray
    vc: np.ndarray
    wa: np.ndarray
    wc: np.ndarray
    lag: np.ndarray
    k_mean: np.ndarray
    c: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    kind: np.ndarray
    wf: np.ndarray
    wlo: np.ndarray
    whi: np.ndarray
    hA: np.ndarray
    hB: np.ndarray
    hl: np.ndarray
    te: bool
    eA: np.ndarray
    eB: np.ndarray
    el: np.ndarray
    gated: np.ndarray
    wraps: np.ndarray
    wstart: np.ndarray
    wq: np.ndarray
    wv: np.ndarray
    lo_e: np.ndarray
    hi_e: np.ndarray


def _kernel_terms(ex: MeshExcitation) -> _Terms:
    """The compiled update's arrays of ``ex`` (copies, padded per term), its source arrays made read-only
    (``_KERNEL_SOURCES``: an edit from now on would not reach the kernel, so it raises)."""
    c, n = np.ascontiguousarray, len(ex.terms)
    e_rows = ex.e_rows.astype(np.int64)
    wave = np.zeros((n, 3))
    wave[ex.w_rows] = ex.w_tab
    hA = np.zeros((n, ex.hA.shape[1]))
    hB = np.zeros_like(hA)
    hA[ex.h_rows], hB[ex.h_rows] = ex.hA, ex.hB
    eA = np.zeros((n, ex.eA.shape[1]))
    eB = np.zeros_like(eA)
    eA[e_rows], eB[e_rows] = ex.eA, ex.eB
    kind = np.zeros(n, np.int64)
    kind[ex.w_rows], kind[ex.h_rows] = 1, 2
    k = _Terms(ex.tendon.astype(np.int64), ex.ia.astype(np.int64), ex.ic.astype(np.int64), ex.va.astype(np.int64),
               ex.vc.astype(np.int64), ex.wa.astype(float), ex.wc.astype(float), ex.lag.astype(float),
               ex.k_mean.astype(float), ex.c.astype(float), ex.lo.astype(float), ex.hi.astype(float), kind,
               c(wave[:, 0]), c(wave[:, 1]), c(wave[:, 2]), c(hA), c(hB), ex.h_l.astype(float), bool(e_rows.size),
               c(eA), c(eB), ex.e_l.astype(float), ex.gated.astype(np.int64), ex._wraps.astype(np.int64),
               ex._wstart.astype(np.int64), ex._wq.astype(np.int64), ex._wv.astype(np.int64), np.empty(n), np.empty(n))
    for name in _KERNEL_SOURCES:
        getattr(ex, name).setflags(write=False)
    return k


@numba.njit(cache=True)
def _wave_cover(a, b, f):
    """The share of the mesh angles between a and b (cycles, either order) whose fraction of a cycle is below f: a
    rectangular wave's share of its high level (``wave_mean``'s, per term), compiled for ``_update`` and the local
    forces' steps (``angle_follow._local_laws``)."""
    if abs(b - a) < 1e-12:
        return 1.0 if a - np.floor(a) < f else 0.0
    Fa = np.floor(a) * f + min(a - np.floor(a), f)
    Fb = np.floor(b) * f + min(b - np.floor(b), f)
    return (Fb - Fa) / (b - a)


@numba.njit(cache=True)
def _harmonic_sum(A, B, el, i, th):
    """sum_m A[i, m] cos(el[m] th) + B[i, m] sin(el[m] th): term i's harmonic stiffness variation or transmission error
    at the mesh angle th (cycles x 2 pi / el), compiled for ``_update`` and ``angle_follow._local_laws``."""
    s = 0.0
    for m in range(A.shape[1]):
        s += A[i, m] * np.cos(el[m] * th) + B[i, m] * np.sin(el[m] * th)
    return s


@numba.njit(cache=True)
def _update(T, qpos, qvel, ahead, span, wrap_prm, stiffness, damping, lengthspring):  # pragma: no cover (compiled)
    """``MeshExcitation.update``, compiled: the same formulas as ``angles``, ``stiffness``, ``wave_mean``,
    ``transmission_error`` and ``_gated_deflection`` term by term, written into the model's tendon arrays."""
    n = len(T.tendon)
    lo_e, hi_e = T.lo_e, T.hi_e  # the dead band with the transmission error (scratch held by the kernel's arrays)
    lo_e[:], hi_e[:] = T.lo, T.hi
    for i in range(n):
        th = T.wa[i] * qpos[T.ia[i]] - T.wc[i] * qpos[T.ic[i]] - T.lag[i]
        rate = T.wa[i] * qvel[T.va[i]] - T.wc[i] * qvel[T.vc[i]]
        th += ahead * rate
        k = T.k_mean[i]
        if T.kind[i] == 1:
            f = T.wf[i]
            if span > 0.0:
                share = _wave_cover(th - 0.5 * span * rate, th + 0.5 * span * rate, f)
                k = k * (T.wlo[i] + (T.whi[i] - T.wlo[i]) * share)
            else:
                k = k * (T.whi[i] if th - np.floor(th) < f else T.wlo[i])
        elif T.kind[i] == 2:
            k = k * (1.0 + _harmonic_sum(T.hA, T.hB, T.hl, i, th))
        stiffness[T.tendon[i]] = k
        if T.te:
            e = _harmonic_sum(T.eA, T.eB, T.el, i, th)
            lo_e[i], hi_e[i] = T.lo[i] + e, T.hi[i] + e
            lengthspring[T.tendon[i], 0] = lo_e[i]
            lengthspring[T.tendon[i], 1] = hi_e[i]
    nw = len(T.wraps)
    for j in range(len(T.gated)):
        g = T.gated[j]
        end = T.wstart[j + 1] if j + 1 < len(T.gated) else nw
        d = 0.0
        for w in range(T.wstart[j], end):
            d += wrap_prm[T.wraps[w]] * (qpos[T.wq[w]] + ahead * qvel[T.wv[w]])
        damping[T.tendon[g]] = T.c[g] * (1.0 if (d > hi_e[g] or d < lo_e[g]) else 0.0)


def contact_state(deflection: np.ndarray, band: np.ndarray) -> np.ndarray:
    """+1 where deflection > band high (drive flank), -1 where < band low (back flank), else 0; band (n, 2)."""
    deflection = np.asarray(deflection, float)
    return (deflection > band[..., 1]).astype(int) - (deflection < band[..., 0]).astype(int)


def contact_events(times, states, names) -> list[tuple[float, str, int, int]]:
    """(time, mesh, from, to) at every change of a mesh's contact state; ``states`` (nt, n) from
    :meth:`MeshExcitation.contact` per recorded sample, ``names`` (n,)."""
    s = np.asarray(states, int)
    out = []
    for k, j in zip(*np.nonzero(np.diff(s, axis=0))):
        out.append((float(times[k + 1]), names[j], int(s[k, j]), int(s[k + 1, j])))
    out.sort(key=lambda e: e[0])
    return out


def has_excitation(dt) -> bool:
    """Whether a drive train has an excited mesh (a varying stiffness, a transmission error, backlash) or a
    bearing with radial clearance: the runs that carry a ``MeshExcitation``."""
    meshes = [s.mesh for s in dt.parallel_stages] + [m for s in dt.planetary_stages for m in (s.sun_planet, s.ring_planet)]
    return (any(m.variation is not None or m.transmission_error is not None or m.backlash_um for m in meshes)
            or any(b.radial_clearance_um for b in dt.bearings))


def band_load(cdt, q: np.ndarray) -> np.ndarray | None:
    """The generalised force (nv,) that moves each loaded spring with a dead band [lo, hi] (the compiled
    ``tendon_lengthspring``) from the linear deflection L = C q of ``q`` to its band edge plus L: k edge C_t,
    edge = hi where L > 0, lo where L < 0 (the flank the load presses). Solving the linear statics again with
    it gives the state in contact with the dead bands (exact while no spring changes flank). None when the
    model has no dead band or no spring with one is loaded."""
    m = cdt.model
    band = m.tendon_lengthspring
    t = np.flatnonzero(band[:, 1] > band[:, 0])
    if not t.size:
        return None
    C = cdt.tendon_coefficients()[t]
    L = C @ q
    F = m.tendon_stiffness[t] * L
    loaded = np.abs(F) > 1e-9 * max(np.abs(F).max(), 1e-300)
    if not loaded.any():
        return None
    edge = np.where(L > 0, band[t, 1], band[t, 0]) * loaded
    return (m.tendon_stiffness[t] * edge) @ C
