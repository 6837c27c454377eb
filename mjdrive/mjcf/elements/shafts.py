"""Beam shafts: the Timoshenko joints between the rigid elements of a shaft (`mjdrive.mechanics.beam`),
each a diagonal 6x6 spring on the relative motion of two neighbouring elements at the joint's station."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...mechanics.beam import chain as beam_chain
from .base import Channel, Collection, ElementKind, axial_point, relative_rows, tendon_channel, unit_of


def collect(col: Collection) -> None:
    for sh in col.dt.shafts:
        ch = beam_chain(sh)
        names = sh.element_names(ch.divisions)
        for j, jt in enumerate(ch.joints):
            a, b = names[j], names[j + 1]
            ia, ib = col.body_ids[a], col.body_ids[b]
            rows = relative_rows(ia, ib, axial_point(ia, jt.z - ch.elements[j].com), col.frame(a), col.jac)
            K6 = np.diag(jt.stiffness)
            name = f"{sh.name}_j{j}"
            col.kinds[name] = (ElementKind.SHAFT, (a, b))
            col.rows[name] = (rows, K6)
            col.add_matrix_springs(name, K6, sh.damping_per_stiffness() * K6, rows)


_SECTION = ("Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "torque_Nm")  # in the first element's frame (z along the shaft)


def shaft_channels(cdt, e, coef: np.ndarray) -> list[Channel]:
    """The section loads at the joint's station (``shaft/<shaft>_j<k>/torque_Nm``, bending moments ``Mx_Nm``,
    ``My_Nm`` and shear ``Fx_N``, ``Fy_N``, axial ``Fz_N``), exact from each direction's tendon (its stiffness and,
    where a case adds it, its damping): what the shaft carries between its elements j and j + 1. Runs record the
    torque at every joint and the bending moments at the shaft's two end joints; the rest is for FRFs and plots."""
    if e.rows is None or not e.tendons:
        return []
    stem, _, j = e.name.rpartition("_j")
    end = j == "0" or f"{stem}_j{int(j) + 1}" not in cdt.elements
    recorded = ("torque_Nm", "Mx_Nm", "My_Nm") if end else ("torque_Nm",)
    out = []
    R = np.asarray(e.rows)
    live = np.any(R != 0, axis=1)
    for t in e.tendons:
        # np.allclose(coef[t], R[k], rtol=1e-9, atol=1e-12) for the six rows at once (the catalogue of a model runs this
        # for every tendon of every joint: one allclose call each was 6 of the 8 CPU-s of a NREL run's summary)
        match = np.flatnonzero(live & np.all(np.abs(coef[t] - R) <= 1e-12 + 1e-9 * np.abs(R), axis=1))
        if len(match) != 1:
            continue  # a rotating or combined direction: no single section load (not the case for a beam joint)
        q = _SECTION[match[0]]
        ch = tendon_channel(f"shaft/{e.name}/{q}", unit_of(q), cdt.model, coef, t)
        out.append(ch if q in recorded else replace(ch, recorded=False))
    return out
