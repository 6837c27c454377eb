"""The time loop of a run: the steps in a thin Python loop around ``mj_step`` (``core.CoreStepper`` or MuJoCo's
integrator), the recording from the state buffer block by block.

Per output sample only the state is kept (positions, velocities, the velocities one step before and after
it); per block of samples (about ``BLOCK_STEPS`` steps) the channels are evaluated at once from the
recorder's maps (``block.BlockRecorder``), the accelerations are the central difference of the buffered
velocities (v_{k+1} - v_{k-1}) / 2h (for the midpoint rule: the mean of its two midpoint accelerations,
second order), the energy balance and the finite check run on every sample of the block, and the progress
callback is called. Ctrl-C (KeyboardInterrupt) keeps every completed sample; the last one then takes a
one-sided acceleration (v_k - v_{k-1}) / h.

The applied loads are evaluated per block (nothing is tabulated for the whole run): `inputs.Loads` (the case's
prescribed inputs, the state-independent generator torque and the torque of a speed-held rotor).
"""

from __future__ import annotations

import tempfile

import mujoco
import numpy as np

from ..analysis.steady import at_pose, quasi_static_state
from ..analysis.energies import kinetic_energies
from ..analysis.linear import analytic_matrices, computed_mass
from ..analysis.loaded import gravity_load
from ..mjcf.nonlinear_bearings import bearing_laws
from .block import BlockRecorder
from .core import disable_unused
from ..analysis.energies import most_strained
from .excitation import MeshExcitation, band_load, has_excitation
from .inputs import Loads
from .limits import excessive_loads
from .recorder import make_recorder
from .schemes import RunContext

BLOCK_STEPS = 4000  # steps per recording block (about 20 ms of CPU)
IN_MEMORY_BYTES = 64 * 2**20  # a sample buffer larger than this is a memory-mapped temporary file
REFRESH_ANGLE_RAD = 2e-4  # the angle a carrier (or a spinning flexible body) may turn between coefficient refreshes


class TimeLoop:
    """The integration of a prepared run (``run.Prepared``): samples 0..n_out of positions ``Q`` and channels
    ``Y``; ``force(k)``: the external generalised force at sample k (quasi-static references). ``drive_train``:
    the description the model was built from; with excited meshes (a varying stiffness, a transmission error,
    backlash) or bearing clearances the run carries their ``MeshExcitation`` (``ex``; else None), updated
    before every step at the step's load time (``load_shift``)."""

    def __init__(self, p, refresh_every: int, drive_train=None):
        self.p, self.cdt, self.m, self.case = p, p.cdt, p.cdt.model, p.case
        m, case, step = self.m, p.case, p.step
        # MuJoCo's converged stepping as the run itself: refreshed at every step, as the shadow windows it stands for
        self.refresh_every, self.h = (1 if step.reference_run else refresh_every), step.dt
        self.n_out = int(round(case.duration * case.output_rate_hz))
        self.sub = int(round((1.0 / case.output_rate_hz) / step.dt))
        self.times = np.arange(self.n_out + 1) / case.output_rate_hz
        self.gen = p.generator
        self.gdof = self.gen.dof if self.gen is not None else None
        self.torques = GeneratorTorques(self.gen, m.nv)
        self.loads = Loads(p.cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, case.duration)
        self.d = mujoco.MjData(m)
        self.ex = MeshExcitation(p.cdt, drive_train) if drive_train is not None and has_excitation(drive_train) else None
        self.rec = make_recorder(self.cdt, self.gen.component if self.gen is not None else None)
        self.brec = BlockRecorder(self.cdt, self.rec, self.ex)
        self.Y = sample_buffer((self.n_out + 1, len(self.rec.names)))
        self.Q = sample_buffer((self.n_out + 1, m.nq))
        self.V = sample_buffer((self.n_out + 1, m.nv))  # the velocities: where a shadow window starts (``verify``)
        self.rotating = self.cdt.has_rotating_coefficients()
        self.angle_dofs = self.cdt.turning_angles() if self.rotating else None
        self.flags = disable_unused(m)
        # loads at the scheme's load time (``Scheme.load_fraction``): the core's; for MuJoCo's integrators (load
        # constant over a step) the step's middle, the midpoint rule of the step's impulse (the step's start would be
        # first order); the linear maps hold the loads linear between steps: taken at the steps
        self.scheme = step.scheme
        self.load_shift = self.scheme.load_fraction * self.h
        before = (self.ex.hook(self.load_shift, self.h) if self.ex is not None and len(self.ex)  # k, e at the load time
                  else None)
        self.torque = self.torques.step
        self.stepper = self.scheme.stepper(RunContext(
            p.cdt, self.d, self.h, refresh=self.cdt.refresh if self.rotating else None, before_step=before,
            spinning=bool(np.any(p.qvel0)), torque=self.torque, equations=step.linear_model, gears=self.ex))
        self.e0 = self.work = 0.0
        self._carry = None  # the last sample of a block (q, v, v one step before, acceleration or None, constraint)

    # ---- start
    def start(self) -> None:
        """The initial state (``initial_state`` at t = 0), its sample and the energy the drive train holds."""
        m, d = self.m, self.d
        if self.ex is not None:  # the excited meshes' k and e at the start's angles (the rigid pose), then the statics
            d.qpos[:], d.qvel[:] = 0.0, 0.0
            self.ex.update(m, d, 0.0)
        d.qpos[:], d.qvel[:] = initial_state(self.cdt, self.gen, self.p.qvel0, self.loads, 0.0)
        if self.rotating:
            self.cdt.refresh(d)
        d.qfrc_applied[:] = self.loads(np.zeros(1))[0]  # the loads at t = 0 (the first sample's acceleration)
        if self.torque is not None:
            d.qfrc_applied[:] += self.torque(0, d.qvel)
        integ, m.opt.integrator = m.opt.integrator, mujoco.mjtIntegrator.mjINT_EULER
        with bearing_laws(self.cdt):
            mujoco.mj_forward(m, d)  # the continuous acceleration of the first sample
            m.opt.integrator = integ
            self.M = computed_mass(m, d)
            acc, con = self.stepper.start(d)  # the first sample's acceleration and tie forces (the linear map's: its own)
        self._speeds = np.zeros(self.n_out + 1)
        self._carry = (d.qpos.copy(), d.qvel.copy(), None, acc, con)
        self._f_prev, self._q_prev = None, None
        self.e0 = float(self.brec.elastic_energy(d.qpos[None, :], self._pose(d.qpos[None, :]))[0]
                        + kinetic_energies(self.M, d.qvel[None, :])[0])

    def _pose(self, Q: np.ndarray) -> np.ndarray | None:
        """Where the channel maps take their carrier-dependent entries: the linear map's frozen pose (else Q)."""
        return self.stepper.pose(Q)

    def refresh_interval(self, qvel=None) -> int:  # steps between coefficient refreshes at the speeds qvel
        if not self.rotating:
            return self.refresh_every
        rate = float(np.abs((self.d.qvel if qvel is None else qvel)[self.angle_dofs]).max())
        return max(1, min(self.refresh_every, int(REFRESH_ANGLE_RAD / max(rate * self.h, 1e-300))))

    # ---- the steps
    def _advance(self, k0: int, nb: int, stop_after_s, buf: dict) -> int:
        """Step samples k0 .. k0 + nb - 1 into rows 1.. of ``buf``; the number of rows filled (all of them
        unless the state blew up; an interrupt leaves ``buf['n']`` at the rows completed). ``stop_after_s``: an
        interrupt after the first sample at or past it (tests of the partial-file guarantee)."""
        stop = None
        if stop_after_s is not None:
            past = np.flatnonzero(self.times[k0:k0 + nb] >= stop_after_s)
            stop = int(past[0]) + 1 if len(past) else None
        blown = self.stepper.block(buf, self.times[k0 - 1], nb, self.sub, self.loads,
                                   refresh_every=self.refresh_interval(), stop=stop)
        if blown:
            return buf["n"]
        if stop is not None:
            raise KeyboardInterrupt
        return nb

    def integrate(self, progress=None, stop_after_s: float | None = None) -> tuple[str, str, int]:
        """(status, message, last sample kept): the samples 1..n_out, stopping at a blow-up or an interrupt. The
        rolling bearings' laws act in every step (``bearing_laws``), uninstalled however the loop ends."""
        try:
            with bearing_laws(self.cdt):
                return self._integrate(progress, stop_after_s)
        finally:
            if self.ex is not None:  # the mean stiffness, damping and bands back for what reads the model after
                self.ex.restore()

    def _integrate(self, progress, stop_after_s) -> tuple[str, str, int]:
        per_block = max(1, BLOCK_STEPS // self.sub)
        k, k_done, status, message = 1, 0, "completed", ""
        try:
            while k <= self.n_out:
                nb = min(per_block, self.n_out - k + 1)
                buf, stopped = block_buffer(self._carry, nb, self.m, self.stepper.exact_accelerations), True
                buf["n"] = 0
                try:
                    filled = self._advance(k, nb, stop_after_s, buf)
                    stopped = filled < nb
                finally:
                    filled = buf["n"]
                    final = stopped or k + filled - 1 == self.n_out
                    status, message, k_done = self._record(k, buf, filled, final=final)
                if status != "completed":
                    return status, message, k_done
                if progress is not None:
                    progress(self.times[k_done], self.case.duration)
                k += nb
        except KeyboardInterrupt:
            return "interrupted", f"interrupted at t = {self.times[k_done]:.6g} s", k_done
        return status, message, k_done

    # ---- recording
    def _record(self, k: int, buf: dict, m: int, *, final: bool) -> tuple[str, str, int]:
        """Evaluate the carried sample k - 1 and the ``m`` new rows of ``buf`` (samples k ...; the last one is
        carried to the next block unless ``final``): accelerations, checks, channels. (status, message, last
        sample kept)."""
        Q, V, Vpre = (buf[key][:m + 1] for key in ("Q", "V", "Vpre"))
        C = buf["C"][:m + 1] if buf["C"] is not None else None
        A = block_accelerations(buf, m, self.h)
        n = m + 1 if final or m == 0 else m
        if m and not final:
            self._carry = (Q[m].copy(), V[m].copy(), Vpre[m].copy(), A[m].copy() if "A" in buf else None,
                           None if C is None else C[m].copy())
        ks = np.arange(k - 1, k - 1 + n)
        ok = np.isfinite(Q[:n]).all(axis=1) & np.isfinite(V[:n]).all(axis=1)
        if not ok.all():
            j = int(np.argmin(ok))
            self._store(ks[:j], Q[:j], V[:j], A[:j], None if C is None else C[:j])
            finite = np.isfinite(V[j]) & (np.abs(V[j]) < 1e10)
            bad = int(np.flatnonzero(~finite)[0]) if not finite.all() else int(np.argmax(np.abs(A[j])))
            return "unstable", (f"NaN/Inf at t = {self.times[ks[j]]:.6g} s in DOF '{self.cdt.dof_labels[bad]}'; "
                                f"{self._advice(ks[:j + 1])}"), int(ks[j] - 1)
        msg = self._energy(ks, Q[:n], V[:n])
        if msg is not None:
            j, text = msg
            self._store(ks[:j + 1], Q[:j + 1], V[:j + 1], A[:j + 1], None if C is None else C[:j + 1])
            return "unstable", text, int(ks[j])
        self._store(ks, Q[:n], V[:n], A[:n], None if C is None else C[:n])
        self.M = computed_mass(self.m, self.d)
        return "completed", "", int(ks[-1])

    def _store(self, ks, Q, V, A, C) -> None:
        if not len(ks):
            return
        t = self.times[ks]
        self.Y[ks] = self.brec.values(Q, V, A, self.torques.at_samples(t, V), C, pose=self._pose(Q))
        self.Q[ks] = Q
        self.V[ks] = V
        if self.gdof is not None:
            self._speeds[ks] = V[:, self.gdof]

    def _energy(self, ks, Q, V):
        """(index, message) of the first sample holding more energy than the loads can have put in, else None."""
        F = self.torques.added(self.loads(self.times[ks]), V)
        Fp = np.vstack([F[:1] if self._f_prev is None else self._f_prev[None], F])
        Qp = np.vstack([Q[:1] if self._q_prev is None else self._q_prev[None], Q])
        # work of the loads over each sample interval (f . dq); energy can flow in and back out (a grid fault),
        # so the bound is the gross energy put in, not the net work
        dW = np.maximum(0.5 * np.einsum("ni,ni->n", Fp[:-1] + Fp[1:], Qp[1:] - Qp[:-1]), 0.0)
        W = self.work + np.cumsum(dW)
        E = self.brec.elastic_energy(Q, self._pose(Q)) + kinetic_energies(self.M, V)
        over = (E > self.case.stop_on_energy_factor * (self.e0 + W) + 1e-9) & (ks > 1)
        self._f_prev, self._q_prev, self.work = F[-1], Q[-1], float(W[-1])
        if not over.any():
            return None
        j = int(np.argmax(over))
        return j, (f"energy blow-up at t = {self.times[ks[j]]:.6g} s: {E[j]:.3g} J held, at most "
                   f"{self.e0 + W[j]:.3g} J put in; largest strain in '{named(self.cdt, most_strained(self.cdt, self.d))}'; "
                   f"{self._advice(ks[:j + 1])}")

    def _advice(self, ks) -> str:
        """The end of a blow-up message: the loads when they alone are beyond simulation (`limits`), else a
        smaller time step."""
        why = excessive_loads(self.M, self.loads(self.times[ks]), self.times[ks], self.cdt.dof_labels)
        return why if why is not None else f"try a time step of {self.h / 2:.3g} s"

    def force(self, k: int) -> np.ndarray:
        """The external generalised force at sample k: the loads, the generator's speed torque and damper."""
        f = self.loads(self.times[k:k + 1])[0]
        if self.gdof is not None:
            f[self.gdof] += self.torques.at_speed(self._speeds[k])
        return f


class GeneratorTorques:
    """The generator's torques in a run (``gen``: a ``generators.GeneratorModel`` or None): ``step(j, qvel)`` the
    speed-dependent torque the steppers add at every step (None when it does not depend on the speed), and at the
    recorded samples its torque, its generalised force in the energy balance and the quasi-static references."""

    def __init__(self, gen, nv: int):
        self.gen, self.dof = gen, (gen.dof if gen is not None else None)
        self._f = np.zeros(nv)
        self.step = self._speed_torque if self.dof is not None and gen.speed_dependent else None

    def _speed_torque(self, j: int, qvel) -> np.ndarray:
        """The induction machine's torque at step j as a generalised force (one buffer, no per-step allocation:
        the steppers add it to qfrc_applied at once)."""
        f = self._f
        f[self.dof] = self.gen.speed_torque(qvel[self.dof])
        return f

    def at_samples(self, t: np.ndarray, V: np.ndarray) -> np.ndarray:
        """(n,) the generator torque at the samples, its joint damper included (zero without a generator DOF)."""
        if self.dof is None:
            return np.zeros(len(t))
        g, w = self.gen, V[:, self.dof]
        sig = g.signal_torque(t)
        if not g.speed_dependent:  # signal + constant torque (vectorised) + the damper
            return sig + g.constant_torque() + self._damper(w)
        return np.array([g.step_torque(s, x) + g.damper_torque(x) for s, x in zip(sig, w)])

    def _damper(self, w: np.ndarray) -> np.ndarray:
        """The generator's joint-damper torque at the speeds ``w`` (every generator type's is linear: -D w or 0)."""
        return self.gen.damper_torque(1.0) * w

    def added(self, F: np.ndarray, V: np.ndarray) -> np.ndarray:
        """The loads ``F`` (n, nv) at the samples with the damper's and the speed-dependent torque added (in place)."""
        if self.dof is not None:
            w = V[:, self.dof]
            F[:, self.dof] += self._damper(w)
            if self.gen.speed_dependent:
                F[:, self.dof] += [self.gen.speed_torque(x) for x in w]
        return F

    def at_speed(self, w: float) -> float:
        """The speed-dependent torque and the damper's at the generator speed ``w``."""
        return (self.gen.speed_torque(w) if self.gen.speed_dependent else 0.0) + self.gen.damper_torque(w)


def block_accelerations(buf: dict, m: int, h: float) -> np.ndarray:
    """(m + 1, nv) the accelerations of rows 0..m of a block's buffer (``block_buffer``): a scheme's exact ones
    (``buf["A"]``) or the central difference of the buffered velocities (v_{k+1} - v_{k-1}) / 2h, the last row one-sided
    (a carried row gets its central value next block); row 0 the carried sample's when known; one-sided wherever the
    central difference is not finite (before a blow-up)."""
    V, Vpre, Vfirst = (buf[key][:m + 1] for key in ("V", "Vpre", "Vfirst"))
    if "A" in buf:  # the linear map's exact accelerations
        A = buf["A"][:m + 1].copy()
    else:
        A = np.empty_like(V)
        A[:m] = (Vfirst[1:] - Vpre[:-1]) / (2 * h)  # central: (v_{k+1} - v_{k-1}) / 2h
        A[m] = (V[m] - Vpre[m]) / h
    if buf["A0"] is not None:
        A[0] = buf["A0"]
    bad = ~np.isfinite(A).all(axis=1)
    A[bad] = ((V - Vpre) / h)[bad]
    return A


def block_buffer(carry, nb: int, m, exact: bool) -> dict:
    """A block's state buffer: row 0 the carried sample ``carry`` (q, v, v one step before, acceleration or None,
    constraint forces or None), rows 1..nb the new ones (q, v, v one step before the sample, v one step after the
    previous sample, the accelerations when the stepper gives ``exact`` ones, the constraint forces of a model with
    ties)."""
    nv = m.nv
    buf = {key: np.empty((nb + 1, nv)) for key in ("Q", "V", "Vpre", "Vfirst") + (("A",) if exact else ())}
    buf["C"] = np.empty((nb + 1, nv)) if m.neq else None
    cq, cv, cvpre, cacc, ccon = carry
    buf["Q"][0], buf["V"][0] = cq, cv
    buf["Vpre"][0] = cvpre if cvpre is not None else cv
    buf["A0"] = cacc
    if ccon is not None:
        buf["C"][0] = ccon
    return buf


def sample_buffer(shape: tuple[int, int]) -> np.ndarray:
    """A (samples, columns) float buffer for a run's recorded samples, NaN until written: in memory up to
    ``IN_MEMORY_BYTES``, else a memory-mapped anonymous temporary file (gone when the array is), so a long
    run's resident memory does not grow with its duration (600 s of the NREL model at 250 Hz: 0.7 GB of
    channels). The rows a run never reaches are never read (the run keeps samples 0..k_done)."""
    if 8 * shape[0] * shape[1] <= IN_MEMORY_BYTES:
        return np.full(shape, np.nan)
    return np.memmap(tempfile.TemporaryFile(prefix="mjdrive-samples-"), dtype=float, mode="w+", shape=shape)


def named(cdt, element: str) -> str:
    """An element with the components it joins, e.g. ``s1_sun_planet1 (sun/s1_planet1)``."""
    return f"{element} ({'/'.join(c for c in cdt.elements[element].components if c)})"


def initial_state(cdt, gen, qvel0: np.ndarray, loads: Loads, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) of a run started at ``t``: the rigid spin ``qvel0`` deflected by the loads at t (inertia
    relief, centrifugal loads), the generator ``gen``'s speed torque and damper at that speed included; a
    loaded spring with a dead band sits at its band edge plus the linear deflection (``band_load``). Where no dead
    band is loaded the state is then balanced on MuJoCo's own forces (``_balanced``), which also takes a mesh's
    transmission error into the start (the statics leave it out); a loaded dead band keeps the statics' start."""
    f0 = loads(np.array([t]))[0]
    if gen is not None and gen.dof is not None:
        f0[gen.dof] += gen.speed_torque(qvel0[gen.dof]) + gen.damper_torque(qvel0[gen.dof])
    qv = qvel0 if np.any(qvel0) else None
    if qv is None and np.any(cdt.model.opt.gravity):  # at rest no bias is evaluated: the weight added here
        f0 = f0 + gravity_load(cdt)
    with at_pose(cdt):  # the coefficients of the zero pose, not those a probe or run left in the model
        q = quasi_static_state(cdt, f0, qvel=qv)
        extra = band_load(cdt, q)  # dead bands (backlash, clearance): the loaded flank's offset, then solve again
        if extra is not None:
            f0 = f0 + extra
            q = quasi_static_state(cdt, f0, qvel=qv)
        if cdt.nonlinear_bearings is not None:
            q = _with_bearing_laws(cdt, f0, q, qv)
    if extra is None:  # no loaded dead band: its offset force would be the statics' band_load, not a Newton step's
        q = _balanced(cdt, gen, qvel0, loads, t, q)
    return q, qvel0.copy()


POLISH_ITERATIONS = 3  # Newton steps of the start state on MuJoCo's own forces (``_balanced``)


def _balanced(cdt, gen, qvel0: np.ndarray, loads: Loads, t: float, q: np.ndarray) -> np.ndarray:
    """``q`` corrected by Newton steps on MuJoCo's own equations: the out-of-balance force r = M qacc of
    ``mj_forward`` at (q, ``qvel0``) under the loads at ``t`` (the generator's speed torque as the steppers add it;
    the rolling bearings' laws installed), the carrier-dependent coefficients refreshed at q as the run and its shadow
    windows take them; each step the quasi-static deflection under r (its rigid-body part relieved,
    ``quasi_static_state``; on the rolling bearings' laws' tangent where the model has them, as
    ``_with_bearing_laws``), taken while it shrinks: a step whose successor is no smaller is taken back.

    Why: the statics take the coefficients of the zero pose (``at_pose``); the run starts at the deflected pose, where
    the planetary meshes' lines of action have turned with the carriers' twist: NREL 5 MW at rated (12.1 rpm) was
    550 N out of balance at the ls ring and sun (4e-6 N after the Newton steps), which rang the modes above the band
    from t = 0 (ring2_bolts at 710 Hz, 300 N) in MuJoCo's stepping and in every scheme's; a scheme's phase error on
    that ring, sampled at 250 Hz, folds into the band (docs/transient.md, "The start's balance"). The velocity stays
    the rigid spin: the steady motion's (the balanced state's rate as the drive train turns, differenced at turned
    poses) was tried and not taken: it left MuJoCo accelerating 0.064 where this state is at rest to 6e-9, and every
    linear map's response probe then read 0.159."""
    m = cdt.model
    d = mujoco.MjData(m)
    f = loads(np.array([t]))[0]
    speed_torque = GeneratorTorques(gen, m.nv).step  # as the steppers add it (None: not speed-dependent)
    if speed_torque is not None:
        f += speed_torque(0, qvel0)
    nl = cdt.nonlinear_bearings
    last, step, rigid = float("inf"), None, []  # the rigid basis found at the first pose, reused (a turned pose's)
    with at_pose(cdt), bearing_laws(cdt):  # the caller's coefficients restored on leaving
        integ, m.opt.integrator = m.opt.integrator, mujoco.mjtIntegrator.mjINT_EULER
        try:
            for i in range(POLISH_ITERATIONS + 1):  # the last evaluation only judges the last step
                d.qpos[:], d.qvel[:] = q, qvel0
                if cdt.has_rotating_coefficients():
                    cdt.refresh(d)
                d.qfrc_applied[:] = f
                mujoco.mj_forward(m, d)
                K = None
                if nl is not None:  # the laws' tangent at q, as the laws' own start (``_with_bearing_laws``)
                    K = analytic_matrices(cdt)[0] - nl.compiled_tangent() + nl.tangent(q)
                dq = quasi_static_state(cdt, computed_mass(m, d) @ d.qacc, K=K, rigid=rigid)
                size = float(np.abs(dq).max(initial=0.0))
                if not np.all(np.isfinite(dq)) or not size < last:
                    if step is not None:  # the last step left no less out of balance: taken back
                        q = q - step
                    break
                if i == POLISH_ITERATIONS:
                    break
                q, last, step = q + dq, size, dq
        finally:
            m.opt.integrator = integ
    return q


BEARING_STATE_ITERATIONS = 50  # Newton iterations of a start state with the rolling bearings' laws
BEARING_STATE_RTOL = 1e-8  # ... to this share of the bearings' largest relative motion
BEARING_STATE_FLOOR = 1e-6  # ... or, where the solves' rounding stops it, to this share (the NREL rolling model: 2e-7)


def _with_bearing_laws(cdt, f0: np.ndarray, q: np.ndarray, qv) -> np.ndarray:
    """The start state with the rolling bearings' own laws (``cdt.nonlinear_bearings``): K q - c(q) = f0, c the
    passive forces' correction (`mjcf.nonlinear_bearings`: what the compiled tangents lack of the laws), by Newton's
    method from the compiled model's state ``q``, each step the quasi-static solve (inertia relief, the spin's bias)
    on the stiffness with the laws' tangent at the iterate, K + K_laws(q) - K_t, until the bearings' relative motions
    change by BEARING_STATE_RTOL of the largest (or stop changing below BEARING_STATE_FLOOR of it). ValueError when
    they do not."""
    nl = cdt.nonlinear_bearings
    K = analytic_matrices(cdt)[0]
    K0 = K - nl.compiled_tangent()
    R = np.vstack(list(nl.rows.values()))
    change, last = float("nan"), float("inf")
    for _ in range(BEARING_STATE_ITERATIONS):
        Kq = nl.tangent(q)
        q_new = quasi_static_state(cdt, f0 + nl.correction(q) + (Kq + K0 - K) @ (q - nl.qpos0), qvel=qv, K=K0 + Kq)
        if not np.all(np.isfinite(q_new)):
            break
        scale = max(float(np.abs(R @ (q_new - nl.qpos0)).max()), 1e-300)
        change = float(np.abs(R @ (q_new - q)).max()) / scale
        q = q_new
        if change <= BEARING_STATE_RTOL or (change <= BEARING_STATE_FLOOR and change >= 0.5 * last):
            return q
        last = change
    raise ValueError(f"initial state: the rolling bearings' laws found no quasi-static start within "
                     f"{BEARING_STATE_ITERATIONS} Newton iterations (last relative change of the bearings' motions "
                     f"{change:.3g})")


def response_window(loads: Loads, duration: float, bandwidth_hz: float) -> tuple[float, float]:
    """(t0, length) of the response probe: where the loads change fastest (sampled at 20001 instants), from a
    tenth of the window before it, max(20 ms, 10 / bandwidth) long (at most the run)."""
    length = min(max(0.02, 10.0 / bandwidth_hz), duration)
    t = np.linspace(0.0, duration, 20001)
    rate = np.abs(np.diff(loads(t), axis=0)).sum(axis=1)
    t_peak = float(t[int(np.argmax(rate))]) if np.any(rate > 1e-12 * max(np.abs(rate).max(), 1e-300)) else 0.0
    t0 = min(max(0.0, t_peak - 0.1 * length), max(duration - length, 0.0))
    return t0, length
