"""The quasi-static state a run or a probe window starts from depends on its loads only, not on the pose at which
an earlier probe or run left the model's carrier-dependent tendon coefficients (they were read as found: a probe
window's reference and its candidate then started from states 3.6e-6 rad apart, which read 14 % of a ring bolt's
force swing on the NREL free-rotor grid loss)."""

import mujoco
import numpy as np
from conftest import model_path

import mjdrive as md
from mjdrive.analysis.steady import at_pose, quasi_static_state, rigid_rotation, steady_spin_state
from mjdrive.transient.loop import initial_state


def _stage():
    cdt = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    assert cdt.has_rotating_coefficients()
    f = np.zeros(cdt.nv)
    f[cdt.components["carrier"].dofs["x"]] = 2.0e3  # a ground-fixed side load: it strains the turning tendons
    f[cdt.components["sun"].dofs["spin"]] = -5.0
    return cdt, f


def _turn_coefficients(cdt, angle: float) -> np.ndarray:
    d = mujoco.MjData(cdt.model)
    d.qpos[cdt.components["carrier"].dofs["spin"]] = angle
    cdt.refresh(d)
    return cdt.model.wrap_prm.copy()


def test_a_runs_start_state_does_not_depend_on_the_coefficients_left_in_the_model():
    cdt, f = _stage()
    spin = rigid_rotation(cdt, "carrier") * 10.0
    q_ref, _ = initial_state(cdt, None, spin, lambda t: f[None, :].repeat(len(t), 0), 0.0)
    for angle in (0.7, 2.1):
        left = _turn_coefficients(cdt, angle)
        q, _ = initial_state(cdt, None, spin, lambda t: f[None, :].repeat(len(t), 0), 0.0)
        assert np.abs(q - q_ref).max() <= 1e-12 * np.abs(q_ref).max()
        np.testing.assert_array_equal(cdt.model.wrap_prm, left)  # the caller's coefficients as they were
    # the turned coefficients are not the zero pose's (else this test would prove nothing)
    assert np.abs(_turn_coefficients(cdt, 2.1) - _turn_coefficients(cdt, 0.0)).max() > 1e-3


def test_quasi_static_state_takes_the_callers_coefficients_and_leaves_them_as_they_were():
    """A peak's quasi-static value is taken with the coefficients of the peak's pose (the run's summary)."""
    cdt, f = _stage()
    spin = rigid_rotation(cdt, "carrier") * 10.0
    with at_pose(cdt):
        q0 = quasi_static_state(cdt, f, qvel=spin)
    left = _turn_coefficients(cdt, 2.1)
    q = quasi_static_state(cdt, f, qvel=spin)
    np.testing.assert_array_equal(cdt.model.wrap_prm, left)
    assert np.abs(q - q0).max() > 1e-3 * np.abs(q0).max()  # the turned pose's coefficients were used


def test_steady_spin_state_does_not_depend_on_the_coefficients_left_in_the_model():
    cdt, _ = _stage()
    kw = dict(component="carrier", speed=20.0, torques={})
    q_ref = steady_spin_state(cdt, **kw).qpos
    left = _turn_coefficients(cdt, 1.3)
    q = steady_spin_state(cdt, **kw).qpos
    assert np.abs(q - q_ref).max() <= 1e-12 * max(np.abs(q_ref).max(), 1e-300)
    np.testing.assert_array_equal(cdt.model.wrap_prm, left)


def test_a_reused_rigid_basis_solves_as_the_eigen_decomposition_does():
    """At a turned pose with the first pose's rigid basis (a run's summary), the shifted Cholesky path
    (`steady._StaticSolver`) gives the eigen path's minimum-norm, inertia-relieved deflection."""
    from mjdrive.analysis import steady

    cdt, f = _stage()
    f = f + np.random.default_rng(3).normal(scale=50.0, size=cdt.nv)  # loads on every DOF, rigid parts too
    rigid = []
    quasi_static_state(cdt, f, rigid=rigid)  # the first pose: the eigen path, its rigid basis kept
    _turn_coefficients(cdt, 0.7)
    M, K = steady.mass_matrix(cdt), steady.analytic_matrices(cdt)[0]
    reused = steady._StaticSolver(cdt, M, K, rigid[0])
    fresh = steady._StaticSolver(cdt, M, K)
    assert reused.chol is not None and fresh.chol is None
    fr = reused.T.T @ f
    a, b = reused.solve(reused.relieve(fr)), fresh.solve(fresh.relieve(fr))
    assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()


def test_a_runs_start_state_is_balanced_on_mujocos_own_forces():
    """The statics take the coefficients of the zero pose; the run starts at the deflected pose, where the turning
    meshes' lines of action have turned with the carrier's twist. What MuJoCo's forces leave out of balance there
    (M qacc of ``mj_forward``, the coefficients refreshed at the start state, its rigid part relieved) would still
    deflect the Lin & Parker stage by 3.1e-10 m of its 9.1e-5 m start deflection before the Newton steps of
    ``loop._balanced``, 6e-21 m after (NREL 5 MW at rated: 550 N out of balance at the ls ring, which rang its
    modes above the band from t = 0)."""
    from mjdrive.analysis.linear import computed_mass

    cdt, f = _stage()
    spin = rigid_rotation(cdt, "carrier") * 10.0

    def loads(t):
        return f[None, :].repeat(len(t), 0)

    def left(q):  # the deflection MuJoCo's out-of-balance force at q would still cause
        m, d = cdt.model, mujoco.MjData(cdt.model)
        d.qpos[:], d.qvel[:] = q, spin
        with at_pose(cdt):
            cdt.refresh(d)
            d.qfrc_applied[:] = f
            mujoco.mj_forward(m, d)
            return float(np.abs(quasi_static_state(cdt, computed_mass(m, d) @ d.qacc)).max())

    q, v = initial_state(cdt, None, spin, loads, 0.0)
    with at_pose(cdt):
        statics = quasi_static_state(cdt, f, qvel=spin)  # the start before the Newton steps
    scale = float(np.abs(q).max())
    assert left(statics) > 1e-6 * scale  # out of balance before (3.4e-6 of the deflection)
    assert left(q) <= 1e-12 * scale
    np.testing.assert_array_equal(v, spin)
