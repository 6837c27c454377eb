"""A run's inputs as generalised forces: torques on spins, force and moment vectors at points, and the
applied generalised force as a function of time (`Loads`).

A force F (N) at a world point p of a body and a moment M (N m) act on the DOFs as
qfrc = Jp(p)^T F + Jr^T M, with MuJoCo's Jacobians (``mj_jac``) at the reference pose (qpos = 0: small
deflections). Every component's translations and tilts are joints in the ground frame ahead of its spin
(`mjdrive.mechanics.frames`), so for a point on a spinning component's axis the Jacobian does not depend
on the spin angle and the reference pose is exact up to the deflections; a point off the axis (its force
would make a torque that turns with the part), a planet (carried round by its carrier) and a flexible
(Craig-Bampton) body are refused.

OpenFAST's hub loads are the loads of its rotor on the shaft, with the rotor's inertia forces in them: a
hub-loaded rotor keeps only its polar inertia (`polar_only`, as armature on its spin) unless the case
asks for ``rotor_inertia: full``.

`Loads` is a few fixed directions b_k (nv,) times their signals, u(t) = sum_k s_k(t) b_k, plus the generator
and held-rotor torques, evaluated by the time loop one block of steps at a time: a long run on a large model
never holds an (n_steps, nv) array (15 s of the NREL 5 MW model at 17.5 us would be 1.7 GB).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from ..analysis.linear import mass_matrix
from ..analysis.steady import rigid_rotation
from ..description.case import LoadCase, signal_function
from ..mjcf.builder import CompiledDriveTrain

AXIS_TOL_M = 1e-6  # a point this far from a spinning component's axis counts as on it
NEGLIGIBLE = 1e-6  # the fraction of a hub-loaded rotor's mass and inertia kept on its body (``polar_only``)
RATE_STEP_S = 1e-4  # half the interval of the central difference that gives a prescribed rotor speed's rate


class Loads:
    """The applied generalised forces of a run as a function of time (the state-independent parts), evaluated
    block by block by the time loop (nothing is tabulated for the whole run): ``inputs`` (direction (nv,),
    signal function), the ``generator`` model, the ``flywheel`` of a speed-held rotor (or None), ``qvel0`` the
    initial spin, ``rotor_speed`` a held rotor's prescribed speed t -> rad/s (None: held at ``qvel0``)."""

    def __init__(self, cdt: CompiledDriveTrain, inputs, generator, flywheel, qvel0: np.ndarray, rotor_speed=None,
                 duration: float = np.inf):
        self.cdt, self.nv, self.generator, self.qvel0, self.rotor_speed = cdt, cdt.nv, generator, qvel0, rotor_speed
        self.duration = duration  # the run's end: the speed signal's rate is taken inside [0, duration]
        self.B = np.array([b for b, _ in inputs]).reshape(len(inputs), cdt.nv)
        self.fns = [fn for _, fn in inputs]
        self.gdof = generator.dof if generator is not None else None
        self.mode = self.rdof = None
        if flywheel is not None:
            self.mode = rigid_rotation(cdt, flywheel["component"])
            self.rdof = cdt.components[flywheel["component"]].dofs["spin"]
            self.J = float(self.mode @ mass_matrix(cdt) @ self.mode)  # the rigid rotation's inertia, flywheel included

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """(n, nv) at the times ``t`` (n,): the prescribed inputs, the generator torques that do not depend on
        the state (an induction machine's is added per step) and the torque of a speed-held rotor."""
        t = np.asarray(t, float)
        gen, gdof = self.generator, self.gdof
        S = np.column_stack([np.broadcast_to(np.asarray(fn(t), float), t.shape) for fn in self.fns]) if self.fns \
            else np.zeros((len(t), 0))
        u = S @ self.B
        if gdof is not None and not gen.speed_dependent:
            u[:, gdof] += gen.signal_torque(t) + gen.constant_torque()
        if self.mode is not None:
            u[:, self.rdof] += self._held_rotor_torque(u, t)
        return u

    def _held_rotor_torque(self, u: np.ndarray, t: np.ndarray) -> np.ndarray:
        """An ideal speed-held rotor: the torque (n,) that gives the rigid-body rotation the prescribed
        acceleration (zero when held, d(speed)/dt of a speed signal, the flywheel included) under the other
        loads and the generator's damper; the flywheel then takes only the elastic fluctuations."""
        mode, rdof, gdof, gen = self.mode, self.rdof, self.gdof, self.generator
        if self.rotor_speed is None:
            speed_gen, accel = (self.qvel0[gdof] if gdof is not None else 0.0), 0.0
        else:
            w = self.rotor_speed(t) / mode[rdof]  # the rigid coordinate (mode: unit spin of the rotor)
            lo = np.clip(t - RATE_STEP_S, 0.0, self.duration)  # the speed signal's rate by a central difference,
            hi = np.clip(t + RATE_STEP_S, 0.0, self.duration)  # one-sided at the run's ends
            hi = np.where(hi > lo, hi, lo + RATE_STEP_S)
            rate = (self.rotor_speed(hi) - self.rotor_speed(lo)) / (hi - lo)
            speed_gen = mode[gdof] * w if gdof is not None else 0.0
            accel = self.J * rate / mode[rdof]
        damper = gen.damper_torque(1.0) * speed_gen * mode[gdof] if gdof is not None else 0.0  # linear: -D w or 0
        return (accel - u @ mode - damper) / mode[rdof]


def spin_direction(cdt: CompiledDriveTrain, name: str, field: str) -> np.ndarray:
    """The unit generalised force of a torque on ``name``'s spin (nv,)."""
    if name not in cdt.components or "spin" not in cdt.components[name].dofs:
        raise ValueError(f"{field}: '{name}' is not a component with a spin DOF")
    e = np.zeros(cdt.nv)
    e[cdt.components[name].dofs["spin"]] = 1.0
    return e


def load_directions(cdt: CompiledDriveTrain, name: str, point=None, field: str = "loads") -> np.ndarray:
    """(6, nv): the generalised force of a unit force along world x, y, z at ``point`` (m, world; default
    the component's origin) and of a unit moment about x, y, z on component ``name``, at the reference pose."""
    if name not in cdt.components:
        raise ValueError(f"{field}.component: '{name}' is not a component of model '{cdt.name}'")
    comp = cdt.components[name]
    if comp.member == "planet":
        raise ValueError(f"{field}.component: '{name}' is a planet, carried round by its carrier; a load fixed in "
                         "the ground frame at the reference pose would not follow it")
    if name in cdt.flexible or comp.modal_dofs:
        raise ValueError(f"{field}.component: '{name}' is a flexible body; loads on its elastic coordinates are not "
                         "supported")
    m = cdt.model
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    mujoco.mj_forward(m, d)
    p = d.xpos[comp.body_id].copy() if point is None else np.asarray(point, float)
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jp, jr, p, comp.body_id)
    spin = comp.dofs.get("spin")
    if spin is not None and np.linalg.norm(jp[:, spin]) > AXIS_TOL_M:
        raise ValueError(f"{field}.point: {p.tolist()} is {np.linalg.norm(jp[:, spin]):.4g} m off the spin axis of "
                         f"'{name}'; a load must act on the axis of a turning component")
    return np.vstack([jp, jr])


def polar_only(data: dict, component) -> None:
    """Make ``component`` (a description Component) of the model dump ``data`` carry a negligible mass and
    inertia (NEGLIGIBLE of its own); `add_polar_armature` puts the rest of its polar inertia back on its
    spin as joint armature: a polar inertia on a fixed axis, no tilt inertia, no mass."""
    mass, inertia, _ = component.mass_properties()
    entry = next(c for c in data["components"] if c["name"] == component.name)
    entry.update(mass=NEGLIGIBLE * mass, inertia={"polar": NEGLIGIBLE * float(inertia[2, 2]),
                                                  "transverse": NEGLIGIBLE * 0.5 * float(inertia[0, 0] + inertia[1, 1])})


def add_polar_armature(cdt: CompiledDriveTrain, component, field: str = "hub_loads.component") -> None:
    """The polar inertia `polar_only` took from ``component`` back, as armature on its spin."""
    spin = cdt.components[component.name].dofs.get("spin")
    if spin is None:
        raise ValueError(f"{field}: '{component.name}' has no spin DOF for its polar inertia")
    cdt.model.dof_armature[spin] += (1.0 - NEGLIGIBLE) * float(component.mass_properties()[1][2, 2])


def case_inputs(cdt: CompiledDriveTrain, case: LoadCase, resolve: Callable[[str, str], str], rotor: str | None,
                case_dir: Path) -> list[tuple[np.ndarray, Callable]]:
    """(direction (nv,), signal function t -> (n,)) of every prescribed input: the case's torques, the rotor
    torque, the force/moment loads and the hub loads. ``resolve(name, field)`` maps a drive alias."""
    out = []
    for k, inp in enumerate(case.inputs):
        name = resolve(inp.component, f"inputs[{k}].component")
        out.append((spin_direction(cdt, name, f"inputs[{k}].component"),
                    signal_function(inp.torque, case_dir, field=f"inputs[{k}].torque")))
    rot = case.rotor
    if rot is not None and rot.torque is not None:
        out.append((spin_direction(cdt, rotor, "rotor.component"),
                    signal_function(rot.torque, case_dir, field="rotor.torque")))
    for k, ld in enumerate(case.loads):
        G = load_directions(cdt, resolve(ld.component, f"loads[{k}].component"), ld.point, f"loads[{k}]")
        for j, (what, unit) in enumerate((("force", "N"), ("moment", "N-m"))):
            for i, sig in enumerate(getattr(ld, what) or ()):
                if sig is not None:
                    out.append((G[3 * j + i], signal_function(sig, case_dir, unit=unit, field=f"loads[{k}].{what}[{i}]")))
    hub = case.hub_loads
    if hub is not None:
        G = load_directions(cdt, resolve(hub.component, "hub_loads.component"), hub.point, "hub_loads")
        fns, _ = hub.functions(case_dir)
        out += [(G[i], fn) for i, fn in enumerate(fns) if fn is not None]
    return out


__all__ = ["Loads", "add_polar_armature", "case_inputs", "load_directions", "polar_only", "spin_direction"]
