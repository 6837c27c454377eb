"""The channel catalogue: every measurable quantity of a compiled drive train, under one naming scheme for
every command — ``<family>/<name>/<quantity>_<unit>``:

- ``mesh/<mesh>/force_N`` (contact force along the line of action), ``mesh/<mesh>/deflection_m``;
- ``bearing/<bearing>/Fx_N|Fy_N|Fz_N|Mx_Nm|My_Nm|Mz_Nm`` and ``.../dx_m|dy_m|dz_m|rx_rad|ry_rad|rz_rad``
  (in the supported body's frame; planet bearings in the carrier frame);
- ``coupling/<coupling>/torque_Nm`` (a six-DOF coupling also ``Fx_N`` ... ``My_Nm``; a rigid tie's torque is
  its constraint force), ``held/<element>/torque_Nm``;
- ``body/<component>/angle_rad|speed_rad_s|alpha_rad_s2`` (spin), ``body/<component>/x_m|y_m|z_m``,
  ``tilt_x_rad|tilt_y_rad``, rates ``<dof>_velocity_<unit>_s`` and ``<dof>_acceleration_<unit>_s2``,
  ``body/<component>/torque_Nm`` (what the meshes and couplings put on its spin) and ``mesh_torque_Nm``
  (the meshes only); ``flex/<body>/mode<k>_sqrtkg_m`` (elastic coordinates);
- transient runs add ``generator/<component>/torque_Nm``.

Element channels come from the element registry (`mjdrive.mjcf.elements`, one function per kind); the
rest are defined here. Inputs of frequency responses use the same names: ``body/<component>/torque_Nm``
(N m on its spin), ``body/<component>/force_x_N|force_y_N|force_z_N`` (N at its centre of mass along
its local axes) and ``mesh/<mesh>/force_N`` (equal and opposite along the line of action).
"""

from __future__ import annotations

import numpy as np

from ..mjcf import REGISTRY, Channel, CompiledDriveTrain

_ANGULAR = {"spin", "tilt_x", "tilt_y"}


def _unit_vector(nv: int, i: int) -> np.ndarray:
    e = np.zeros(nv)
    e[i] = 1.0
    return e


def _body_channels(cdt: CompiledDriveTrain, name: str, recorded_only: bool) -> list[Channel]:
    comp, nv = cdt.components[name], cdt.nv
    out = []
    for dof, a in comp.dofs.items():
        e = _unit_vector(nv, a)
        if dof == "spin":
            out += [Channel(f"body/{name}/angle_rad", "rad", e), Channel(f"body/{name}/speed_rad_s", "rad/s", D=e),
                    Channel(f"body/{name}/alpha_rad_s2", "rad/s^2", A=e)]
            continue
        u = "rad" if dof in _ANGULAR else "m"
        out.append(Channel(f"body/{name}/{dof}_{u}", u, e, recorded=dof not in _ANGULAR))
        if not recorded_only:
            out += [Channel(f"body/{name}/{dof}_velocity_{u}_s", f"{u}/s", D=e, recorded=False),
                    Channel(f"body/{name}/{dof}_acceleration_{u}_s2", f"{u}/s^2", A=e, recorded=False)]
    for k, a in enumerate(comp.modal_dofs):  # elastic coordinates (mass-normalised: sqrt(kg) m)
        out.append(Channel(f"flex/{name}/mode{k}_sqrtkg_m", "sqrt(kg) m", _unit_vector(nv, a)))
    return out


def _spin_torques(cdt: CompiledDriveTrain, coef: np.ndarray) -> list[Channel]:
    """Per component with a spin: the torque its meshes and couplings put on it, and its meshes alone."""
    m = cdt.model
    out = []
    for name, comp in cdt.components.items():
        spin = comp.dofs.get("spin")
        if spin is None:
            continue
        for quantity, kinds in (("torque_Nm", ("mesh", "coupling", "damper")), ("mesh_torque_Nm", ("mesh",))):
            s, d = np.zeros(cdt.nv), np.zeros(cdt.nv)
            for e in cdt.elements.values():
                if e.kind not in kinds or name not in e.components:
                    continue
                for t in e.tendons:
                    s -= m.tendon_stiffness[t] * coef[t, spin] * coef[t]
                    d -= m.tendon_damping[t] * coef[t, spin] * coef[t]
            out.append(Channel(f"body/{name}/{quantity}", "N m", s, d, recorded=False))
    return out


def catalogue(cdt: CompiledDriveTrain, *, recorded_only: bool = False,
              elements: set[str] | None = None) -> dict[str, Channel]:
    """Every channel by name, in a fixed order: elements (model order), rigid ties, bodies; with
    ``recorded_only``, the ones transient runs write; ``elements``: only the channels of these elements (no ties, no
    bodies: a run's summary takes the static maps of the elements peaking at one pose)."""
    coef = cdt.tendon_coefficients()
    out: list[Channel] = []
    for e in cdt.elements.values():
        if elements is None or e.name in elements:
            out += REGISTRY[e.kind].channels(cdt, e, coef)
    if elements is not None:
        return {c.name: c for c in out if c.recorded or not recorded_only}
    for tie in cdt.ties:
        out.append(Channel(f"coupling/{tie.name}/torque_Nm", "N m", constraint_dof=tie.dof_b))
    for name in cdt.components:
        out += _body_channels(cdt, name, recorded_only)
    if not recorded_only:
        out += _spin_torques(cdt, coef)
    return {c.name: c for c in out if c.recorded or not recorded_only}


def _old_form_hint(spec: str) -> str:
    """The new name of a channel given in the form of mjdrive 0.1 (``NAME:QUANTITY[:rate]``)."""
    parts = spec.split(":")
    if len(parts) < 2:
        return ""
    name, what = parts[0], parts[1]
    guess = {"torque": f"body/{name}/torque_Nm (or coupling/{name}/torque_Nm, held/{name}/torque_Nm)",
             "force": f"mesh/{name}/force_N", "mesh_torque": f"body/{name}/mesh_torque_Nm",
             "spin": f"body/{name}/angle_rad"}.get(what, f"body/{name}/{what}_m")
    return f"; channels are named <family>/<name>/<quantity>_<unit> now, e.g. {guess}"


def output_channel(cdt: CompiledDriveTrain, spec: str, *, field: str = "--output") -> Channel:
    """The channel named ``spec``; ValueError naming the field, with close names, if there is none."""
    cat = catalogue(cdt)
    if spec in cat:
        return cat[spec]
    if ":" in spec:
        raise ValueError(f"{field}: '{spec}' is not a channel{_old_form_hint(spec)}")
    prefix = spec.rsplit("/", 1)[0] + "/"
    near = [n for n in cat if n.startswith(prefix)] or [n for n in cat if n.split("/")[1:2] == spec.split("/")[1:2]]
    hint = f" (channels of '{prefix[:-1]}': {', '.join(near[:12])})" if near else " (see the channel list: mjdrive channels MODEL)"
    raise ValueError(f"{field}: '{spec}' is not a channel of model '{cdt.name}'{hint}")


_FORCE_DOF = {"torque_Nm": "spin", "force_x_N": "x", "force_y_N": "y", "force_z_N": "z"}


def input_vector(cdt: CompiledDriveTrain, spec: str, *, field: str = "--input") -> np.ndarray:
    """Generalised force (nv,) per unit of the input ``spec`` (``body/<c>/torque_Nm``, ``body/<c>/force_x_N``,
    ``mesh/<mesh>/force_N``)."""
    parts = spec.split("/")
    if len(parts) != 3:
        raise ValueError(f"{field}: expected body/<component>/torque_Nm|force_x_N|force_y_N|force_z_N or "
                         f"mesh/<mesh>/force_N, got '{spec}'{_old_form_hint(spec)}")
    family, name, quantity = parts
    if family == "body":
        if name not in cdt.components:
            raise ValueError(f"{field}: '{name}' is not a component of model '{cdt.name}'")
        dof = _FORCE_DOF.get(quantity)
        if dof is None:
            raise ValueError(f"{field}: a component takes torque_Nm or force_x_N/force_y_N/force_z_N, not '{quantity}'")
        comp = cdt.components[name]
        if dof not in comp.dofs:
            raise ValueError(f"{field}: '{name}' has no {dof} DOF at this level (or it is fixed)")
        return _unit_vector(cdt.nv, comp.dofs[dof])
    if family == "mesh" and quantity == "force_N":
        e = cdt.elements.get(name)
        if e is None or e.kind != "mesh":
            raise ValueError(f"{field}: '{name}' is not a gear mesh of model '{cdt.name}'")
        return cdt.tendon_coefficients()[e.tendons[0]].copy()
    raise ValueError(f"{field}: inputs are body/<component>/torque_Nm|force_x_N|force_y_N|force_z_N or "
                     f"mesh/<mesh>/force_N, not '{spec}'")


__all__ = ["Channel", "catalogue", "input_vector", "output_channel"]
