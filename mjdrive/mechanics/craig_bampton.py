"""Craig-Bampton reduced flexible bodies and their MuJoCo form, the modal joint chain.

Pipeline (each step a small pure function):

1. A linear-elastic FE model: the built-in one (quadratic tetrahedra assembled by scikit-fem on a
   structured tube or box mesh, `tube_fe`, `box_fe`) or imported mass and stiffness matrices
   (Matrix Market ``.mtx`` or ``.npz``) with the interface nodes' DOF lists (`imported_fe`).
2. Interface nodes: on the built-in FE, a 6-DOF master node tied rigidly to the FE nodes in a
   selected region (an RBE2 spider, `spider`); on imported matrices, the given rows.
3. Craig-Bampton (`craig_bampton`): static constraint modes of the boundary DOFs (6 or 3 per
   interface node) plus fixed-interface normal modes by count or up to a cut-off frequency (rule of
   thumb: twice the highest frequency of interest).
4. Orthogonalisation (`modal_form`): the six rigid-body motions R of the reduced coordinates are
   separated and the elastic basis E is taken mass-orthogonal to them (E^T M R = 0), mass-normalised
   and diagonal in stiffness (E^T K E = diag omega^2): free-free modes of the reduced body.

MuJoCo form ("modal joint chain", built by `mjdrive.build`): the body's gross motion is an ordinary
rigid body (the usual x, y, z, tilt_x, tilt_y, spin joints) carrying the rigid-body mass, centre of
mass and inertia of the FE mass matrix (R^T M R); the elastic coordinates are slide joints of a
child body with a negligible mass (1e-12 kg), each with armature 1 (unit modal mass) and stiffness
omega_i^2. Because E^T M R = 0 the elastic coordinates have no linear inertial coupling to the rigid
motion, so for small motion the MuJoCo mass and stiffness matrices are exactly blockdiag(R^T M R, I)
and blockdiag(0, omega^2): the same eigenproblem as the reduced matrices. Bearings, meshes and
couplings attach to an interface node (the one nearest to their point) through the same springs as
on a rigid body: their coefficients on the elastic coordinates are the interface rows of E, turned
into the ground frame by the body's rotation, u_P = R (Phi_t + Phi_r x r) per mode. Turned by the
body's own spin angle theta these coefficients are exactly C0 + Cc cos(theta) + Cs sin(theta), the
foundation's large-rotation mechanism (refreshed at run time like a carrier's).

Limits (floating frame with linear elastic coordinates, no geometric stiffness): the elastic
coordinates see no Coriolis or centrifugal forces of the gross motion (no spin softening or
centrifugal stiffening, no gyroscopic splitting of the body's own bending modes); deformations must
stay small; a flexible body whose interface directions turn with both its own spin and a carrier
(a flexible planet or sun) is not supported.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as sla


class FlexError(ValueError):
    """A flexible-body description that cannot be reduced (names the field)."""


# ---- 1. FE models ------------------------------------------------------------------------------
@dataclass(frozen=True)
class FEModel:
    """Sparse M, K (n x n) with, per DOF, its node position (n, 3) and direction (0-2 translations,
    3-5 rotations). ``basis``: the scikit-fem basis of the built-in model (for stresses)."""

    M: sp.csr_matrix
    K: sp.csr_matrix
    positions: np.ndarray
    direction: np.ndarray
    basis: object = None
    material: tuple[float, float] | None = None  # (E, nu) of the built-in model

    @property
    def n(self) -> int:
        return self.M.shape[0]


def _kuhn_tets(idx) -> list[tuple[int, int, int, int]]:
    """Six tetrahedra of a hexahedron with vertex indices idx[i][j][k] (conforming Kuhn split)."""
    out = []
    for perm in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        v = [0, 0, 0]
        path = [tuple(v)]
        for ax in perm:
            v[ax] = 1
            path.append(tuple(v))
        out.append(tuple(idx[a][b][c] for a, b, c in path))
    return out


def _assemble(points: np.ndarray, tets: np.ndarray, E: float, nu: float, rho: float) -> FEModel:
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector, MeshTet, asm
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    mesh = MeshTet(points.T.copy(), tets.T.copy())
    basis = Basis(mesh, ElementVector(ElementTetP2()))
    K = asm(linear_elasticity(*lame_parameters(E, nu)), basis)

    @BilinearForm
    def mass(u, v, _):
        return rho * dot(u, v)

    M = asm(mass, basis)
    n = K.shape[0]
    direction = np.empty(n, dtype=int)
    for c in range(3):
        direction[basis.nodal_dofs[c]] = c
        direction[basis.edge_dofs[c]] = c
    return FEModel(M.tocsr(), K.tocsr(), basis.doflocs.T.copy(), direction, basis, (E, nu))


def tube_fe(*, inner_radius: float, outer_radius: float, length: float, divisions=(2, 16, 12),
            E: float, nu: float, rho: float) -> FEModel:
    """A hollow cylinder, axis z from 0 to ``length``, quadratic tetrahedra (nr, ntheta, nz divisions)."""
    nr, nt, nz = divisions
    if inner_radius <= 0:
        raise FlexError("fe.tube.inner_radius: the built-in tube needs a bore (> 0); use box for a solid")
    r = np.linspace(inner_radius, outer_radius, nr + 1)
    th = np.linspace(0, 2 * np.pi, nt + 1)[:-1]
    z = np.linspace(0, length, nz + 1)
    node = lambda i, j, k: (k * nt + (j % nt)) * (nr + 1) + i  # noqa: E731
    pts = np.array([[ri * np.cos(t), ri * np.sin(t), zk] for zk in z for t in th for ri in r])
    tets = []
    for k in range(nz):
        for j in range(nt):
            for i in range(nr):
                idx = [[[node(i + a, j + b, k + c) for c in (0, 1)] for b in (0, 1)] for a in (0, 1)]
                tets += _kuhn_tets(idx)
    return _assemble(pts, np.array(tets), E, nu, rho)


def box_fe(*, size=(0.1, 0.1, 1.0), divisions=(2, 2, 10), E: float, nu: float, rho: float) -> FEModel:
    """A rectangular prism centred on the z axis, z from 0 to size[2]."""
    from skfem import MeshTet

    a, b, L = size
    nx, ny, nz = divisions
    mesh = MeshTet.init_tensor(np.linspace(-a / 2, a / 2, nx + 1), np.linspace(-b / 2, b / 2, ny + 1),
                               np.linspace(0, L, nz + 1))
    return _assemble(mesh.p.T, mesh.t.T, E, nu, rho)


def _read_matrix(path: Path, field_name: str):
    if not path.exists():
        raise FlexError(f"{field_name}: file '{path}' does not exist")
    try:
        if path.suffix == ".mtx":
            import scipy.io

            return sp.csr_matrix(scipy.io.mmread(str(path)))
        if path.suffix == ".npz":
            try:
                return sp.load_npz(str(path)).tocsr()
            except Exception:
                with np.load(str(path)) as z:
                    if len(z.files) != 1:
                        raise FlexError(f"{field_name}: '{path}' must hold one array (has {z.files})") from None
                    return sp.csr_matrix(z[z.files[0]])
    except FlexError:
        raise
    except Exception as exc:
        raise FlexError(f"{field_name}: cannot read '{path}': {exc}") from None
    raise FlexError(f"{field_name}: '{path}' is neither .mtx nor .npz")


MATRIX_ENTRY_LIMIT = 1e100  # an imported matrix entry beyond this overflows the reduction's products


def imported_fe(mass_file: Path, stiffness_file: Path, field_prefix: str) -> FEModel:
    M = _read_matrix(mass_file, f"{field_prefix}.mass")
    K = _read_matrix(stiffness_file, f"{field_prefix}.stiffness")
    if M.shape != K.shape or M.shape[0] != M.shape[1]:
        raise FlexError(f"{field_prefix}: mass {M.shape} and stiffness {K.shape} must be square and equal")
    for name, A, path in (("mass", M, mass_file), ("stiffness", K, stiffness_file)):
        bad = ~np.isfinite(A.data)
        if bad.any():
            coo = A.tocoo()
            i = int(np.flatnonzero(~np.isfinite(coo.data))[0])
            raise FlexError(f"{field_prefix}.{name}: entry ({coo.row[i]}, {coo.col[i]}) of '{path}' is "
                            f"{coo.data[i]} ({int(bad.sum())} of {A.nnz} stored entries not finite): every entry must be finite")
        if A.nnz and abs(A.data).max() > MATRIX_ENTRY_LIMIT:
            raise FlexError(f"{field_prefix}.{name}: an entry of {abs(A.data).max():.3g} in '{path}' is out of "
                            f"range (|entries| up to {MATRIX_ENTRY_LIMIT:.0e}: products of two must stay finite in "
                            "double precision; a unit error?)")
        if abs(A - A.T).max() > 1e-9 * abs(A).max():
            raise FlexError(f"{field_prefix}.{name}: matrix is not symmetric")
    n = M.shape[0]
    return FEModel(M, K, np.full((n, 3), np.nan), np.full(n, -1))


# ---- 2. interface nodes ------------------------------------------------------------------------
def rigid_rows(position, directions, points=None) -> np.ndarray:
    """(len(directions), 6) rigid-motion rows u = t + theta x p of DOFs at points (translation dirs 0-2,
    rotation dirs 3-5), rigid coordinates [tx, ty, tz, rx, ry, rz] about the body origin."""
    p = np.atleast_2d(points if points is not None else position)
    if p.shape[0] == 1:
        p = np.repeat(p, len(directions), axis=0)
    out = np.zeros((len(directions), 6))
    for i, (d, x) in enumerate(zip(directions, p)):
        if d < 3:
            e = np.zeros(3)
            e[d] = 1.0
            out[i, :3] = e
            out[i, 3:] = np.cross(x, e)  # e . (theta x x) = theta . (x x e)
        else:
            out[i, d] = 1.0
    return out


def spider(fe: FEModel, masks: list[np.ndarray], masters: list[np.ndarray]) -> tuple[sp.csr_matrix, list[np.ndarray]]:
    """RBE2 spiders: every FE DOF in masks[k] follows master node k rigidly.

    Returns T (n_fe x n_new) with u_fe = T u_new, and the 6 new-DOF indices of each master."""
    n = fe.n
    slave = np.zeros(n, dtype=bool)
    for m in masks:
        if slave[m].any():
            raise FlexError("interfaces: two interface regions share FE nodes")
        slave[m] = True
    free = np.flatnonzero(~slave)
    n_new = len(free) + 6 * len(masks)
    rows = list(free)
    cols = list(range(len(free)))
    vals = [1.0] * len(free)
    master_dofs = []
    for k, (m, x0) in enumerate(zip(masks, masters)):
        base = len(free) + 6 * k
        master_dofs.append(np.arange(base, base + 6))
        idx = np.flatnonzero(m)
        R = rigid_rows(None, fe.direction[idx], fe.positions[idx] - x0)
        for j in range(6):
            nz = np.abs(R[:, j]) > 0
            rows += list(idx[nz])
            cols += [base + j] * int(nz.sum())
            vals += list(R[nz, j])
    T = sp.csr_matrix((vals, (rows, cols)), shape=(n, n_new))
    return T, master_dofs


# ---- 3. Craig-Bampton --------------------------------------------------------------------------
@dataclass(frozen=True)
class CraigBampton:
    M: np.ndarray  # reduced (n_b + n_m) square
    K: np.ndarray
    boundary: np.ndarray  # indices (into the unreduced DOFs) of the boundary DOFs, in order
    T: np.ndarray  # unreduced DOFs x reduced: u = T q, q = [u_b, eta]
    fixed_interface_hz: np.ndarray


def craig_bampton(M, K, boundary: np.ndarray, *, count: int | None = None, cutoff_hz: float | None = None,
                  residual_vectors: int = 1, field_prefix: str = "modes") -> CraigBampton:
    """Static constraint modes of the boundary DOFs plus fixed-interface normal modes.

    ``residual_vectors`` (blocks): block 1 is the interior's static response to the inertia load of
    each constraint mode, X1 = K_ii^-1 (M_ii Psi + M_ib) (MSC Nastran's RESVEC), block k+1 the
    response to block k's, K_ii^-1 M_ii X_k (a Krylov sequence); each made M-orthogonal to what is
    already in the basis, then all diagonalised (Ritz vectors). They stand in for the truncated
    fixed-interface modes, so the free-free modes just below the cut-off are no longer short of the
    modes above it."""
    M = sp.csr_matrix(M)
    K = sp.csr_matrix(K)
    n = M.shape[0]
    b = np.asarray(boundary, dtype=int)
    mask = np.ones(n, dtype=bool)
    mask[b] = False
    i = np.flatnonzero(mask)
    Kii, Kib = K[i][:, i].tocsc(), K[i][:, b]
    Mii = M[i][:, i].tocsc()
    try:
        lu = sla.splu(Kii)
    except RuntimeError:
        raise FlexError(f"{field_prefix}: the interface DOFs do not fix the body's rigid-body motion "
                        "(K_ii is singular): give 6-DOF interfaces or more interface nodes") from None
    Psi = -lu.solve(Kib.toarray())
    if not np.all(np.isfinite(Psi)) or np.abs(Psi).max() > 1e12:
        raise FlexError(f"{field_prefix}: the interface DOFs do not fix the body's rigid-body motion "
                        "(K_ii is singular): give 6-DOF interfaces or more interface nodes")
    ni = len(i)
    if count is None and cutoff_hz is None:
        raise FlexError(f"{field_prefix}: give count or cutoff_hz")
    try:
        w2, Phi = _interior_modes(Kii, Mii, count, cutoff_hz)
    except (sl.LinAlgError, sla.ArpackError, ValueError) as exc:
        raise FlexError(f"{field_prefix}: the fixed-interface eigenproblem has no solution: the mass matrix of "
                        f"the {ni} interior DOFs is not positive definite or out of range ({exc})") from None
    if cutoff_hz is not None and count is None:
        keep = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi) <= cutoff_hz
        w2, Phi = w2[keep], Phi[:, keep]
    if residual_vectors:
        w2r, Phir = _residual_vectors(lu, Kii, Mii, M[i][:, b], Psi, Phi, int(residual_vectors))
        w2, Phi = np.concatenate([w2, w2r]), np.hstack([Phi, Phir])
    nb = len(b)
    T = np.zeros((n, nb + Phi.shape[1]))
    T[b, :nb] = np.eye(nb)
    T[np.ix_(i, np.arange(nb))] = Psi
    T[np.ix_(i, np.arange(nb, nb + Phi.shape[1]))] = Phi
    Mr = T.T @ (M @ T)
    Kr = T.T @ (K @ T)
    Mr, Kr = 0.5 * (Mr + Mr.T), 0.5 * (Kr + Kr.T)
    return CraigBampton(Mr, Kr, b, T, np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi))


def _interior_modes(Kii, Mii, count: int | None, cutoff_hz: float | None):
    """(omega2, Phi): the fixed-interface modes to keep, by ``count`` or up to ``cutoff_hz``."""
    ni = Kii.shape[0]
    if ni <= 400:  # small (e.g. an already reduced import): every interior mode, dense
        w2, Phi = sl.eigh(Kii.toarray(), Mii.toarray())
        return (w2[:count], Phi[:, :count]) if count is not None else (w2, Phi)
    want = count if count is not None else 12
    while True:
        k = min(want, ni - 2)
        w2, Phi = _fixed_modes(Kii, Mii, k)
        if count is not None or k >= ni - 2 or np.sqrt(max(w2.max(), 0.0)) / (2 * np.pi) > cutoff_hz:
            return w2, Phi
        want *= 2


def _residual_vectors(lu, Kii, Mii, Mib, Psi, Phi, blocks: int):
    """(omega2, vectors) of ``blocks`` blocks of inertia-load residual vectors (see `craig_bampton`),
    mass-normalised, M- and K-orthogonal to the kept fixed-interface modes Phi and to each other."""
    basis, found = Phi, []
    load = np.asarray(Mii @ Psi + Mib.toarray())
    for _ in range(blocks):
        X = lu.solve(load)
        norm = np.sqrt(np.einsum("ij,ij->j", X, Mii @ X))
        X = X[:, norm > 0] / norm[norm > 0]  # unit columns: rotations and translations alike
        for _ in range(2):  # twice: one Gram-Schmidt pass loses orthogonality when X is close to the basis
            X -= basis @ (basis.T @ (Mii @ X))
        G = X.T @ (Mii @ X)
        g, U = sl.eigh(0.5 * (G + G.T))
        # only what the basis does not already span, once (a 3-DOF interface repeats directions; all
        # interior modes kept, e.g. an imported reduction, leaves nothing)
        keep = g > 1e-8
        if not keep.any():
            break
        X = X @ (U[:, keep] / np.sqrt(g[keep]))
        found.append(X)
        basis = np.hstack([basis, X])
        load = np.asarray(Mii @ X)  # the next block: the static response to this block's inertia load
    if not found:
        return np.zeros(0), np.zeros((Phi.shape[0], 0))
    X = np.hstack(found)
    Kx = X.T @ (Kii @ X)
    w2, Y = sl.eigh(0.5 * (Kx + Kx.T))  # X is M-orthonormal: a standard problem
    return w2, X @ Y


def _fixed_modes(Kii, Mii, k):
    """Lowest k fixed-interface modes of (Kii, Mii), mass-normalised (shift-invert about 0)."""
    v0 = np.random.default_rng(0).standard_normal(Kii.shape[0])  # ARPACK's random start: fix it (reproducible bases)
    w2, V = sla.eigsh(Kii, k=k, M=Mii, sigma=0.0, which="LM", tol=1e-12, v0=v0)
    order = np.argsort(w2)
    w2, V = w2[order], V[:, order]
    V = V / np.sqrt(np.einsum("ij,ij->j", V, Mii @ V))
    return w2, V


# ---- 4. modal form -----------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalBody:
    """The reduced body in the modal-joint-chain form (body frame: origin and axes of the FE model).

    ``R`` (n x 6) rigid motions and ``E`` (n x n_e) elastic modes of the reduced coordinates
    (E^T M E = I, E^T K E = diag(omega2), E^T M R = 0); rigid-body mass, centre of mass and inertia
    about it; per interface node its position and the (3, n_e) translation and rotation rows of E
    (rotation rows zero for an imported 3-DOF interface); ``fe``/``fe_T`` keep what `recover` needs."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    omega2: np.ndarray
    R: np.ndarray
    E: np.ndarray
    node_names: tuple[str, ...]
    node_positions: np.ndarray  # (n_if, 3)
    phi_t: np.ndarray  # (n_if, 3, n_e)
    phi_r: np.ndarray  # (n_if, 3, n_e)
    reduced_M: np.ndarray
    reduced_K: np.ndarray
    boundary_rows: np.ndarray  # reduced-coordinate indices of the boundary (interface) DOFs
    fe: FEModel | None = field(default=None, repr=False)
    fe_T: object = field(default=None, repr=False)  # FE DOFs x spidered DOFs

    @property
    def elastic_hz(self) -> np.ndarray:
        return np.sqrt(np.clip(self.omega2, 0, None)) / (2 * np.pi)


def rigid_mass_properties(M6: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM, inertia about the CoM) from the 6x6 rigid-body mass matrix about the origin."""
    m = float(M6[0, 0])
    # u = t + theta x p: M_t,theta = m [c]x^T, i.e. sum m_i (p_i x)^T
    S = M6[:3, 3:]
    c = np.array([S[1, 2] - S[2, 1], S[2, 0] - S[0, 2], S[0, 1] - S[1, 0]]) / (2 * m)
    IO = M6[3:, 3:]
    Ic = IO - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return m, c, 0.5 * (Ic + Ic.T)


def modal_form(cb: CraigBampton, R: np.ndarray, field_prefix: str = "modes") -> tuple[np.ndarray, np.ndarray]:
    """(E, omega2): mass-normalised elastic modes of (K, M), M-orthogonal to the rigid motions R."""
    Mr, Kr = cb.M, cb.K
    # strain-free check: the rigid motions must cost no energy
    scale = np.abs(np.diag(Kr)).max()
    if np.abs(R.T @ Kr @ R).max() > 1e-6 * scale * max(np.abs(R).max() ** 2, 1.0):
        raise FlexError(f"{field_prefix}: the rigid-body motions strain the reduced body (check the interface "
                        "positions and DOF directions)")
    N = sl.null_space((Mr @ R).T)
    try:
        w2, V = sl.eigh(N.T @ Kr @ N, N.T @ Mr @ N)
    except (sl.LinAlgError, ValueError) as exc:
        raise FlexError(f"{field_prefix}: the reduced mass matrix is not positive definite: the elastic modes "
                        f"have no solution ({exc})") from None
    E = N @ V
    E = E / np.sqrt(np.einsum("ij,ij->j", E, Mr @ E))
    return E, w2


# ---- 5. recovery -------------------------------------------------------------------------------
def recover(body: ModalBody, w: np.ndarray) -> np.ndarray:
    """Elastic displacement of every unreduced DOF (body frame) for elastic coordinates w (n_e,)."""
    Tsp, Tcb = body.fe_T
    u = Tcb @ (body.E @ np.asarray(w, float))
    return Tsp @ u if Tsp is not None else u


def nodal_displacements(body: ModalBody, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Built-in FE: (node positions (n, 3), displacements (n, 3)) of the mesh vertices, body frame."""
    if body.fe is None or body.fe.basis is None:
        raise FlexError("nodal displacements need the built-in FE model")
    u = recover(body, w)
    b = body.fe.basis
    nd = b.nodal_dofs
    return b.mesh.p.T.copy(), np.stack([u[nd[0]], u[nd[1]], u[nd[2]]], axis=1)


def von_mises(body: ModalBody, w: np.ndarray) -> np.ndarray:
    """Built-in FE: von Mises stress (Pa) per tetrahedron (mean over its quadrature points)."""
    if body.fe is None or body.fe.basis is None:
        raise FlexError("stresses need the built-in FE model")
    from skfem.helpers import sym_grad
    from skfem.models.elasticity import lame_parameters

    E, nu = body.fe.material
    lam, mu = lame_parameters(E, nu)
    field_ = body.fe.basis.interpolate(recover(body, w))
    eps = sym_grad(field_)
    tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
    s = 2 * mu * eps + lam * tr * np.eye(3)[:, :, None, None]
    dev = s - (s[0, 0] + s[1, 1] + s[2, 2]) / 3 * np.eye(3)[:, :, None, None]
    vm = np.sqrt(1.5 * np.einsum("ijkl,ijkl->kl", dev, dev))
    return vm.mean(axis=1)


# ---- verification (benchmarks.flex_convergence and the tests) ----------------------------------
def full_model_hz(body: ModalBody, n: int) -> np.ndarray:
    """The lowest n elastic free-free frequencies (Hz) of a built-in body's full (spidered) FE model."""
    Tsp, _ = body.fe_T
    Ms, Ks = (Tsp.T @ body.fe.M @ Tsp).tocsc(), (Tsp.T @ body.fe.K @ Tsp).tocsc()
    v0 = np.random.default_rng(0).standard_normal(Ks.shape[0])
    # shift below zero by a tenth of the first elastic mode: a shift near 0 (e.g. -1) leaves K - sigma M
    # near-singular on the six rigid modes and costs the elastic eigenvalues their accuracy (0.3 %)
    shift = -((2 * np.pi * 0.1 * body.elastic_hz[0]) ** 2)
    w2 = sla.eigsh(Ks, k=6 + n, M=Ms, sigma=shift, which="LM", tol=1e-12, v0=v0)[0]
    return np.sort(np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi))[6:]
