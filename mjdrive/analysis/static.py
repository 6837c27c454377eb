"""Static analysis: K u = f under a drive torque with the output held (seed section 5.5, table 6.2).

Flexibility shares are a partition of the strain energy. For one load case U = 1/2 T theta_in is
exactly the sum of the element energies, and each class's energy share is its share of the
input-side torsional compliance. Stiffening one class at a time (the other way the seed's
table 6.2 could be read) gives shares that do not add up to 100 %, because the load paths
redistribute; the partition is additive and needs a single solve.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .sharing import load_sharing_factor, sun_planet_meshes
from ..mjcf import REGISTRY, CompiledDriveTrain
from .energies import element_energies
from .linear import LinearModel, held_null_space, linearise
from .steady import rigid_rotation


@dataclass(frozen=True)
class StaticResult:
    torque_Nm: float
    input: str
    fixed: str
    input_rotation_rad: float
    speed_ratio: float  # output speed / input speed of the unloaded kinematics
    stiffness_input_side: float  # N m/rad
    stiffness_output_side: float
    bearings: dict[str, dict[str, float]]
    meshes: dict[str, dict[str, float]]
    element_energy_J: dict[str, float]
    flexibility_share: dict[str, float]
    displacement: np.ndarray = field(repr=False)
    warnings: tuple[str, ...] = ()
    # planetary stage -> K_gamma = N max F_i / sum F_i over its sun-planet mesh forces (with the pin errors)
    load_sharing: dict[str, float] = field(default_factory=dict)
    pin_errors_m: dict[str, tuple[float, float]] = field(default_factory=dict)  # planet -> (radial, tangential)

    def to_dict(self) -> dict:
        return {
            "torque_Nm": self.torque_Nm,
            "input": self.input,
            "fixed": self.fixed,
            "torsional_stiffness_Nm_per_rad": {"input_side": self.stiffness_input_side,
                                               "output_side": self.stiffness_output_side},
            "input_rotation_rad": self.input_rotation_rad,
            "speed_ratio": self.speed_ratio,
            "bearings": self.bearings,
            "meshes": self.meshes,
            "flexibility_share": self.flexibility_share,
            "load_sharing_factor": self.load_sharing,
            "pin_errors_um": {p: [1e6 * e[0], 1e6 * e[1]] for p, e in self.pin_errors_m.items()},
            "element_strain_energy_J": self.element_energy_J,
            "warnings": list(self.warnings),
        }


def _spin(cdt: CompiledDriveTrain, name: str, field: str) -> int:
    if name not in cdt.components:
        raise ValueError(f"{field}: '{name}' is not a component of model '{cdt.name}'")
    dof = cdt.components[name].dofs.get("spin")
    if dof is None:
        raise ValueError(f"{field}: '{name}' has no spin DOF (held or fixed)")
    return dof


def static_stiffness(cdt: CompiledDriveTrain, *, torque: float, input: str | None = None, fix: str | None = None,
                     linear: LinearModel | None = None,
                     pin_errors: dict[str, tuple[float, float]] | None = None) -> StaticResult:
    """Apply ``torque`` (N m) to the spin of ``input``, hold the spin of ``fix``; defaults: the model's drive.

    ``pin_errors``: planet -> (radial, tangential) position error of its carrier pin (m, carrier frame). They
    change the element loads and each stage's load-sharing factor (`load_sharing`), not the stiffness (the
    deflection they add is solved apart and superposed: the model is linear)."""
    if input is None or fix is None:
        if cdt.drive is None:
            raise ValueError("--input/--fix: the model names no 'drive' input and output; give both")
        input = input or cdt.drive[0]
        fix = fix or cdt.drive[1]
    if input == fix:
        raise ValueError("--fix: the held component must differ from the input")
    i_in, i_fix = _spin(cdt, input, "--input"), _spin(cdt, fix, "--fix")
    lin = linear if linear is not None else linearise(cdt)
    K = lin.K_analytic
    T = lin.T @ held_null_space(lin.T, [i_fix])
    f = np.zeros(cdt.nv)
    f[i_in] = torque
    Kr = T.T @ K @ T
    warnings = []
    w = scipy.linalg.eigvalsh(Kr)
    if w.min() <= 1e-11 * w.max():
        warnings.append("the held model still has a rigid-body mode; the minimum-norm deflection is reported")
    u = T @ scipy.linalg.lstsq(Kr, T.T @ f, cond=1e-11)[0]
    theta = float(u[i_in])
    try:
        mode = rigid_rotation(cdt, input)
        ratio = float(mode[i_fix])
    except ValueError:
        ratio = float("nan")
    k_in = torque / theta if theta else float("inf")
    k_out = k_in / ratio**2 if ratio and np.isfinite(ratio) else float("nan")

    energy = {name: float(en) for name, en in element_energies(cdt, u).items()}
    errors = dict(pin_errors or {})
    u_e = T @ scipy.linalg.lstsq(Kr, T.T @ pin_error_load(cdt, errors), cond=1e-11)[0] if errors else 0.0 * u
    meshes, bearings = _element_loads(cdt, u + u_e)
    total = sum(energy.values())
    share = {"mesh": 0.0, "bearing": 0.0, "component": 0.0}
    for name, en in energy.items():
        share[REGISTRY[cdt.elements[name].kind].flexibility_class] += en / total if total > 0 else 0.0
    work = 0.5 * torque * theta
    if total > 0 and abs(work - total) > 1e-6 * abs(work):
        warnings.append(f"strain energy {total:.6g} J differs from the input work {work:.6g} J")
    return StaticResult(torque, input, fix, theta, ratio, k_in, k_out, bearings, meshes, energy, share, u,
                        tuple(warnings), load_sharing(cdt, meshes), errors)


def pin_error_load(cdt: CompiledDriveTrain, errors: dict[str, tuple[float, float]]) -> np.ndarray:
    """The load (nv,) equivalent to carrier-pin position errors: planet -> (radial, tangential) in m. The
    planet bearing's spring pulls the planet towards the displaced pin, K6 (R q - e), i.e. a load R^T K6 e
    on the undisplaced model (e = [radial, tangential, 0, 0, 0, 0] in the planet's frame, whose x is radial)."""
    f = np.zeros(cdt.nv)
    bearings = {e.components[0]: e for e in cdt.elements.values() if e.kind == "planet_bearing"}
    for planet, (radial, tangential) in errors.items():
        e = bearings.get(planet)
        if e is None or e.rows is None:
            raise ValueError(f"--pin-error: '{planet}' is not a planet of model '{cdt.name}' "
                             f"(planets: {', '.join(bearings) or 'none'})")
        f += e.rows.T @ e.stiffness6 @ np.array([radial, tangential, 0.0, 0.0, 0.0, 0.0])
    return f


def load_sharing(cdt: CompiledDriveTrain, meshes: dict[str, dict[str, float]]) -> dict[str, float]:
    """K_gamma of each planetary stage: N max_i F_i / sum_i F_i over its sun-planet mesh forces, on the flank
    the torque loads (ISO 6336-1, IEC 61400-4: the most loaded branch over the mean; `sharing.load_sharing_factor`)."""
    out = {}
    for name, names in sun_planet_meshes(cdt).items():
        if all(m in meshes for m in names):
            k = load_sharing_factor(np.array([[meshes[m]["force_N"] for m in names]]))[0]
            if np.isfinite(k):
                out[name] = float(k)
    return out


def _element_loads(cdt: CompiledDriveTrain, u: np.ndarray) -> tuple[dict[str, dict[str, float]],
                                                                    dict[str, dict[str, float]]]:
    """(meshes, bearings) under the deflection ``u`` (nv,): each mesh's deflection (m) and force (N)
    along its line of action; each bearing's (and planet bearing's) relative deflections in its own
    frame and the forces and moments (N, N m) its 6x6 stiffness carries."""
    m = cdt.model
    coef = cdt.tendon_coefficients()
    meshes: dict[str, dict[str, float]] = {}
    bearings: dict[str, dict[str, float]] = {}
    for name, e in cdt.elements.items():
        if e.kind == "mesh":
            t = e.tendons[0]
            delta = float(coef[t] @ u)
            meshes[name] = {"deflection_m": delta, "force_N": float(m.tendon_stiffness[t] * delta)}
        elif e.rows is not None and e.kind in ("bearing", "planet_bearing"):
            r = e.rows @ u
            F = e.stiffness6 @ r
            bearings[name] = {
                "radial_deflection_m": float(np.hypot(r[0], r[1])), "axial_deflection_m": float(r[2]),
                "tilt_rad": float(np.hypot(r[3], r[4])), "torsion_rad": float(r[5]),
                "radial_force_N": float(np.hypot(F[0], F[1])), "axial_force_N": float(F[2]),
                "tilt_moment_Nm": float(np.hypot(F[3], F[4])), "torque_Nm": float(F[5]),
                "Fx_N": float(F[0]), "Fy_N": float(F[1]),
            }
    return meshes, bearings
