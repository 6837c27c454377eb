"""Bearings and supports: a 6x6 spring (diagonal radial/axial/tilt/torsional or a full symmetric matrix,
`mjdrive.mechanics.bearing`) between a body and its reference frame or another body, at an axial offset
or at a station of a beam shaft.

A diagonal bearing acting at the body's own origin relative to its own reference frame is exact as joint
stiffness on the body's DOFs; any other is a few tendons on the relative motion's Jacobian rows, resolved in
the body's reference frame (`mjdrive.mjcf.plan.reference_frame`): an anisotropic bearing's stiff direction
stays with the housing while the body, the shaft it is mounted on or its carrier spins.
"""

from __future__ import annotations

import numpy as np

from .base import (
    DOF6,
    FORCES6,
    Channel,
    Collection,
    ElementKind,
    axial_point,
    relative_rows,
    support_channels,
    tendon_channel,
)
from .geometry import SupportGeometry


def collect(col: Collection) -> None:
    for brg in col.dt.bearings:
        host, off = col.station(brg.component, brg.at, brg.offset)
        body = col.bodies[host]
        K6, C6 = brg.stiffness_matrix(), brg.damping_matrix_6()
        relative_to = brg.to if brg.to is not None else body.reference(col.bodies)
        diagonal = brg.matrix is None and brg.damping_matrix is None and brg.rolling is None  # a tangent is full
        half = 0.5e-6 * (brg.radial_clearance_um or 0.0)  # a clearance needs its own x, y tendons
        col.kinds[brg.name] = (ElementKind.BEARING, (host,) + ((relative_to,) if relative_to else ()))
        col.geometry_of[brg.name] = SupportGeometry(host, off, host, brg.to, half)  # rows in col.frame(host)
        ia = col.body_ids[host]
        if (diagonal and not half and off == 0.0 and relative_to == body.parent and not body.welded
                and ia not in col.flexible_ids):
            col.rows[brg.name] = (host, K6)
            for j, dof in enumerate(DOF6):
                if K6[j, j] or C6[j, j]:
                    col.joint_elems.append((brg.name, host, dof, K6[j, j], C6[j, j]))
            continue
        ib = col.body_ids[relative_to] if relative_to else 0
        rows = relative_rows(ia, ib, axial_point(ia, off), col.frame(host), col.jac)
        col.rows[brg.name] = (rows, K6)
        col.add_matrix_springs(brg.name, K6, C6, rows, {0: (-half, half), 1: (-half, half)} if half else None)


def bearing_channels(cdt, e, coef: np.ndarray) -> list[Channel]:
    """Forces and moments (N, N m) and relative motions (m, rad) in the body's reference frame, per modelled direction.
    A direction that has a tendon of its own (coefficients = the direction's relative-motion row, a diagonal
    stiffness: always so for a bearing with a radial clearance) reads that tendon's spring (``tendon_channel``),
    so its dead band is in the recorded force (zero inside the clearance, k (x -/+ c/2) outside)."""
    out = support_channels("bearing", e)
    if e.rows is None or not e.tendons:
        return out
    m, R, K6 = cdt.model, e.rows, e.stiffness6
    for k, f_name in enumerate(FORCES6):
        diagonal = np.count_nonzero(K6[k]) == 1 and K6[k, k] != 0
        own = [t for t in e.tendons if diagonal and np.any(R[k]) and m.tendon_stiffness[t] == K6[k, k]
               and bool(np.all(np.abs(coef[t] - R[k]) <= 1e-12 * np.abs(R[k]).max()))]  # np.allclose, rtol 0
        if own:
            name = f"bearing/{e.name}/{f_name}"
            i = next(j for j, ch in enumerate(out) if ch.name == name)
            out[i] = tendon_channel(name, out[i].unit, m, coef, own[0])
    return out
