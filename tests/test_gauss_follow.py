"""The followed map by Gauss-Legendre collocation (mjdrive.transient.gauss_follow, the scheme ``linear-gauss``).

Claims checked against independent numbers:
- its root is the (2, 2) Pade approximant of exp(z) and its per-root errors (``gauss_errors``, what the step choice's
  accuracy and accumulated-phase bounds take) are those of that root: frequency error -(omega h)^4 / 720 + ..., no
  amplitude change of an undamped mode;
- the map's own roots at a turned pose (the one-step map of Lin & Parker's stage with the carrier turned 1 rad and held)
  are R(s h) of the continuous roots s of that pose's equations, built independently (``LinearEquations`` there), and
  none lies outside the unit circle (to 1e-8) at a step where the stiffest mode has omega h >> 2 (A-stability);
- over 0.2 s of the side-load case (the carrier at 60 rpm, a ground-fixed side force: each planet's share turns with
  it) its element-scaled in-band error against MuJoCo's RK4 at 2.5e-6 s falls as h^4 (measured 0.0273, 0.0018, 1.15e-4
  at 1.6e-4, 8e-5, 4e-5 s; the trapezoidal followed map at the same steps 0.80, 0.35, 0.098, as h^2).
"""

import numpy as np
import pytest
import yaml
from conftest import MODELS, model_path

import mjdrive as md
from mjdrive.analysis.turning import mujoco_rk4
from mjdrive.description.case import load_case
from mjdrive.transient.angle_follow import FollowingMap, trapezoid_errors
from mjdrive.transient.block import BlockRecorder
from mjdrive.transient.gauss_follow import GaussFollowingMap, gauss_errors, gauss_mode_errors, gauss_root
from mjdrive.transient.inputs import Loads
from mjdrive.transient.linear_map import LinearEquations, LinearMap
from mjdrive.transient.loop import initial_state
from mjdrive.transient.probes import element_error
from mjdrive.transient.recorder import make_recorder


@pytest.mark.parametrize("wh", [0.05, 0.3, 1.0])
def test_the_root_and_its_errors_are_the_pade_approximants(wh):
    z = 1j * wh
    assert gauss_root(np.array([z]))[0] == pytest.approx((1 + z / 2 + z * z / 12) / (1 - z / 2 + z * z / 12), rel=1e-13)
    w = 2 * np.pi * 50.0
    fe, ae = gauss_errors(np.array([1j * w]), wh / w)
    exact = 2 * np.arctan((wh / 2) / (1 - wh ** 2 / 12)) / wh - 1  # arg of the Pade root
    assert fe[0] == pytest.approx(exact, rel=1e-9)
    assert abs(fe[0] + wh ** 4 / 720) < wh ** 6 / 1000  # the leading term; the next is (omega h)^6 / 4480 ... 1/2000
    assert abs(ae[0]) < 1e-9  # |R(i y)| = 1
    zeta = 0.05
    s = w * (-zeta + 1j * np.sqrt(1 - zeta ** 2))
    _, ad = gauss_errors(np.array([s]), wh / w)
    mu = gauss_root(np.array([s * wh / w]))[0]
    steps = 1 / (zeta * w) / (wh / w)
    assert ad[0] == pytest.approx(np.abs(mu) ** steps / np.exp(s.real * wh / w * steps) - 1, rel=1e-9, abs=1e-12)
    fo, ao = gauss_mode_errors(np.array([50.0, 50.0]), np.array([0.0, 1.5]), wh / w)  # an overdamped mode: zero
    assert fo[0] == pytest.approx(fe[0]) and fo[1] == 0.0 and ao[1] == 0.0


def _turned_map(cdt, lm, h, turn):
    """The one-step map X (2n, 2n) in the state x = (eta, eta') of the Gauss followed map with the carrier turned by
    ``turn`` and held there (no rate), the equations homogeneous and linear (the spin speed terms, quadratic in the
    state, left out)."""
    lm.spin_terms = None
    fm = GaussFollowingMap(lm, h)
    fm.tt.q0a = fm.tt.q0a + turn
    fm.O[2 * fm.nr:] = 0.0  # the angle rows: the pose held
    fm.tt.f0, fm.tt.q0R, fm.tt.L0 = 0 * fm.tt.f0, 0 * fm.tt.q0R, 0 * fm.tt.L0
    lm.F0 = 0 * lm.F0
    n2 = 2 * lm.n
    X = np.empty((n2, n2))
    z = np.zeros((2, cdt.nv))
    for i in range(n2):
        W, _ = fm.run(lm.P_inv[:, i], z, np.array([1]), np.array([0.0, h]), np.zeros((1, fm.stages, cdt.nv)))
        X[:, i] = (lm.P_out @ W[0]).real
    return X


def test_the_maps_roots_at_a_turned_pose_are_its_formula_and_stable():
    cdt = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    v0, turn = np.zeros(cdt.nv), 1.0
    lm = LinearEquations(cdt, np.zeros(cdt.nv), v0).following()
    q = np.zeros(cdt.nv)
    q[cdt.turning_angles()] += turn
    s_turned = LinearEquations(cdt, q, v0).s  # the turned pose's own continuous roots (independent of the map)
    osc = s_turned[(s_turned.imag > 1.0) & (s_turned.imag < 2 * np.pi * 1500)]
    assert len(osc) >= 5
    h = 1e-4
    mu = np.linalg.eigvals(_turned_map(cdt, lm, h, turn))
    for s in osc:  # each in-band root: the map's nearest eigenvalue is R(s h), and so is its frequency error
        pred = gauss_root(np.array([s * h]))[0]
        got = mu[np.argmin(np.abs(mu - pred))]
        # 1e-7: two linearisations' roots (central differences) agree to ~4e-8 x h
        assert abs(got - pred) < 1e-7
        fe, _ = gauss_errors(np.array([s]), h)
        measured = np.angle(got) / (s.imag * h) - 1  # -2.0e-5 at 552 Hz to -3.0e-4 at 1091 Hz; formula within 0.6 %
        assert measured == pytest.approx(fe[0], rel=2e-2)
        assert abs(measured - trapezoid_errors(np.array([s]), h)[0][0]) > 10 * abs(fe[0])  # not the trapezoid's
    # A-stable: at 3e-3 s the stiffest mode's omega h is far beyond any explicit limit, and nothing grows
    h = 3e-3
    assert np.abs(lm.s).max() * h > 50
    mu = np.linalg.eigvals(_turned_map(cdt, lm, h, turn))
    mu = mu[np.argsort(np.abs(mu - 1.0))][lm.r:]  # the rigid block (a Jordan pair at 1) left out
    assert np.abs(mu).max() <= 1 + 1e-8


@pytest.fixture(scope="module")
def side_load(tmp_path_factory):
    """(cdt, q0, v0, f, lm): the side-load case (tests/test_angle_follow.py) at its quasi-static start at 60 rpm."""
    from mjdrive.transient.run import prepare

    case = yaml.safe_load((MODELS / "cases" / "seed_grid_fault.yaml").read_text())
    case.update(level="rigid", duration=1.0)
    case["generator"]["torque_signal"] = {"constant": -5.0}
    case["loads"] = [{"component": "carrier", "force": [{"constant": 2000.0}, None, None]}]
    case["initial"] = {"component": "@input", "speed_rpm": 60.0}
    case["rotor"] = {"component": "@input", "speed_rpm": 60.0}
    path = tmp_path_factory.mktemp("side") / "case.yaml"
    path.write_text(yaml.safe_dump(case))
    c, cdir = load_case(path)
    p = prepare(md.load_model(model_path("lin_parker_1999_n4")), c, cdir, unchecked=True, time_step=1e-5)
    loads = Loads(p.cdt, p.inputs, p.generator, p.flywheel, p.qvel0, p.rotor_speed, c.duration)
    q0, v0 = initial_state(p.cdt, p.generator, p.qvel0, loads, 0.0)
    return p.cdt, q0, v0, loads(np.zeros(1))[0], LinearEquations(p.cdt, q0, v0)


def rk4_forces(cdt, q0, v, f, h_ref, T, out):
    """(recorder's force evaluation, the mesh and bearing force columns, their names, MuJoCo's RK4 at h_ref over T
    from (q0, v) under f, those forces every ``out`` s): the reference the side-load tests compare with."""
    _, Qr, Vr = mujoco_rk4(cdt, q0, v, f, h_ref, T, int(round(out / h_ref)))
    brec = BlockRecorder(cdt, make_recorder(cdt, None))
    forces = [i for i, n in enumerate(brec.names) if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]
    return brec, forces, [brec.names[i] for i in forces], brec.values(Qr, Vr, np.zeros_like(Vr))[:, forces]


def test_its_error_against_mujocos_rk4_falls_as_h4(side_load):
    cdt, q0, v0, f, lm = side_load
    T, out, h_ref = 0.2, 1.6e-4, 2.5e-6
    brec, forces, names, Yr = rk4_forces(cdt, q0, v0, f, h_ref, T, out)
    lf = lm.following()
    errors = {"gauss": [], "trapezoid": []}
    for h in (1.6e-4, 8e-5, 4e-5):
        n = int(round(T / h))
        t = h * np.arange(n + 1)
        keep = np.arange(0, n + 1, int(round(out / h)))
        F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
        gm = GaussFollowingMap(lf, h)
        runs = {"gauss": gm.run(lf.to_w(q0, v0, 0.0), F, keep, t, np.broadcast_to(f, (n, gm.stages, cdt.nv)))[0],
                "trapezoid": FollowingMap(lf, h, LinearMap(lf, h)).run(lf.to_w(q0, v0, 0.0), F, keep, t)[0]}
        for k, W in runs.items():
            Q, V = lf.physical(W, t[keep])
            errors[k].append(element_error(t[keep], brec.values(Q, V, np.zeros_like(V))[:, forces], t[keep], Yr,
                                           names, 1500.0)[0])
    g, tr = np.array(errors["gauss"]), np.array(errors["trapezoid"])
    assert np.all(g[:-1] / g[1:] > 12), errors  # h^4: 16 per halving (measured 15.2, 15.6)
    assert np.all((tr[:-1] / tr[1:] > 2) & (tr[:-1] / tr[1:] < 5)), errors  # the trapezoidal rule's h^2
    assert g[-1] < 2e-4 and g[-1] < tr[-1] / 100, errors


def test_the_stage_solve_agrees_with_one_factorised_every_step(side_load):
    """The stage forces' solve, factorised once the angles move ``REFACTOR_RAD`` and refined from the last two steps'
    forces extrapolated, against the same map factorised at every step (an exact solve, two refinements), over 0.2 s
    with the carrier at 60 rpm (1.26 rad); and the steady spin's force F0, whose drive ``run`` takes once, against the
    same force given at every step and stage."""
    import copy

    cdt, q0, v0, f, lm = side_load
    lf = lm.following()
    h, n = 1.6e-4, 1250
    t = h * np.arange(n + 1)
    keep = np.arange(0, n + 1, 10)
    F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
    Fs = np.ascontiguousarray(np.broadcast_to(f, (n, 2, cdt.nv)))
    w0 = lf.to_w(q0, v0, 0.0)
    gm, gx = GaussFollowingMap(lf, h), GaussFollowingMap(lf, h)
    gx.refactor = -1.0  # factorised at every step
    W, G = gm.run(w0, F, keep, t, Fs)
    Wx, Gx = gx.run(w0, F, keep, t, Fs)
    assert gx.stats[1] == n and 5 < gm.stats[1] < n / 10, (gm.stats, gx.stats)
    assert np.abs(W - Wx).max() <= 1e-9 * np.abs(Wx).max()
    assert np.abs(G - Gx).max() <= 1e-8 * np.abs(Gx).max()
    Q, V = lf.physical(W, t[keep])
    assert np.ptp(Q[:, cdt.turning_angles()]) > 1.2  # the carrier turned
    l0 = copy.copy(lf)  # no steady force in the equations: F0 given with the loads instead
    l0.F0 = np.zeros_like(lf.F0)
    g0 = GaussFollowingMap(l0, h)
    W0, G0 = g0.run(w0, F + lf.F0, keep, t, Fs + lf.F0)
    assert np.abs(W0 - W).max() <= 1e-11 * np.abs(W).max()
    assert np.abs(G0 - G).max() <= 1e-9 * np.abs(G).max()


def test_after_a_speed_change_it_runs_as_mujoco_with_the_spin_speed_terms(side_load):
    """The side-load case started with every spin 10 % faster than the speed its equations are linearised about (the
    NREL 5 MW high-speed shaft's change after its grid fault), 0.1 s at 4e-5 s against MuJoCo's RK4 at 2.5e-6 s from
    the same state: the Gauss map with the spin speed terms (``angle_follow.SpinSpeedTerms``: the bias's quadratic part
    with a spin in it, explicit at each step's start and extrapolated to its stages) against the same map without them
    (its velocity terms those of the start speed: the planets' centrifugal and Coriolis forces of the speed change
    left out). Element-scaled in-band error at 1500 Hz of the planet bearings, which carry those forces: measured with
    1.8e-5, without 2.4e-4. (The central members' bearings, swings of 0.1 to 0.26 N, read 2.2e-2 to 3.6e-2 with and
    without alike: an error these terms do not touch.)"""
    cdt, q0, v0, f, lm = side_load
    spins = [i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")]
    v = v0.copy()
    v[spins] *= 1.1
    T, out, h_ref, h = 0.1, 1.6e-4, 2.5e-6, 4e-5
    _, Qr, Vr = mujoco_rk4(cdt, q0, v, f, h_ref, T, int(round(out / h_ref)))
    rec = make_recorder(cdt, None)
    brec = BlockRecorder(cdt, rec)
    forces = [i for i, n in enumerate(rec.names) if n.startswith("bearing/s1_planet") and n.endswith("_N")]
    names = [rec.names[i] for i in forces]
    assert len(names) == 12  # four planets' bearings, three components each
    Yr = brec.values(Qr, Vr, np.zeros_like(Vr))[:, forces]
    n = int(round(T / h))
    t = h * np.arange(n + 1)
    keep = np.arange(0, n + 1, int(round(out / h)))
    F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
    errors = {}
    for speeds in (True, False):
        lf = lm.following()
        if not speeds:
            lf.spin_terms = None
        gm = GaussFollowingMap(lf, h)
        assert (gm.spin_terms is not None) == speeds
        W = gm.run(lf.to_w(q0, v, 0.0), F, keep, t, np.broadcast_to(f, (n, gm.stages, cdt.nv)))[0]
        Q, V = lf.physical(W, t[keep])
        errors[speeds] = element_error(t[keep], brec.values(Q, V, np.zeros_like(V))[:, forces], t[keep], Yr, names,
                                       1500.0)[0]
    assert errors[True] < 4e-5, errors
    assert errors[False] > 5 * errors[True], errors


def test_a_kept_states_force_takes_the_spin_speed_terms_as_its_start_does(side_load):
    """At a kept state the turning inertia's force g depends on that state's accelerations, which the spin speed terms'
    force moves (as it moves them inside the steps, and as ``LinearStepper.start`` hands it to ``first`` with the
    loads). Lin & Parker turned to 90 degrees, spins 30 % fast, 200 steps of 1e-5 s: the run's kept g is ``first`` of
    the same state under the loads plus that force (before the fix it was ``first`` under the loads alone: 2.2e-5 at
    the start, 0.065 at the end, of |g| 1.4e4), and at the end it differs from ``first`` without the force by more than
    1e-6 of |g| (the test sees the term)."""
    cdt, q0, v0, f, lm = side_load
    lf = lm.following()
    spins = [i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")]
    t0 = np.deg2rad(90.0) / v0[cdt.turning_angles()[0]]
    q, v = q0 + v0 * t0, v0.copy()
    v[spins] *= 1.3
    h, n = 1e-5, 200
    t = t0 + h * np.arange(n + 1)
    keep = np.array([0, n])
    F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
    gm = GaussFollowingMap(lf, h)
    assert gm.spin_terms is not None
    W, G = gm.run(lf.to_w(q, v, t0), F, keep, t, np.broadcast_to(f, (n, gm.stages, cdt.nv)))
    d = gm.tt.dofs
    for j in range(len(keep)):
        fs = gm.spin_force(W[j], t[keep[j]])
        g_kept = G[j, d] - fs[d]  # the kept G holds the spin force on its own rows beside g
        g_with, g_without = gm.first(W[j], t[keep[j]], f + fs), gm.first(W[j], t[keep[j]], f)
        scale = np.abs(g_with).max()
        assert np.abs(g_kept - g_with).max() <= 1e-9 * scale
    assert np.abs(g_with - g_without).max() > 1e-6 * scale


@pytest.mark.parametrize("gauss", [True, False])
def test_the_spin_accelerations_are_the_backward_difference_kept_between_runs(side_load, gauss):
    """The spin terms' acceleration entries take a_s as the backward difference of the spin speeds over the last step
    (``angle_follow._spin_at``), kept on the map for its next run (the time loop steps a run block by block): after a
    run the map holds its last state's time and the spins' (V[n] - V[n-1]) / h from its own states, and the next run
    from there goes on from them (its first step's difference from the last block's state). Lin & Parker's side-load case with its spins
    accelerating (a 2 kN m torque on the sun beside the loads), 50 steps of 4e-5 s, both followed maps."""
    cdt, q0, v0, f, lm = side_load
    f = f.copy()
    f[cdt.dof_labels.index("sun:spin")] -= 2000.0
    lf = lm.following()
    sp = lf.spin_terms
    assert len(sp.aspins)
    h, n = 4e-5, 50
    t = h * np.arange(n + 1)
    F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
    keep = np.arange(n + 1)
    if gauss:
        m = GaussFollowingMap(lf, h)
        W = m.run(lf.to_w(q0, v0, 0.0), F, keep, t, np.broadcast_to(f, (n, m.stages, cdt.nv)))[0]
    else:
        m = FollowingMap(lf, h, LinearMap(lf, h))
        W = m.run(lf.to_w(q0, v0, 0.0), F, keep, t)[0]
    _, V = lf.physical(W, t)
    a = (V[-1] - V[-2])[sp.aspins] / h
    assert np.abs(a).max() > 1.0  # the spins accelerate
    assert m.spin.hist[0] == pytest.approx(t[-1], abs=1e-15) and m.spin.hist[1] == 1.0
    np.testing.assert_allclose(m.spin.alast, a, rtol=1e-6, atol=1e-9 * np.abs(a).max())
    if gauss:  # a block from the same state and time (the time loop's next one, before its first step): kept
        m.run(W[-1], F[-1:], np.array([0]), t[-1:], np.zeros((0, m.stages, cdt.nv)))
    else:
        m.run(W[-1], F[-1:], np.array([0]), t[-1:])
    np.testing.assert_allclose(m.spin.alast, a, rtol=1e-6, atol=1e-9 * np.abs(a).max())
    t2 = t[-1] + h * np.arange(2)  # the next block: its first step's difference from the last block's state
    if gauss:
        W2 = m.run(W[-1], F[-2:], np.array([0, 1]), t2, np.broadcast_to(f, (1, m.stages, cdt.nv)))[0]
    else:
        W2 = m.run(W[-1], F[-2:], np.array([0, 1]), t2)[0]
    V2 = lf.physical(W2, t2)[1]
    assert m.spin.hist[0] == pytest.approx(t2[-1], abs=1e-15)
    a2 = (V2[1] - V[-1])[sp.aspins] / h
    np.testing.assert_allclose(m.spin.alast, a2, rtol=1e-6, atol=1e-9 * np.abs(a2).max())


def test_after_the_nrel_grid_fault_the_accelerating_spins_keep_the_map_on_mujoco(tmp_path, monkeypatch):
    """The NREL 5 MW 1.5 kHz grid fault of ``benchmarks.contract_audit b1500_long`` cut to 0.2 s (2x rated at 0.1 s),
    the Gauss map at 8.33e-5 s unchecked against MuJoCo's RK4 at 1.389e-5 s (the turning coefficients refreshed every
    step), element-scaled in band over the 0.1 s after the fault (the swings of this 0.2 s run): with the spin terms'
    acceleration entries (the spins' accelerations, up to 530 rad/s^2 after the fault, through dM/dq of the displaced
    masses) 2.8e-5; without them 5.8e-4, an equation error at any step that grows to 1.3e-3 by 0.6 s on the 0.6 s
    run's swings (benchmarks/equation_residual.py)."""
    import functools

    from benchmarks.contract_audit import CASE, MODEL, _forces, _per_window, case_of
    from mjdrive.transient import linear_map, run_case
    from mjdrive.transient.angle_follow import SpinSpeedTerms

    case = case_of("b1500_long").model_copy(update={"duration": 0.2})
    dm = md.load_model(MODEL)
    kw = dict(case_dir=CASE.parent, unchecked=True, verify=False)
    run_case(dm, case, out_dir=tmp_path / "rk4", integrator="rk4", time_step=1.3888888888888888e-05, refresh_every=1,
             **kw)
    tr, names, Yr = _forces(tmp_path / "rk4")
    after = {}
    for acc in (True, False):
        monkeypatch.setattr(linear_map, "SpinSpeedTerms", functools.partial(SpinSpeedTerms, accelerations=acc))
        out = tmp_path / f"gauss_{acc}"
        run_case(dm, case, out_dir=out, integrator="linear-gauss", time_step=8.333333333333333e-05, **kw)
        t, _, Y = _forces(out)
        after[acc] = _per_window(t, Y, tr, Yr, names, case.bandwidth_hz)[1]
    assert after[True] < 6e-5, after
    assert after[False] > 3e-4, after
