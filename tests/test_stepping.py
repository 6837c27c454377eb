"""The stepping core's accuracy claims (mjdrive.transient.core, .probes, .stepping) against analytic numbers.

The implicit midpoint rule has the per-step rotation theta = 2 atan(omega h / 2) on an undamped mode (period
error -(omega h)^2 / 12 to leading order) and |mu| = 1 exactly (no amplitude error, bounded at any step);
generalized-alpha with rho_inf < 1 has spectral radius rho_inf as omega h -> infinity. No timing asserts.
"""

import mujoco
import numpy as np
import pytest
from conftest import model_path

import mjdrive as md
from mjdrive.analysis.modes import normal_modes
from mjdrive.transient.block import BlockRecorder
from mjdrive.transient.core import alpha_scheme, scheme_errors, step_for_accuracy
from mjdrive.transient.probes import eigen_probe, simulate
from mjdrive.transient.recorder import make_recorder
from mjdrive.transient.schemes import PASSED, Band, Failure, ProbeResult, get
from mjdrive.transient.stepping import (
    SPIN_RHO_LADDER,
    AccuracyBounds,
    Prover,
    RunError,
    _search,
    choose_step,
    probe_step,
)

F_KAHRAMAN = 2955.433098  # Hz, the torsional mesh mode of the Kahraman pair (tests/test_kahraman.py)


def midpoint_frequency_error(wh):
    return 2 * np.arctan(wh / 2) / wh - 1


@pytest.fixture(scope="module")
def kahraman():
    return md.build(md.load_model(model_path("kahraman_helical_pair")), level="torsional")


def free_vibration(cdt, scheme, h, n, amplitude=1e-6):
    """Modal coordinate of the elastic mode (n + 1,) of a free vibration released from its shape."""
    res = normal_modes(cdt)
    phi = res.shapes[:, 1]
    Q, V = simulate(cdt, scheme, h, n, amplitude * phi / np.abs(phi).max(), np.zeros(cdt.nv),
                    lambda t: np.zeros((len(t), cdt.nv)))
    return Q @ (res.linear.M @ phi), Q, V, res.linear


def fit_rotation(x):
    """(per-step rotation theta, per-step amplitude factor) of a sampled (damped) sinusoid (exact fit)."""
    X = np.column_stack([x[1:-1], x[:-2]])
    a1, a2 = np.linalg.lstsq(X, x[2:], rcond=None)[0]
    rho = np.sqrt(-a2)
    return float(np.arccos(a1 / (2 * rho))), float(rho)


def test_midpoint_theory_is_the_known_formula():
    s = alpha_scheme(1.0)
    assert (s.alpha_m, s.alpha_f, s.gamma, s.beta, s.substep) == (0.5, 0.5, 0.5, 0.25, 0.5)
    for wh in (0.1, 0.3, 0.5, 2.0, 20.0):
        e = scheme_errors(s, wh)
        assert e["frequency_error"] == pytest.approx(midpoint_frequency_error(wh), rel=1e-9)
        assert abs(e["amplitude_change_per_100_periods"]) < 1e-9 and e["spectral_radius"] == pytest.approx(1.0, abs=1e-12)
    assert midpoint_frequency_error(0.3) == pytest.approx(-(0.3**2) / 12, rel=0.02)  # -(omega h)^2 / 12


def test_rho_inf_knob_damps_out_of_band_and_reports_its_in_band_cost():
    for rho in (0.95, 0.9, 0.8):
        s = alpha_scheme(rho)
        assert scheme_errors(s, 1e5)["spectral_radius"] == pytest.approx(rho, abs=5e-3)
        inband = scheme_errors(s, 0.245)
        assert abs(inband["frequency_error"]) < 6e-3
        assert -0.01 < inband["amplitude_change_per_100_periods"] < 0  # a loss, and within the 1 % bound
    # the step rule keeps both default bounds for an undamped mode at the band edge
    h = step_for_accuracy(alpha_scheme(1.0), 1500.0)
    assert abs(midpoint_frequency_error(2 * np.pi * 1500 * h)) == pytest.approx(5e-3, rel=1e-3)


def test_core_at_the_chosen_step_keeps_frequency_and_amplitude_of_a_known_mode(kahraman):
    """Kahraman's 2955 Hz mesh mode inside a 3 kHz band: the core's step from the band, and a free vibration
    at that step turns at 2 atan(omega h / 2) per step and keeps its amplitude over 100 periods."""
    c = kahraman
    choice = choose_step(c, bandwidth_hz=3000.0, output_interval=1e-3, integrator="midpoint")
    assert choice.integrator == "midpoint" and not choice.tried
    w = 2 * np.pi * F_KAHRAMAN
    wh = w * choice.dt
    assert 0.15 < wh <= 0.25
    n = int(round(100 / F_KAHRAMAN / choice.dt))  # 100 periods
    x, Q, V, lin = free_vibration(c, choice.scheme, choice.dt, n)
    theta, _ = fit_rotation(x)
    f_num = theta / (2 * np.pi * choice.dt)
    assert f_num / F_KAHRAMAN - 1 == pytest.approx(midpoint_frequency_error(wh), rel=1e-3)
    assert abs(f_num / F_KAHRAMAN - 1) <= 5e-3  # the default frequency bound
    E = 0.5 * np.einsum("ni,ij,nj->n", V, lin.M, V) + 0.5 * np.einsum("ni,ij,nj->n", Q, lin.K, Q)
    assert abs(np.sqrt(E[-1] / E[0]) - 1) < 1e-6  # amplitude after 100 periods (bound: 1 %)
    # the eigenvalue probe measures the same numbers
    mode = choice.probe[0]
    assert mode["frequency_hz"] == pytest.approx(F_KAHRAMAN, rel=1e-6)
    assert mode["frequency_error"] == pytest.approx(midpoint_frequency_error(wh), rel=1e-4)
    assert abs(mode["amplitude_change_per_100_periods"]) < 1e-6


@pytest.mark.parametrize("rho", [1.0, 0.8])
def test_out_of_band_mode_stays_bounded_far_beyond_omega_h_2(kahraman, rho):
    """omega h = 50: explicit schemes explode (limit 2 to 2.8); the core stays bounded (midpoint: energy kept
    to roundoff, |mu| = 1) or decays at about rho_inf per step (generalized-alpha's known overshoot of the
    first steps at large omega h, from the algorithmic acceleration started at the continuous one, included)."""
    c = kahraman
    h = 50.0 / (2 * np.pi * F_KAHRAMAN)
    _, Q, V, lin = free_vibration(c, get("generalized-alpha", rho), h, 400)
    E = 0.5 * np.einsum("ni,ij,nj->n", V, lin.M, V) + 0.5 * np.einsum("ni,ij,nj->n", Q, lin.K, Q)
    assert np.all(np.isfinite(E))
    if rho == 1.0:
        assert E.max() <= E[0] * (1 + 1e-9)
        assert E[-1] == pytest.approx(E[0], rel=1e-9)
    else:
        assert E.max() <= 5 * E[0]
        assert E[-1] < E[0] * 1e-12  # decays to the roundoff floor (about 1e-16 of E0) within 400 steps
    probe = eigen_probe(c.model, h, get("generalized-alpha", rho), qpos=np.zeros(c.nv), qvel=np.zeros(c.nv), bandwidth_hz=100.0)
    assert probe["max_abs_mu"] <= 1 + 1e-9
    # MuJoCo's RK4 at the same step is unstable: the probe says so
    rk4 = eigen_probe(c.model, h, get("rk4"), qpos=np.zeros(c.nv), qvel=np.zeros(c.nv), bandwidth_hz=100.0)
    assert rk4["max_abs_mu"] > 10


def test_eigen_probe_on_lin_parker_matches_the_midpoint_formula_mode_by_mode():
    """Lin & Parker N = 4 (rigid, undamped): every in-band mode's error from the one-step map of the real
    MuJoCo step equals the formula, repeated planet modes included; no eigenvalue outside the unit circle."""
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    h = 2.5e-5
    r = eigen_probe(c.model, h, get("midpoint"), qpos=np.zeros(c.nv), qvel=np.zeros(c.nv), bandwidth_hz=1500.0)
    f = normal_modes(c).frequencies_hz
    assert r["n_modes_in_band"] == int(np.sum((f > 0) & (f <= 1500.0)))
    for mode in r["modes"]:
        wh = 2 * np.pi * mode["frequency_hz"] * h
        assert mode["frequency_error"] == pytest.approx(midpoint_frequency_error(wh), rel=1e-4, abs=1e-8)
        assert abs(mode["amplitude_change_per_100_periods"]) < 1e-4  # zero, to the finite differences' ~4e-6
    assert r["max_abs_mu"] <= 1 + 1e-8  # |mu| = 1 to the probe's resolution (finite differences)


def test_a_rigid_ties_soft_constraint_is_not_an_in_band_mode():
    """The seed two-stage gearbox has a rigid tie, a soft constraint stiffened to the step (time constant 2 h,
    critically damped: |s| ~ 1 / h, a small imaginary part). Counted in band by its damped frequency (34 Hz)
    it read a 28 % frequency error and pushed the 500 Hz run from the midpoint rule to RK4; by its natural
    frequency it is out of band, and the midpoint rule passes at its accuracy step."""
    from mjdrive.description.case import load_case
    from mjdrive.transient.run import prepare

    case, cdir = load_case(model_path("seed_two_stage_gearbox").parent / "cases" / "seed_grid_fault.yaml")
    dt = md.load_model(model_path("seed_two_stage_gearbox"))
    p = prepare(dt, case.with_options(bandwidth_hz=500.0, integrator="midpoint"), cdir)
    assert p.cdt.model.neq == 1
    assert p.step.integrator == "midpoint" and p.step.tried == []
    assert p.step.measured["response_error"] < 0.01
    # left to choose, the linear map (exact ties) passes the same response probe at the output interval
    p = prepare(dt, case.with_options(bandwidth_hz=500.0), cdir)
    assert p.step.integrator == "linear" and p.step.dt == pytest.approx(1 / case.output_rate_hz)
    assert p.step.measured["response_error"] < 0.01


def test_damped_probe_false_positive_is_gone():
    """The NREL 5 MW model with the seed grid-fault case's dampers (non-proportional) and implicitfast at 6.5e-6 s:
    the old single-sinusoid fit of the damped probe reads a growth above its 1 + 1e-6 refusal per step (the issue's
    false positive); the eigenvalues of the step map are all inside the unit circle, and a free vibration of every
    mode indeed loses energy.

    The step was 1.3e-5 s up to MuJoCo 4.0: since 4.1 implicitfast leaves a tendon damper between two kinematic
    trees wholly explicit (4.0 kept its diagonal implicit; ``test_implicitfast_cross_tree_tendon_damping``), and
    the case's carrier-bearing dampers make 1.3e-5 s truly unstable (|mu| 2.58: a true positive)."""
    from mjdrive.description.case import load_case
    from mjdrive.transient.run import prepare

    case, cdir = load_case(model_path("nrel_5mw_drivetrain").parent / "cases" / "seed_grid_fault.yaml")
    h = 6.5e-6
    p = prepare(md.load_model(model_path("nrel_5mw_drivetrain")), case, cdir, integrator="implicitfast", time_step=h,
                unchecked=True)
    c = p.cdt
    old = probe_step(c, h, integrator="implicitfast", damped=True)
    # what made the old choice fall back to RK4: it refused a growth above 1 + 1e-6 per step (MuJoCo 4.2: 1 + 7.7e-6)
    assert max(q["amplitude_growth_per_step"] for q in old) > 1 + 1e-6
    r = eigen_probe(c.model, h, get("implicitfast"), qpos=np.zeros(c.nv), qvel=np.zeros(c.nv), bandwidth_hz=1500.0)
    assert r["max_abs_mu"] < 1.0
    rng = np.random.default_rng(1)
    res = normal_modes(c)
    q0 = res.shapes[:, res.frequencies_hz > 0] @ (1e-8 * rng.standard_normal(int(np.sum(res.frequencies_hz > 0))))
    Q, V = simulate(c, get("implicitfast"), h, 20000, q0, np.zeros(c.nv), lambda t: np.zeros((len(t), c.nv)))
    lin = res.linear
    E = 0.5 * np.einsum("ni,ij,nj->n", V, lin.M, V) + 0.5 * np.einsum("ni,ij,nj->n", Q, lin.K, Q)
    assert E[-2000:].max() < E[:2000].max()


def test_implicitfast_cross_tree_tendon_damping():
    """What MuJoCo's implicitfast takes implicitly, pinned so that a release that changes it is seen here first
    (``python -m benchmarks.upgrade_check``): a joint damper and a tendon damper within one kinematic chain are
    implicit; a fixed-tendon damper between two kinematic trees (a carrier bearing between a carrier and the
    ground-frame housing part, a mesh between two shafts) is explicit since MuJoCo 4.1 (4.0.1 kept its diagonal:
    -1.0 below; ``implicit`` likewise), while ``discrete`` takes it wholly implicitly. Two unit masses, relative velocity 2, c h / m = 3: implicit 2 / (1 + 2 * 3), explicit 2 (1 - 6)."""
    def relative_velocity(chain: bool, integrator: str = "implicitfast") -> float:
        a = '<joint name="a" type="slide" axis="1 0 0"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        b = '<joint name="b" type="slide" axis="0 1 0"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        bodies = f"<body>{a}<body>{b}</body></body>" if chain else f"<body>{a}</body><body>{b}</body>"
        m = mujoco.MjModel.from_xml_string(
            f'<mujoco><option timestep="1" integrator="{integrator}" gravity="0 0 0"/><worldbody>{bodies}</worldbody>'
            '<tendon><fixed damping="3"><joint joint="a" coef="1"/><joint joint="b" coef="-1"/></fixed></tendon>'
            '</mujoco>')
        d = mujoco.MjData(m)
        d.qvel[:] = [1.0, -1.0]
        mujoco.mj_step(m, d)
        return float(d.qvel[0] - d.qvel[1])

    assert relative_velocity(chain=False) == pytest.approx(-10.0, rel=1e-12)  # explicit: (1 - 6) * 2
    # the core's base (``discrete``, core.py) takes every tendon damper into its metric, across trees too
    assert relative_velocity(chain=False, integrator="discrete") == pytest.approx(2 / 7, rel=1e-9)
    # one chain: implicit; body b's slide rides on a's (y ⟂ x), so the metric couples them: 4 / 11
    assert relative_velocity(chain=True) == pytest.approx(4 / 11, rel=1e-12)


def test_block_recorder_equals_the_per_sample_reads():
    """The vectorised channel maps on a block of states equal MuJoCo's reads sample by sample (carrier turned)."""
    c = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    m = c.model
    d = mujoco.MjData(m)
    rec = make_recorder(c, None)
    br = BlockRecorder(c, rec)
    rng = np.random.default_rng(0)
    Q, V, A = rng.normal(size=(4, m.nv)), rng.normal(size=(4, m.nv)), rng.normal(size=(4, m.nv))
    Q[:, c.turning_angles()] = [[0.0], [0.3], [2.0], [1000.0]]
    Y = br.values(Q, V, A)
    for k in range(4):
        d.qpos[:], d.qvel[:] = Q[k], V[k]
        c.refresh(d)
        mujoco.mj_forward(m, d)
        d.qacc[:] = A[k]
        y = rec.read(d, 0.0)
        np.testing.assert_allclose(Y[k], y, rtol=1e-12, atol=1e-12 * np.abs(y).max())


class SpinGrowsAbove(Prover):
    """A stand-in prover (no model): every probe passes but the spin probe of the core above ``limit``."""

    def __init__(self, limit):
        self.limit = limit

    def eigen(self, scheme, h, n):
        return PASSED

    def response(self, scheme, h, n=0):
        return PASSED

    def spin(self, scheme, h, n=0):
        if scheme.rho_inf is not None and scheme.rho_inf > self.limit:
            return ProbeResult.fail(Failure.SPINNING, "grows 1e+300 % over the run while spinning")
        return PASSED


def spin_search(names, limit, *, switch=True):
    """The step search over ``names`` at a 100 Hz band, 250 Hz output, 600 s, with ``SpinGrowsAbove(limit)``."""
    band = Band(100.0, 2 * np.pi * 100, 2 * np.pi * 22600, 1 / 250, AccuracyBounds())
    return _search([get(n).candidate(band) for n in names], SpinGrowsAbove(limit), band, duration=600.0,
                   switch=switch)


def test_a_core_that_grows_while_spinning_is_retried_with_numerical_damping():
    """The step search: when the undamped core (and rho_inf 0.8) grow while spinning, generalized-alpha at the next
    spectral radius of SPIN_RHO_LADDER comes in at its own accuracy step, and the choice records the rho and what
    failed. (The probes themselves are tested above; here a stand-in prover fails the spin probe above 0.7.)"""
    bounds = AccuracyBounds()
    choice = spin_search(["midpoint", "rk4"], 0.7)
    assert choice.integrator == "generalized-alpha" and choice.rho_inf == 0.6
    assert [t.get("rho_inf") for t in choice.tried] == [1.0, 0.8]
    h06 = step_for_accuracy(alpha_scheme(0.6), 100.0, frequency_error=bounds.frequency_error,
                            amplitude_per_100_periods=bounds.amplitude_per_100_periods)
    assert choice.dt == pytest.approx((1 / 250) / np.ceil((1 / 250) / h06 - 1e-9), rel=1e-12)  # whole steps per sample
    # a scheme the user asked for is not switched
    with pytest.raises(RunError, match="spinning"):
        spin_search(["midpoint"], 0.7, switch=False)


def test_the_spin_ladder_ends_at_the_lowest_spectral_radius_the_core_takes():
    """A spinning run whose core grows at every rho_inf above 0.55 ends on the ladder's last rung (the lowest the
    core takes, RHO_INF_MIN) instead of crashing on a spectral radius the core refuses; growing there too, the
    search fails with the run's own error naming every rung tried."""
    from mjdrive.description.case import RHO_INF_MIN

    assert SPIN_RHO_LADDER[-1] == RHO_INF_MIN
    choice = spin_search(["midpoint"], 0.55)
    assert choice.integrator == "generalized-alpha" and choice.rho_inf == RHO_INF_MIN
    assert [t["rho_inf"] for t in choice.tried] == [1.0, 0.8, 0.6]
    with pytest.raises(RunError, match="spinning"):
        spin_search(["midpoint"], 0.0)


@pytest.mark.parametrize("rho", [0.3, 1.2])
def test_rho_inf_outside_what_the_core_takes_is_refused_where_it_is_read(tmp_path, rho):
    """The case file, the run options and the CLI refuse a spectral radius the core does not take, naming the field
    (before: [0, 1] was accepted and the core failed deep in the step choice)."""
    import yaml
    from typer.testing import CliRunner

    from mjdrive.cli import app
    from mjdrive.description.case import load_case

    data = {"name": "c", "duration": 0.01, "rho_inf": rho, "inputs": [{"component": "@input", "torque": {"constant": 1.0}}]}
    p = tmp_path / "case.yaml"
    p.write_text(yaml.safe_dump(data))
    with pytest.raises(md.ModelError, match=r"rho_inf[\s\S]*outside \[0.5, 1\]"):
        load_case(p)
    data.pop("rho_inf")
    p.write_text(yaml.safe_dump(data))
    case, _ = load_case(p)
    with pytest.raises(md.ModelError, match=r"invalid run option[\s\S]*rho_inf[\s\S]*outside"):
        case.with_options(rho_inf=rho)
    r = CliRunner().invoke(app, ["simulate", str(model_path("lin_parker_1999_n4")), "--case", str(p), "--out",
                                 str(tmp_path / "o"), "--quiet", "--rho-inf", str(rho)])
    assert r.exit_code == 2 and "--rho-inf" in r.output and "outside [0.5, 1]" in r.output, r.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("name", ["linear-followed", "linear-gauss"])
def test_a_followed_map_on_a_model_without_turning_carriers_is_refused_by_name(kahraman, name):
    """The followed maps follow turning carriers' angles; the Kahraman pair has none. Their kernels failed there with
    numpy's "cannot reshape array of size 0" / "zero-size array to reduction operation maximum", which the CLI printed
    as if it were the user's mistake; now the step choice refuses the scheme by name before any probe."""
    assert not kahraman.has_rotating_coefficients()
    with pytest.raises(RunError, match=rf"integrator {name}: the followed maps step what turns with a carrier angle"):
        choose_step(kahraman, bandwidth_hz=1000.0, output_interval=1e-3, integrator=name)
    # a frozen map's redo escalates to the followed maps as candidates (run.run_case): refused alike, so that the redo
    # moves on to their own escalation
    with pytest.raises(RunError, match=r"the redo's candidates linear-followed and linear-gauss: the followed maps"):
        choose_step(kahraman, bandwidth_hz=1000.0, output_interval=1e-3,
                    candidates=("linear-followed", "linear-gauss"))
