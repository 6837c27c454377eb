"""The equations linearised about the turning trajectory (mjdrive.analysis.turning), term by term against MuJoCo.

Claims checked against MuJoCo's own numbers (Lin & Parker's N = 4 stage, rigid level, a ground-fixed side load on
the carrier so that every term is loaded, the tendon coefficients refreshed at each state as a run does):
- for random small (dq, dv) about the rigid spin q*(t) = q0 + v0 t at carrier angles 0, 17, 90 and 1000 degrees
  and carrier speeds 0, 60 and 600 rpm, MuJoCo's qacc (central difference of mj_forward at q* +- dq, v0 +- dv) and
  the linear model's M*^-1 (-K dq - C dv) agree to 1e-6 in the kinetic-energy norm (measured: ~1e-8);
- every term is needed somewhere: dropping any one of K_phi, K_a, G, K_b breaks that bound at some angle or speed;
- the equations of the start pose with the turning tendons followed (``transient.linear_map.LinearEquations`` +
  ``transient.angle_follow.Turning``: what the linear scheme steps today) miss the turning inertia: at 90 degrees
  their acceleration is off by 71 % of MuJoCo's, all of it from the mass matrix held at the start pose (the same
  equations with M(phi) put back agree to 1e-8 at 0 rpm); their frequencies at 90 degrees are off by up to 9 %
  (727.3 Hz, a translational pair inside the 1500 Hz band, at 696.6 Hz) while MuJoCo's do not move with the
  angle.
"""

import mujoco
import numpy as np
import pytest
import scipy.linalg
from conftest import model_path

import mjdrive as md
from mjdrive.analysis.steady import quasi_static_state, rigid_rotation
from mjdrive.analysis.turning import periodic_terms, qacc, spring_terms, turning_terms
from mjdrive.transient.linear_map import LinearEquations

SIDE_LOAD_N = 2000.0
ANGLES_DEG = (0.0, 17.0, 90.0, 1000.0)
SPEEDS_RPM = (0.0, 60.0, 600.0)


@pytest.fixture(scope="module")
def stage():
    """(cdt, q0, u, f): Lin & Parker rigid, deflected by a ground-fixed side load on the carrier and a sun torque
    (inertia relief), u the rigid spin per carrier radian."""
    cdt = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    carrier = cdt.components["carrier"].dofs
    u = rigid_rotation(cdt, "carrier")
    u = u / u[carrier["spin"]]
    f = np.zeros(cdt.nv)
    f[carrier["x"]] = SIDE_LOAD_N
    f[cdt.components["sun"].dofs["spin"]] = -5.0
    q0 = quasi_static_state(cdt, f)
    return cdt, q0, u, f


def _state(stage, deg, rpm):
    cdt, q0, u, f = stage
    return q0 + np.deg2rad(deg) * u, u * rpm * 2 * np.pi / 60


def _energy_norm(M, x):
    return np.sqrt(np.einsum("ki,ij,kj->k", x, M, x))


def _mujoco_change(cdt, q, v, f, dq, dv):
    """MuJoCo's change of qacc for (dq, dv) (k, nv): central, so its second-order terms cancel."""
    return 0.5 * (qacc(cdt, q + dq, v + dv, f) - qacc(cdt, q - dq, v - dv, f))


def _perturbations(cdt, seed, k=4):
    rng = np.random.default_rng(seed)
    return 1e-5 * rng.standard_normal((k, cdt.nv)), 1e-3 * rng.standard_normal((k, cdt.nv))


@pytest.mark.parametrize("rpm", SPEEDS_RPM)
@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_the_linear_model_is_mujocos_at_turned_poses_and_speeds(stage, deg, rpm):
    cdt, _, _, f = stage
    q, v = _state(stage, deg, rpm)
    T = turning_terms(cdt, q, v, f)
    dq, dv = _perturbations(cdt, int(deg) + int(rpm))
    ref = _mujoco_change(cdt, q, v, f, dq, dv)
    err = _energy_norm(T.M, T.acceleration(dq, dv) - ref) / _energy_norm(T.M, ref)
    assert err.max() < 1e-6
    assert np.allclose(T.a, qacc(cdt, q, v, f)[0], rtol=0, atol=1e-12 * np.abs(T.a).max())  # the reference's own


def test_the_analytic_springs_are_mujocos_passive_force(stage):
    """K_s + K_phi and C_s against central differences of MuJoCo's qfrc_passive (refreshed coefficients) at
    1000 degrees, 60 rpm: the angle's column (K_phi) is the springs' coefficients turning."""
    cdt = stage[0]
    q, v = _state(stage, 1000.0, 60.0)
    K_s, K_phi, C_s = spring_terms(cdt, q, v)
    h = 1e-4  # linear springs: no truncation in the fixed coefficients; (h / 1 rad)^2 / 6 in the turning ones
    nv = cdt.nv
    Kfd, Cfd = np.zeros((nv, nv)), np.zeros((nv, nv))
    for i in range(nv):
        e = np.zeros(nv)
        e[i] = h
        for out, dq, dv in ((Kfd, e, 0 * e), (Cfd, 0 * e, e)):
            out[:, i] = -(_passive(cdt, q + dq, v + dv) - _passive(cdt, q - dq, v - dv)) / (2 * h)
    scale = np.abs(K_s).max()
    assert np.abs(Kfd - (K_s + K_phi)).max() < 1e-7 * scale
    # without the angle's column it is not MuJoCo's (1.1e4 N/rad, 5e-6 of the stiffest entry)
    assert np.abs(Kfd - K_s).max() > 3e-6 * scale
    assert np.abs(Cfd - C_s).max() <= 1e-7 * max(np.abs(C_s).max(), 1.0)


def _passive(cdt, q, v):
    d = mujoco.MjData(cdt.model)
    saved = cdt.model.wrap_prm.copy()
    d.qpos[:], d.qvel[:] = q, v
    cdt.refresh(d)
    mujoco.mj_forward(cdt.model, d)
    cdt.model.wrap_prm[:] = saved
    return d.qfrc_passive.copy()


@pytest.mark.parametrize("term, deg, rpm, at_least", [
    ("K_phi", 17.0, 0.0, 1e-6),  # the side load deflects the turning springs: their angle column
    ("K_a", 90.0, 60.0, 1e-6),  # the reference is not a solution at a turned pose: M'(q) a*
    ("G", 90.0, 60.0, 3e-7),  # Coriolis / gyroscopic at 60 rpm (7e-7)
    ("G", 90.0, 600.0, 1e-6),
    ("K_b", 90.0, 600.0, 1e-6),  # centripetal: (Omega / omega)^2, visible at 600 rpm
])
def test_every_term_counts(stage, term, deg, rpm, at_least):
    cdt, _, _, f = stage
    q, v = _state(stage, deg, rpm)
    T = turning_terms(cdt, q, v, f)
    dq, dv = _perturbations(cdt, 7)
    ref = _mujoco_change(cdt, q, v, f, dq, dv)
    err = _energy_norm(T.M, T.acceleration(dq, dv, drop=(term,)) - ref) / _energy_norm(T.M, ref)
    assert err.max() > at_least


def test_the_start_pose_equations_miss_the_turning_inertia(stage):
    """What the linear scheme steps today (the start pose's M, C, K with the turning tendons followed) against
    MuJoCo at the same turned states: right at the start pose, 71 % off at 90 degrees (60 rpm), and the whole
    miss is the mass matrix held at the start."""
    cdt, q0, u, f = stage
    rpm = 60.0
    v0 = u * rpm * 2 * np.pi / 60
    lm = LinearEquations(cdt, q0, v0).following()
    tt = lm.turning_parts
    wa = v0[cdt.turning_angles()[0]]

    def start_pose_equations(t, e, de):  # (its acceleration at the state q0 + v0 t + e, v0 + de)
        g = np.zeros(cdt.nv)
        g[tt.dofs] = tt.force(tt.J(tt.q0a + tt.v0a * t + e[tt.angles]), e[tt.dofs], de[tt.dofs])
        return lm.F0 + f - lm.K @ e - lm.C @ de + g

    misses = {}
    for deg in (0.0, 90.0):
        t = np.deg2rad(deg) / wa
        q, v = q0 + v0 * t, v0
        T = turning_terms(cdt, q, v, f)
        dq, dv = _perturbations(cdt, 3)
        ref = _mujoco_change(cdt, q, v, f, dq, dv)
        dF = np.array([0.5 * (start_pose_equations(t, a, b) - start_pose_equations(t, -a, -b)) for a, b in zip(dq, dv)])
        norm = _energy_norm(T.M, ref)
        misses[deg] = (_energy_norm(T.M, np.linalg.solve(lm.M, dF.T).T - ref) / norm).max()
        with_turning_mass = (_energy_norm(T.M, np.linalg.solve(T.M, dF.T).T - ref) / norm).max()
        assert with_turning_mass < 1e-4  # the force side is nearly right: what is left is G, K_b, K_a at the start
    assert misses[0.0] < 1e-6
    assert 0.6 < misses[90.0] < 0.8  # measured 0.71


def test_the_frozen_inertia_moves_the_frequencies(stage):
    """MuJoCo's frequencies do not depend on the carrier angle (isotropic supports); the start pose's mass matrix
    with the turned springs (the followed map's undamped equations) moves an in-band translational pair from
    727.3 to 696.6 Hz at 90 degrees (-4.2 %), and the stiffest by up to 9 %."""
    cdt, q0, u, f = stage

    def freqs(M, K):
        w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
        return np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)

    T0 = turning_terms(cdt, q0, 0 * q0, f)
    T = turning_terms(cdt, q0 + np.pi / 2 * u, 0 * q0, f)
    f0, f90, frozen = freqs(T0.M, T0.K_s), freqs(T.M, T.K_s), freqs(T0.M, T.K_s)
    el = f0 > 1.0
    assert np.abs(f90[el] / f0[el] - 1).max() < 1e-9
    shift = np.abs(frozen[el] / f90[el] - 1)
    assert 0.08 < shift.max() < 0.1
    assert 0.03 < shift[f90[el] < 1500.0].max() < 0.05


def test_the_terms_are_low_order_harmonics_of_the_carrier_angle(stage):
    """The series of ``periodic_terms`` (4 harmonics) reproduce MuJoCo's terms off the sampling grid."""
    cdt, q0, u, f = stage
    pt = periodic_terms(cdt, q0, u * 2 * np.pi, f, harmonics=4, check_at=0.3)
    for name, r in pt.residual.items():
        assert r < 1e-6, name


def test_the_speed_hessian_leaves_out_only_pairs_off_a_common_path(stage):
    """``bias_velocity_hessian`` differences only the DOF pairs on one path to the root (``tree_related``): the bias
    force of a body is quadratic in the speeds on its own path, so every other pair's second difference is round-off.
    At a turned, spinning state of Lin & Parker every spin's full column set, differenced as before, reads at most
    1e-12 of the largest entry off the related pairs and the same numbers on them."""
    from mjdrive.analysis.turning import SPIN_STEP, bias_velocity_hessian, tree_related

    cdt, *_ = stage
    m = cdt.model
    q, v = _state(stage, 17.0, 60.0)
    v = v + np.random.default_rng(3).standard_normal(m.nv)
    spins = [i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")]
    related = tree_related(m)
    assert np.array_equal(related, related.T) and related.diagonal().all()
    for j in range(m.nv):  # a DOF's parent (the joint before it in its body, or its parent body's last) is related
        assert m.dof_parentid[j] < 0 or related[j, m.dof_parentid[j]]
    H = bias_velocity_hessian(cdt, q, v, spins)
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)

    def bias(u):
        out = np.zeros(m.nv)
        d.qvel[:] = u
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, out)
        return out

    h, eye = SPIN_STEP, np.eye(m.nv)
    full = np.array([[(bias(v + h * eye[s] + h * eye[j]) - bias(v + h * eye[s]) - bias(v + h * eye[j]) + bias(v))
                      / (h * h) for j in range(m.nv)] for s in spins]).transpose(0, 2, 1)
    top = np.abs(full).max()
    off = ~related[spins][:, None, :].repeat(m.nv, axis=1)
    assert off.any() and np.abs(full[off]).max() <= 1e-12 * top and not H[off].any()
    assert np.allclose(H[~off], full[~off], rtol=0, atol=1e-12 * top)
