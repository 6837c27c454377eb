"""The exponential collocation at the Gauss nodes (mjdrive.transient.gauss_follow.exp_collocation, the followed map's
``exponential`` option).

Claims checked against independent numbers:
- its stage and end maps of the forces are the integrals h int_0^{c} exp((c - tau) z) l_j(tau) dtau (scipy's adaptive
  quadrature), for small, moderate, stiff and oscillating z and for a non-normal 2 x 2 block, to 1e-10;
- a single root, undamped and damped, under a force linear in time (what the 2 node interpolation holds exactly) is
  stepped exactly: 1000 steps against the closed-form solution, to 1e-12;
- the followed map at the start pose (no turning difference g) maps every root with |s h| <= ``EXP_STIFF`` to exp(s h)
  to 1e-10, where the Gauss rule's map is its Pade root R(s h);
- with the carrier turned (H frozen there: benchmarks/exp_collocation.py's one-step map, against the turned pose's own
  linearisation), the exponential collocation of every root is first-order-like where the stiff mesh modes have
  |s h| >> 1 (order reduction: g couples the in-band modes to them): 4.85e-2 against the Gauss rule's 3e-4, while
  the stiff roots by the Gauss rule (``EXP_STIFF``) give in-band errors below the Gauss rule's (Lin & Parker, 1e-4 s).
"""

import numpy as np
import pytest
from conftest import model_path
from scipy.integrate import quad
from test_gauss_follow import rk4_forces, side_load  # noqa: F401  (the fixture)

import mjdrive as md
from mjdrive.analysis.linear import operating_point
from mjdrive.transient.gauss_follow import (EXP_STIFF, exp_collocation, gauss_errors, gauss_tableau, held_map,
                                            held_root_errors, held_rule_errors, lagrange_coefficients)
from mjdrive.transient.gauss_follow import GaussFollowingMap
from mjdrive.transient.linear_map import LinearEquations
from mjdrive.transient.probes import element_error

_, _, C_NODES = gauss_tableau(2)
LAG = lagrange_coefficients(C_NODES)


def _quad(f, a, b):
    re = quad(lambda t: f(t).real, a, b, limit=400, epsabs=1e-13, epsrel=1e-11)[0]
    im = quad(lambda t: f(t).imag, a, b, limit=400, epsabs=1e-13, epsrel=1e-11)[0]
    return re + 1j * im


@pytest.mark.parametrize("z", [1e-7j, 0.3j, -0.01 + 0.5j, 2.0j, -300 + 2j, 40j])
def test_the_force_maps_are_the_phi_integrals(z):
    h = 1e-3
    S, Q, R, E = exp_collocation(np.array([[[z]]]), h)
    lag = [np.polynomial.Polynomial(LAG[j]) for j in range(2)]
    for i, ci in enumerate(C_NODES):
        assert S[i][0, 0, 0] == pytest.approx(np.exp(ci * z), rel=1e-13)
        for j in range(2):
            ref = h * _quad(lambda t: np.exp((ci - t) * z) * lag[j](t), 0.0, ci)
            assert abs(Q[i][j][0, 0, 0] - ref) <= 1e-10 * abs(ref), (i, j)
    assert R[0, 0, 0] == pytest.approx(np.exp(z), rel=1e-13)
    for j in range(2):
        ref = h * _quad(lambda t: np.exp((1 - t) * z) * lag[j](t), 0.0, 1.0)
        assert abs(E[j][0, 0, 0] - ref) <= 1e-10 * abs(ref)


def test_the_force_maps_of_a_non_normal_block():
    """The rigid block's form: a dense (here non-normal) matrix, its integrals by quadrature of expm entry by entry."""
    from scipy.linalg import expm

    X, h = np.array([[-0.2, 1.0], [0.0, 0.05]]), 2e-3
    S, Q, R, E = exp_collocation(X.astype(complex), h)
    lag = [np.polynomial.Polynomial(LAG[j]) for j in range(2)]
    assert np.abs(R - expm(X)).max() < 1e-14
    for j in range(2):
        for a in range(2):
            for b in range(2):
                ref = h * _quad(lambda t: complex(expm((1 - t) * X)[a, b] * lag[j](t)), 0.0, 1.0)
                assert abs(E[j][a, b] - ref) <= 1e-10 * max(abs(ref), h * 1e-3)


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_a_root_under_a_linear_force_is_stepped_exactly(zeta):
    """y' = s y + a + b t: the collocation interpolates the force at the two nodes, which holds a linear force exactly;
    with the homogeneous part exact, 1000 steps equal the closed form to 1e-12 (the Gauss rule: its Pade root's phase
    error, 1e-5 here)."""
    w = 2 * np.pi * 80.0
    s = w * (-zeta + 1j * np.sqrt(1 - zeta ** 2))
    a, b, h, n = 0.3 - 0.1j, 2.0 + 1j, 1e-3, 1000
    S, Q, R, E = exp_collocation(np.array([[[s * h]]]), h)
    y, y0 = 1.0 + 0j, 1.0 + 0j
    for k in range(n):
        u = [a + b * (k + c) * h for c in C_NODES]
        y = R[0, 0, 0] * y + sum(E[j][0, 0, 0] * u[j] for j in range(2))
    t = n * h
    # y(t) = e^{st} (y0 + a/s + b/s^2) - a/s - b t/s - b/s^2
    exact = np.exp(s * t) * (y0 + a / s + b / s ** 2) - a / s - b * t / s - b / s ** 2
    assert abs(y - exact) < 1e-12 * max(1.0, abs(exact))
    assert abs(gauss_errors(np.array([w * 1j]), h)[0][0]) > 1e-5  # what the Gauss rule's root would have added


@pytest.fixture(scope="module")
def lin_parker():
    cdt = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    v0 = np.zeros(cdt.nv)
    lm = LinearEquations(cdt, operating_point(cdt, {"s1": 0.0}), v0).following()
    qt = operating_point(cdt, {"s1": 1.0})
    st = LinearEquations(cdt, qt, v0).s  # the turned pose's own roots
    return cdt, lm, qt, st[(st.imag > 1.0) & (st.imag < 2 * np.pi * 1500)]


def test_at_the_start_pose_the_bulk_is_exact(lin_parker):
    cdt, lm, _, _ = lin_parker
    h = 1e-4
    mu = np.linalg.eigvals(held_map(lm, h, lm.turning_parts.q0a, EXP_STIFF))
    s = lm.s[np.abs(lm.s * h) <= EXP_STIFF]
    s = np.concatenate([s, s.conj()])
    assert len(s) >= 10
    for x in s:  # 1e-10: the eigenvalues of the 84 x 84 one-step map (measured 1.8e-12)
        assert np.abs(mu - np.exp(x * h)).min() < 1e-10
    mu_g = np.linalg.eigvals(held_map(lm, h, lm.turning_parts.q0a, 0.0))  # the Gauss rule: its Pade root
    top = s[np.argmax(np.abs(s))]
    assert np.abs(mu_g - np.exp(top * h)).min() > 1e-6


def test_turned_the_exponential_collocation_of_stiff_roots_loses_order(lin_parker):
    """At 1e-4 s the mesh modes (13 kHz) have |s h| 8: every root exponential, the in-band errors are 1e-2 (the Gauss
    rule's 3e-4); the stiff roots by the Gauss rule, the in-band errors are at most 0.2 of the Gauss rule's (measured
    0.126 of it); at 1e-5 s (|s h| 0.8) every root exponential converges (1.15e-6, from 4.85e-2 at 1e-4 s)."""
    cdt, lm, qt, osc = lin_parker
    ang = qt[lm.turning_parts.angles]
    h = 1e-4
    assert np.abs(lm.s).max() * h > 5
    gauss = np.abs(held_root_errors(held_map(lm, h, ang, 0.0), osc, h)[0])
    every = np.abs(held_root_errors(held_map(lm, h, ang, np.inf), osc, h)[0])
    split = np.abs(held_root_errors(held_map(lm, h, ang, EXP_STIFF), osc, h)[0])
    assert every.max() > 1e-2 and every.max() > 30 * gauss.max(), (every, gauss)
    assert split.max() < 0.2 * gauss.max(), (split, gauss)
    top = every.max()
    h = 1e-5
    every = np.abs(held_root_errors(held_map(lm, h, ang, np.inf), osc, h)[0])
    assert every.max() < 1e-4 * top, every  # measured 1.15e-6 against 4.85e-2: converging, at |s h| 0.8 of the stiffest


def test_its_error_against_mujocos_rk4_on_a_turning_carrier(side_load):
    """The side-load case (tests/test_gauss_follow.py: the carrier at 60 rpm, a ground-fixed side force whose planet
    shares turn with it) over 0.1 s: the element-scaled in-band error against MuJoCo's RK4 at 2.5e-6 s of the
    exponential collocation (``EXP_STIFF``) and of the Gauss rule at the same steps. Measured: exp 2.70e-2, 5.22e-4,
    2.74e-5 and Gauss 2.73e-2, 1.80e-3, 1.15e-4 at 1.6e-4, 8e-5, 4e-5 s: the exponential's 52 and 19 per halving, 3.5
    and 4.2 times below the Gauss rule's where the in-band roots have |s h| <= 1 (at 1.6e-4 s most do not: equal)."""
    cdt, q0, v0, f, lm = side_load
    T, out, h_ref = 0.1, 1.6e-4, 2.5e-6
    brec, forces, names, Yr = rk4_forces(cdt, q0, v0, f, h_ref, T, out)
    lf = lm.following()
    errors = {0.0: [], EXP_STIFF: []}
    for h in (1.6e-4, 8e-5, 4e-5):
        n = int(round(T / h))
        t = h * np.arange(n + 1)
        keep = np.arange(0, n + 1, int(round(out / h)))
        F = np.ascontiguousarray(np.broadcast_to(f, (n + 1, cdt.nv)))
        for ex in errors:
            gm = GaussFollowingMap(lf, h, exponential=ex)
            W = gm.run(lf.to_w(q0, v0, 0.0), F, keep, t, np.broadcast_to(f, (n, gm.stages, cdt.nv)))[0]
            Q, V = lf.physical(W, t[keep])
            errors[ex].append(element_error(t[keep], brec.values(Q, V, np.zeros_like(V))[:, forces], t[keep], Yr,
                                            names, 1500.0)[0])
    e, g = np.array(errors[EXP_STIFF]), np.array(errors[0.0])
    assert np.all(e[:-1] / e[1:] > 12), errors  # h^4: 16 per halving
    assert np.all(e <= 1.01 * g) and np.all(e[1:] < g[1:] / 2), errors


def _stepped_held_map(lm, h, angles, exponential):
    """``held_map`` the long way: the map's own steps (``GaussFollowingMap.run``, one step) from each basis state of
    x = (eta, eta'), the turning angles set to ``angles`` and their rows zeroed, no loads or preload; the zero state's
    step subtracted (an affine part: none expected)."""
    import copy

    fm = GaussFollowingMap(lm, h, exponential=exponential)
    fm.tt = tt = copy.copy(lm.turning_parts)
    tt.q0a = np.array(angles, float)
    fm.O[2 * fm.nr:] = 0.0
    tt.f0, tt.q0R, tt.L0 = 0 * tt.f0, 0 * tt.q0R, 0 * tt.L0
    F0, lm.F0 = lm.F0, 0 * lm.F0
    nv, n2 = lm.cdt.nv, 2 * lm.n
    z = np.zeros((2, nv))

    def step(w):
        return (lm.P_out @ fm.run(w, z, np.array([1]), np.array([0.0, h]), np.zeros((1, fm.stages, nv)))[0][0]).real

    try:
        x0 = step(np.zeros(lm.P_inv.shape[0], complex))
        X = np.column_stack([step(lm.P_inv[:, i]) - x0 for i in range(n2)])
    finally:
        lm.F0 = F0
    return X, x0


@pytest.mark.parametrize("exponential", [0.0, EXP_STIFF])
def test_the_held_map_is_the_maps_own_steps(side_load, exponential):
    """The closed-form one-step matrix the eigen probe measures (``held_map``) against the map stepped from each basis
    state, on the side-load case's equations (spinning at 60 rpm, loaded), the carrier turned 1 rad."""
    cdt, q0, v0, f, lm = side_load
    lf = lm.following()
    h = 8e-5
    ang = lf.turning_parts.q0a + 1.0
    X = held_map(lf, h, ang, exponential)
    Xs, x0 = _stepped_held_map(lf, h, ang, exponential)
    assert np.abs(X - Xs).max() <= 1e-9 * np.abs(Xs).max(), np.abs(X - Xs).max() / np.abs(Xs).max()
    assert np.abs(x0).max() <= 1e-9 * np.abs(Xs).max()


def test_turned_the_exponential_collocation_grows(lin_parker):
    """The followed map's stability rests on the Gauss rule being a Runge-Kutta method of the whole held system (its
    map R(h A), A-stable); the exponential collocation is not a function of A alone, and with the carrier turned 2 rad
    (g as large as the mesh stiffness) it grows: |mu| = 1 + 0.023 per step at 1e-4 s with the stiff roots by the Gauss
    rule, 1 + 7.6 with every root exponential, where the Gauss rule's largest is its rigid drift's (1 + 3e-8).
    ``held_rule_errors``' growth, which the eigen probe of ``linear-gauss-exp`` refuses."""
    cdt, lm, _, _ = lin_parker
    ang = operating_point(cdt, {"s1": 2.0})[lm.turning_parts.angles]
    h = 1e-4
    mu_g = np.abs(np.linalg.eigvals(held_map(lm, h, ang, 0.0))).max()
    assert mu_g < 1 + 1e-7
    for ex, least in ((EXP_STIFF, 1e-2), (np.inf, 1.0)):
        growth = held_rule_errors(lm, h, ang, ex, 1500.0)[3]
        assert growth > least, (ex, growth)
    assert held_rule_errors(lm, h, ang, 0.0, 1500.0)[3] == 0.0


def test_the_probe_states_at_least_what_other_turns_measure(tmp_path):
    """``linear-gauss-exp`` on the side-load case (Lin & Parker, the carrier at 60 rpm over 0.5 s), its probes at
    4e-5 s (the search's own choice fails its response probe at 7.1e-5 s, 0.0123, and stops), and the frequency error each in-band mode's probe entry states (``held_errors``: the run's turns,
    times ``HELD_SAFETY``) against what the held map measures at six other carrier angles over the revolution: stated
    >= measured for every mode (to the eigenvalues' roundoff, 1e-10); the stated growth is zero there and so is the
    measured one."""
    import yaml
    from conftest import MODELS

    from mjdrive.description.case import load_case
    from mjdrive.transient.run import prepare

    case = yaml.safe_load((MODELS / "cases" / "seed_grid_fault.yaml").read_text())
    case.update(level="rigid", duration=0.5)
    case["generator"]["torque_signal"] = {"constant": -5.0}
    case["loads"] = [{"component": "carrier", "force": [{"constant": 2000.0}, None, None]}]
    case["initial"] = {"component": "@input", "speed_rpm": 60.0}
    case["rotor"] = {"component": "@input", "speed_rpm": 60.0}
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(case))
    c, cdir = load_case(path)
    p = prepare(md.load_model(model_path("lin_parker_1999_n4")), c, cdir, integrator="linear-gauss-exp", time_step=4e-5)
    st = p.step
    assert st.integrator == "linear-gauss-exp" and st.measured["held_growth_per_step"] <= 1e-8, st.measured
    h, lm = st.dt, st.linear_model
    stated = {round(x["frequency_hz"], 6): x["frequency_error"] for x in st.probe}
    fs = np.array(list(stated))
    assert len(fs) >= 5
    q0 = lm.q0[lm.turning_parts.angles]
    for turn in (0.4, 1.3, 2.2, 3.3, 4.4, 5.6):
        s, fe, _, growth = held_rule_errors(lm, h, q0 + turn, EXP_STIFF, 1.05 * st.bandwidth_hz)
        assert growth <= 1e-8, (turn, growth)
        for x, e in zip(s, fe):
            k = np.argmin(np.abs(fs - x.imag / (2 * np.pi)))
            if abs(fs[k] - x.imag / (2 * np.pi)) <= 0.05 * fs[k]:
                assert abs(e) <= stated[fs[k]] + 1e-10, (turn, fs[k], e, stated[fs[k]])  # + the eigenvalues' roundoff
