"""Flexible bodies from their description: the Craig-Bampton reduction of `mjdrive.mechanics.craig_bampton`
applied to a model file's ``flexible_bodies`` entry (built-in FE or imported matrices), cached per description."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..mechanics.beam import material_constants
from ..mechanics.craig_bampton import (FlexError, ModalBody, box_fe, craig_bampton, imported_fe, modal_form,
                                       rigid_mass_properties, rigid_rows, spider, tube_fe)


class BuildError(ValueError):
    """A description that is valid on its own but cannot be built (names the field)."""


def reduce_body(fb, field_prefix: str = "flexible_bodies[0]") -> ModalBody:
    """Description (``mjdrive.model.FlexibleBody``) -> ModalBody."""
    names = tuple(i.name for i in fb.interfaces)
    if fb.fe is not None:
        E_, G_, nu, rho = material_constants(fb.fe.material)
        if fb.fe.tube is not None:
            t = fb.fe.tube
            fe = tube_fe(inner_radius=t.inner_radius, outer_radius=t.outer_radius, length=t.length,
                         divisions=t.divisions, E=E_, nu=nu, rho=rho)
        else:
            bx = fb.fe.box
            fe = box_fe(size=bx.size, divisions=bx.divisions, E=E_, nu=nu, rho=rho)
        masks, masters = [], []
        rz = np.hypot(fe.positions[:, 0], fe.positions[:, 1])
        for k, itf in enumerate(fb.interfaces):
            z0, z1 = itf.region_z
            r0, r1 = itf.region_r if itf.region_r is not None else (0.0, np.inf)
            tol = 1e-9 * max(1.0, np.abs(fe.positions).max())
            m = ((fe.positions[:, 2] >= z0 - tol) & (fe.positions[:, 2] <= z1 + tol) & (rz >= r0 - tol)
                 & (rz <= r1 + tol))
            if m.sum() < 9:
                raise FlexError(f"{field_prefix}.interfaces[{k}]: region selects {int(m.sum())} FE DOFs; "
                                "widen region_z/region_r (a spider needs at least three nodes)")
            masks.append(m)
            masters.append(np.asarray(itf.position, float))
        Tsp, master_dofs = spider(fe, masks, masters)
        Ms = (Tsp.T @ fe.M @ Tsp).tocsr()
        Ks = (Tsp.T @ fe.K @ Tsp).tocsr()
        boundary = np.concatenate([md[:6] if itf.dofs == 6 else md[:3]
                                   for md, itf in zip(master_dofs, fb.interfaces)])
        all_master = master_dofs
    else:
        imp = fb.matrices
        fe = imported_fe(Path(imp.mass), Path(imp.stiffness), f"{field_prefix}.matrices")
        Tsp = None
        Ms, Ks = fe.M, fe.K
        all_master = []
        for k, itf in enumerate(fb.interfaces):
            d = np.asarray(itf.rows, dtype=int)
            if d.min() < 0 or d.max() >= fe.n:
                raise FlexError(f"{field_prefix}.interfaces[{k}].rows: index outside 0..{fe.n - 1}")
            all_master.append(d)
        boundary = np.concatenate(all_master)
    if len(set(boundary.tolist())) != len(boundary):
        raise FlexError(f"{field_prefix}.interfaces: an interface DOF is listed twice")
    cb = craig_bampton(Ms, Ks, boundary, count=fb.modes.count, cutoff_hz=fb.modes.cutoff_hz,
                       residual_vectors=fb.modes.residual_vectors, field_prefix=f"{field_prefix}.modes")
    nb = len(boundary)
    # rigid motions of the reduced coordinates: boundary rows rigid, modal amplitudes zero
    R = np.zeros((cb.M.shape[0], 6))
    row = 0
    for itf in fb.interfaces:
        nd = itf.dofs if fb.fe is not None else len(itf.rows)
        R[row:row + nd] = rigid_rows(np.asarray(itf.position, float), list(range(nd)))
        row += nd
    assert row == nb
    if np.linalg.matrix_rank(R[:nb], tol=1e-9 * max(1.0, np.abs(R[:nb]).max())) < 6:
        raise FlexError(f"{field_prefix}.interfaces: the interface DOFs do not fix the body's rigid-body motion "
                        "(e.g. 3-DOF nodes all on the axis leave the spin free): give 6-DOF interfaces or more nodes")
    E, w2 = modal_form(cb, R, f"{field_prefix}.modes")
    m, c, I = rigid_mass_properties(R.T @ cb.M @ R)
    # interface rows of the elastic modes (all six DOFs of each master, boundary or not)
    n_if = len(fb.interfaces)
    phi_t = np.zeros((n_if, 3, E.shape[1]))
    phi_r = np.zeros((n_if, 3, E.shape[1]))
    for k, (itf, md) in enumerate(zip(fb.interfaces, all_master)):
        rows6 = cb.T[md] @ E  # unreduced (spidered) DOF rows
        phi_t[k] = rows6[:3]
        if len(md) == 6:
            phi_r[k] = rows6[3:]
    return ModalBody(m, c, I, w2, R, E, names, np.array([i.position for i in fb.interfaces], float), phi_t,
                     phi_r, cb.M, cb.K, np.arange(nb), fe, (Tsp, cb.T))



_REDUCED: dict[tuple, object] = {}


def _file_stamps(fb) -> tuple:
    """(size, mtime) of imported matrix files: a file rewritten between builds is read again."""
    if fb.matrices is None:
        return ()
    out = []
    for f in (fb.matrices.mass, fb.matrices.stiffness):
        try:
            st = os.stat(f)
            out.append((st.st_size, st.st_mtime_ns))
        except OSError:
            out.append(None)
    return tuple(out)


def reduced_body(fb, field_prefix: str):
    """The Craig-Bampton reduction of a flexible body, cached on its description (sweeps rebuild often)."""
    key = (fb.model_dump_json(), os.getcwd(), _file_stamps(fb))  # cwd: relative matrix paths
    if key not in _REDUCED:
        if len(_REDUCED) > 32:
            _REDUCED.clear()
        try:
            _REDUCED[key] = reduce_body(fb, field_prefix)
        except FlexError as exc:
            raise BuildError(str(exc)) from None
    return _REDUCED[key]


