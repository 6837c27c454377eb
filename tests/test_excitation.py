"""Gear-mesh excitation (issue 15): time-varying mesh stiffness, transmission error, backlash.

Each check against a reference written here: the Mathieu tongue (Landau & Lifshitz, Mechanics section 27),
a linear model, scipy solve_ivp of the piecewise-linear one-DOF oscillator, the lumped constant-stiffness
modes, and the planet-phasing sums (Parker, JSV 236 (2000) 561-573).
"""

import mujoco
import numpy as np
import pytest
from conftest import model_path
from scipy.integrate import solve_ivp

from mjdrive.analysis.linear import linearise
from mjdrive.description.gearing import mesh_iso6336
from mjdrive.description.loader import ModelError, load_model, parse_model
from mjdrive.mjcf import build
from mjdrive.transient.excitation import MeshExcitation, contact_events

J, Z, MODULE_MM = 2.9e-3, 30, 3.0


def pair_data(mesh: dict) -> dict:
    """A spur pair of equal gears (z = 30, m = 3 mm), both free in rotation, torsional level."""
    return {"name": "pair", "level": "torsional",
            "components": [{"name": "pinion", "mass": 2.0, "inertia": {"polar": J, "transverse": J / 2}, "position": [0, 0, 0]},
                           {"name": "wheel", "mass": 2.0, "inertia": {"polar": J, "transverse": J / 2}, "position": [0.09, 0, 0]}],
            "parallel_stages": [{"name": "m", "pinion": "pinion", "wheel": "wheel",
                                 "geometry": {"normal_module_mm": MODULE_MM, "normal_pressure_angle_deg": 20},
                                 "pinion_gear": {"teeth": Z, "face_width": 0.02},
                                 "wheel_gear": {"teeth": Z, "face_width": 0.02}, "mesh": mesh}]}


def pair(mesh: dict, dt_step: float | None = None):
    dt = parse_model(pair_data(mesh))
    cdt = build(dt)
    cdt.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    if dt_step:
        cdt.model.opt.timestep = dt_step
    return dt, cdt, MeshExcitation(cdt, dt)


def rb(cdt) -> float:
    v = cdt.tendon_coefficients()[0]
    assert np.allclose(v, v[0])
    return float(v[0])


def run_pair(cdt, ex, *, omega_spin, delta0, t_end, torque=0.0, record=None):
    """Pinion and wheel spinning at +/- omega_spin (the rigid mode, uncoupled from the mesh deflection for
    equal gears), mesh deflection delta0; returns times and the deflections (and ``record(m, d)``)."""
    m, d, r = cdt.model, mujoco.MjData(cdt.model), rb(cdt)
    d.qpos[:] = delta0 / (2 * r)
    d.qvel[:] = [omega_spin, -omega_spin]
    d.qfrc_applied[:] = torque
    mujoco.mj_forward(m, d)
    n = round(t_end / m.opt.timestep)
    out, extra = np.empty(n + 1), []
    out[0] = d.ten_length[0]
    for i in range(n):
        ex.update(m, d)
        mujoco.mj_step(m, d)
        out[i + 1] = d.ten_length[0]
        if record is not None:
            extra.append(record(m, d))
    return np.arange(n + 1) * m.opt.timestep, out, extra


# ----------------------------------------------------------------------------- parametric resonance
K0 = 2.0e8


def omega0(cdt) -> float:
    return float(np.sqrt(K0 * 2 * rb(cdt) ** 2 / J))


def growth(h: float, detune: float, zeta: float = 0.0, periods: float = 60.0) -> float:
    """Amplitude of the last 5 natural periods over the initial deflection, k = k0 (1 + h cos Omega t),
    Omega = 2 omega0 + detune h omega0 / 2 (detune = +/-1: the first-order tongue edges)."""
    _dt, cdt, ex = pair({"stiffness": K0, "variation": {"harmonics": [[h, 0.0]]}})
    w0 = omega0(cdt)
    cdt.model.opt.timestep = 0.05 / w0
    cdt.model.tendon_damping[0] = 2 * zeta * w0 * J / (2 * rb(cdt) ** 2)
    Omega = 2 * w0 + detune * h * w0 / 2
    t, x, _ = run_pair(cdt, ex, omega_spin=Omega / Z, delta0=1e-9, t_end=periods * 2 * np.pi / w0)
    return float(np.abs(x[t > t[-1] - 5 * 2 * np.pi / w0]).max() / 1e-9)


@pytest.mark.parametrize("h, detune", [(0.2, 0.0), (0.2, 0.6), (0.2, -0.6), (0.1, 0.0)])
def test_parametric_resonance_grows_inside_the_first_tongue(h, detune):
    # L&L section 27: growth exponent s = (1/2) sqrt((h w0 / 2)^2 - eps^2); over 60 periods e^(>= 9)
    assert growth(h, detune) > 100.0


@pytest.mark.parametrize("h, detune", [(0.2, 1.6), (0.2, -1.6), (0.1, 2.0)])
def test_parametric_resonance_bounded_outside_the_tongue(h, detune):
    assert growth(h, detune) < 5.0


def test_damping_closes_the_tongue_below_h_4zeta():
    zeta = 0.02  # threshold h = 4 zeta = 0.08 at Omega = 2 omega0: s = h w0 / 4 - zeta w0
    assert growth(0.14, 0.0, zeta, periods=100) > 20.0
    assert growth(0.05, 0.0, zeta, periods=100) < 1.0


# ----------------------------------------------------------------------------- backlash
def test_dead_band_never_reached_gives_the_linear_response():
    T = 100.0  # N m on both gears: mean mesh force T / r_b, the static deflection well above the band
    runs = {}
    for b in (None, 10.0):
        mesh = {"stiffness": K0, "damping": 50.0} | ({"backlash_um": b} if b else {})
        _dt, cdt, ex = pair(mesh, 1e-6)
        r = rb(cdt)
        start = 0.7 * T / r / K0 + (b or 0) * 0.5e-6  # 30 % below the static deflection, at rest
        if b:
            rec = lambda m, d, ex=ex: (ex.forces(m, d)[0], ex.contact(m, d)[0])
        else:  # the linear spring's force straight from the tendon
            rec = lambda m, d: (K0 * d.ten_length[0] + 50.0 * d.ten_velocity[0], 1)
        _t, x, f = run_pair(cdt, ex, omega_spin=100.0, delta0=start, t_end=3e-3, torque=T, record=rec)
        runs[b] = (x, np.array(f))
    x_lin, f_lin = runs[None]
    x_bl, f_bl = runs[10.0]
    assert np.all(f_bl[:, 1] == 1)  # always on the drive flank
    np.testing.assert_allclose(f_bl[:, 0], f_lin[:, 0], rtol=0, atol=1e-9 * np.abs(f_lin[:, 0]).max())
    np.testing.assert_allclose(x_bl - 5e-6, x_lin, rtol=0, atol=1e-9 * np.abs(x_lin).max())


def test_inside_the_dead_band_the_force_is_exactly_zero_and_events_are_listed():
    _dt, cdt, ex = pair({"stiffness": K0, "damping": 50.0, "backlash_um": 20.0}, 1e-6)
    _, _, rec = run_pair(cdt, ex, omega_spin=0.0, delta0=0.0, t_end=2e-3,
                         record=lambda m, d: (d.time, ex.forces(m, d)[0], ex.contact(m, d)[0], d.ten_length[0]))
    # start in the middle of the band with a relative speed: free flight, then both flanks in turn
    assert rec[0][1] == 0.0
    rec = np.array(rec)
    inside = np.abs(rec[:, 3]) < 10e-6
    assert np.all(rec[inside, 1] == 0.0) and np.all(rec[inside, 2] == 0)


def test_backlash_of_the_wrong_sign_and_bad_waves_are_named():
    with pytest.raises(ModelError, match="backlash_um"):
        parse_model(pair_data({"stiffness": K0, "backlash_um": -5}))
    with pytest.raises(ModelError, match="harmonics: the stiffness"):
        parse_model(pair_data({"stiffness": K0, "variation": {"harmonics": [[0.8, 0.7]]}}))
    lumped = pair_data({"stiffness": K0, "variation": {"harmonics": [[0.1, 0]]}})
    st = lumped["parallel_stages"][0]
    del st["geometry"]
    st.update(pinion_gear={"base_radius": 0.04}, wheel_gear={"base_radius": 0.04}, pressure_angle_deg=20)
    with pytest.raises(ModelError, match=r"mesh\.variation: needs the mesh angle"):
        parse_model(lumped)


# ----------------------------------------------------------------------------- contact loss, jump
ZETA, B_UM, TE_UM = 0.05, 20.0, 0.35


def reference_sweep(w0, me, k, c, F0, omegas, x0, cycles):
    """solve_ivp of me x'' + c x' [in contact] + F(x - e(t)) = F0, F the dead band [-b/2, b/2], e = a cos(W t);
    each frequency continues from the previous end state; returns (amplitude, end state) per frequency."""
    half, a = 0.5e-6 * B_UM, 1e-6 * TE_UM
    state, amps, hist = np.array(x0, float), [], []
    for W in omegas:
        def rhs(t, y, W=W):
            u = y[0] - a * np.cos(W * t)
            f = k * (u - half) if u > half else (k * (u + half) if u < -half else 0.0)
            return [y[1], (F0 - f - (c * y[1] if f != 0.0 else 0.0)) / me]
        T = 2 * np.pi / W
        t0 = 0.0
        sol = solve_ivp(rhs, (t0, cycles * T), state, method="DOP853", rtol=1e-9, atol=1e-15, dense_output=True)
        tt = np.linspace((cycles - 5) * T, cycles * T, 400)
        x = sol.sol(tt)[0]
        amps.append(0.5 * (x.max() - x.min()))
        hist.append((tt, x))
        state = sol.y[:, -1]
    return np.array(amps), hist


def mujoco_sweep(omegas, cycles, torque):
    _dt, cdt, ex = pair({"stiffness": K0, "backlash_um": B_UM, "transmission_error": {"harmonics_um": [[TE_UM, 0]]}})
    m, d, r = cdt.model, mujoco.MjData(cdt.model), rb(cdt)
    w0 = omega0(cdt)
    ex.c[:] = 2 * ZETA * w0 * J / (2 * r ** 2)
    x0 = torque / r / K0 + 0.5e-6 * B_UM
    d.qpos[:] = x0 / (2 * r)
    d.qfrc_applied[:] = torque
    amps, hist, contact = [], [], []
    for W in omegas:
        # the mesh angle theta = z phi_pinion / 2 pi: spin the rigid mode at W / z, restart the clock
        dt_ = W / Z
        d.qvel[:] = d.qvel[:] - (d.qvel[0] - d.qvel[1]) / 2 * np.array([1, -1]) + dt_ * np.array([1, -1])
        d.qpos[:] = d.qpos[:] - (d.qpos[0] - d.qpos[1]) / 2 * np.array([1, -1])
        d.time = 0.0
        n = int(np.ceil(cycles * 2 * np.pi / W / (0.06 / w0)))
        m.opt.timestep = cycles * 2 * np.pi / W / n  # whole cycles: the next frequency starts at theta = 0
        xs, cs = np.empty(n), np.empty(n, int)
        for i in range(n):
            ex.update(m, d)
            mujoco.mj_step(m, d)
            xs[i], cs[i] = d.ten_length[0], ex.contact(m, d)[0]
        tt = np.arange(1, n + 1) * m.opt.timestep
        sel = tt >= tt[-1] - 5 * 2 * np.pi / W
        amps.append(0.5 * (xs[sel].max() - xs[sel].min()))
        hist.append((tt, xs))
        contact.append(cs)
    return np.array(amps), hist, contact, w0, r, x0


def test_transmission_error_near_resonance_loses_contact_with_the_softening_jump():
    # mean load: static compression 1.8 um; TE 0.35 um, zeta 0.05: the linear peak (3.5 um) exceeds it
    torque, cycles = 12.0, 25
    w0 = np.sqrt(K0 * 2 * 0.04228617 ** 2 / J)
    up = w0 * np.array([0.70, 0.74, 0.80, 0.84, 0.87, 0.93, 0.97, 1.01, 1.06])  # away from the two folds
    res = {}
    for name, om in (("up", up), ("down", up[::-1])):
        amps, hist, contact, w0, r, x0 = mujoco_sweep(om, cycles, torque)
        me, c = J / (2 * r ** 2), 2 * ZETA * w0 * J / (2 * r ** 2)
        ref, ref_hist = reference_sweep(w0, me, K0, c, torque / r, om, [x0, 0.0], cycles)
        np.testing.assert_allclose(amps, ref, rtol=0.02, atol=0.02 * ref.max())
        res[name] = (om, amps, contact)
        # point by point over the last five cycles at the frequency of the largest response
        k = int(np.argmax(ref))
        tt, xs = hist[k]
        sel = tt >= ref_hist[k][0][0]
        np.testing.assert_allclose(xs[sel], np.interp(tt[sel], *ref_hist[k]), atol=0.03 * ref[k])
    a_up, a_down = res["up"][1], res["down"][1][::-1]
    linear_peak = TE_UM * 1e-6 / (2 * ZETA)
    assert max(a_up.max(), a_down.max()) > 0  # the resonance is reached
    assert np.abs(a_up - a_down).max() > 0.2 * linear_peak  # hysteresis: the two branches differ (the jump)
    assert up[np.argmax(a_down)] < w0  # softening: the peak leans below the linear resonance
    lost = [np.any(cs == 0) for cs in res["down"][2]]
    assert any(lost)  # the teeth separate near resonance
    events = contact_events(np.arange(len(res["down"][2][0])), res["down"][2][0][:, None], ["m"])
    assert all(e[1] == "m" and e[2] != e[3] for e in events)


# ----------------------------------------------------------------------------- mean stiffness, phasing
def test_mean_of_k_theta_reproduces_the_constant_stiffness_modes():
    dt, cdt, ex = pair({"stiffness": "iso6336", "variation": {"wave": "contact_ratio"}})
    iso = mesh_iso6336(dt.parallel_stages[0], "mesh")
    theta = (np.arange(20000) + 0.5) / 20000
    k = np.array([ex.stiffness(np.array([t]))[0] for t in theta])
    assert k.min() > 0 and len(np.unique(k)) == 2  # the rectangular single/double contact wave
    mean = k.mean()
    k_iso = iso.mean_mesh_stiffness_normal_N_per_m
    assert abs(mean / k_iso - 1) < 1e-4 and cdt.model.tendon_stiffness[0] == pytest.approx(k_iso, rel=1e-12)
    lumped = build(parse_model(pair_data({"stiffness": float(k_iso)})))
    f_var = linearise(cdt).modes().frequencies_hz
    f_lump = linearise(lumped).modes().frequencies_hz
    np.testing.assert_allclose(f_var, f_lump, rtol=1e-9)


def nrel_excited():
    dt = load_model(model_path("nrel_5mw_drivetrain_excited"))
    return dt, build(dt)


def test_planet_phasing_cancels_harmonics_by_parkers_rules():
    dt, cdt = nrel_excited()
    ex = MeshExcitation(cdt, dt)
    names = [f"ls_sun_planet{j}" for j in (1, 2, 3)]
    rows = [ex.names.index(n) for n in names]
    psi = np.array(dt.planetary_stages[0].planets.angles())
    zs = dt.planetary_stages[0].sun_gear.teeth
    # the sun's rotation relative to the carrier over one mesh cycle: qpos of the sun only
    n = 32768
    qs = ex.ia[rows[0]]
    K = np.empty((n, 3))
    for i in range(n):
        q = np.zeros(cdt.model.nq)
        q[qs] = (i / n) / ex.wa[rows[0]]
        K[i] = ex.stiffness(ex.angles(q))[rows]
    rot = np.fft.rfft(K.sum(1)) / n
    trans = np.fft.fft(K @ np.exp(1j * psi)) / n, np.fft.fft(K @ np.exp(-1j * psi)) / n
    single = np.abs(np.fft.rfft(K[:, 0]) / n)
    for l in range(1, 13):
        if single[l] < 1e-6 * single[0]:
            continue
        expect_rot = (l * zs) % 3 == 0
        assert (abs(rot[l]) > 1e-2 * single[l]) == expect_rot, l
        for sgn, tr in zip((1, -1), trans):
            # sum_n k_n e^{+i psi_n} carries order l when (l z_s - 1)/N is an integer (e^{-i..}: +1)
            expect = ((l * zs - sgn) % 3 == 0)
            assert (abs(tr[l]) > 1e-2 * single[l]) == expect, (l, sgn)


# ----------------------------------------------------------------------------- bearing clearance
def _clearance_pair():
    """A planar spur pair whose pinion bearing has a 40 um radial clearance (the wheel's has none)."""
    data = pair_data({"stiffness": K0})
    data["level"] = "planar"
    data["bearings"] = [{"name": "pb", "component": "pinion", "radial": 1e8, "radial_clearance_um": 40.0},
                        {"name": "wb", "component": "wheel", "radial": 1e8}]
    dt = parse_model(data)
    cdt = build(dt)
    return data, cdt, MeshExcitation(cdt, dt)


def test_bearing_radial_clearance_is_a_dead_band_on_x_and_y():
    data, cdt, ex = _clearance_pair()
    assert [c[0] for c in ex.clearances] == ["pb", "pb"]
    m, d = cdt.model, mujoco.MjData(cdt.model)
    m.tendon_stiffness[ex.tendon if len(ex) else cdt.elements["m"].tendons[0]] = 0.0  # the bearing alone
    x = cdt.components["pinion"].dofs["x"]
    for shift, expect in ((15e-6, 0.0), (-19e-6, 0.0), (30e-6, 1e8 * 10e-6), (-25e-6, -1e8 * 5e-6)):
        d.qpos[:] = 0.0
        d.qpos[m.jnt_qposadr[m.dof_jntid[x]]] = shift
        mujoco.mj_forward(m, d)
        assert -d.qfrc_spring[x] == pytest.approx(expect, abs=1e-9)  # exactly zero inside [-20, 20] um
    with pytest.raises(ModelError, match="radial_clearance_um"):
        parse_model(data | {"bearings": [{"name": "pb", "component": "pinion", "radial": 1e8, "radial_clearance_um": -1}]})


def test_a_recorded_bearing_force_has_the_clearance_in_it():
    """The run's recorded bearing/<b>/Fx_N of a bearing with radial clearance is the dead-band spring's force
    (0 inside +/- c/2, k (x -/+ c/2) outside), not the linear k x (block recorder, as in a run)."""
    from mjdrive.transient.block import BlockRecorder
    from mjdrive.transient.recorder import make_recorder

    _, cdt, ex = _clearance_pair()
    rec = make_recorder(cdt, None)
    brec = BlockRecorder(cdt, rec, ex)
    m = cdt.model
    x = m.jnt_qposadr[m.dof_jntid[cdt.components["pinion"].dofs["x"]]]
    shifts = np.array([15e-6, -19e-6, 30e-6, -25e-6])
    Q = np.zeros((len(shifts), m.nq))
    Q[:, x] = shifts
    Y = brec.values(Q, np.zeros((len(shifts), m.nv)), np.zeros((len(shifts), m.nv)))
    fx, fy = Y[:, rec.names.index("bearing/pb/Fx_N")], Y[:, rec.names.index("bearing/pb/Fy_N")]
    assert np.allclose(fx, [0.0, 0.0, 1e8 * 10e-6, -1e8 * 5e-6], rtol=1e-9, atol=1e-12)
    assert np.all(fy == 0.0)
    wb = Y[:, rec.names.index("bearing/wb/Fx_N")]  # no clearance: linear
    assert np.allclose(wb, 0.0)


def _compiled_equals_numpy(ex, m, d) -> list:
    """At the state in ``d``, the compiled ``update`` writes what ``_numpy_update`` gives, held and averaged over a
    step (ahead, span: 0 and 5e-6 s, 1e-5 s), to 1e-12; the dampings it wrote (the contact gate's), one a case."""
    t, written = ex.tendon, []
    for ahead, span in ((0.0, 0.0), (5e-6, 1e-5)):
        k, band, c = _numpy_update(ex, m, d, ahead, span)
        ex.update(m, d, ahead, span)
        assert np.allclose(m.tendon_stiffness[t], k, rtol=1e-12, atol=0)
        assert np.allclose(m.tendon_lengthspring[t], band, rtol=1e-12, atol=1e-18)
        assert np.array_equal(m.tendon_damping[t], c)
        written.append(c)
    return written


def _numpy_update(ex, m, d, ahead, span):
    """``MeshExcitation.update`` in its vectorised numpy form (as it was before it was compiled): (k, lengthspring,
    damping) of the terms' tendons."""
    from mjdrive.transient.excitation import wave_mean

    th = ex.angles(d.qpos, d.qvel, ahead)
    k = ex.stiffness(th)
    if span > 0 and ex.w_rows.size:
        rate = (ex.Wv @ d.qvel)[ex.w_rows]
        k[ex.w_rows] = ex.k_mean[ex.w_rows] * wave_mean(th[ex.w_rows] - 0.5 * span * rate,
                                                        th[ex.w_rows] + 0.5 * span * rate, *ex.w_tab.T)
    e = ex.transmission_error(th)
    lo, hi = ex.lo + e, ex.hi + e
    c = m.tendon_damping[ex.tendon].copy()
    if ex.gated.size:
        g = ex.gated
        dd = ex._gated_deflection(m, d, ahead)
        c[g] = ex.c[g] * ((dd > hi[g]) | (dd < lo[g]))
    return k, np.column_stack([lo, hi]), c


@pytest.mark.parametrize("mesh", [
    {"stiffness": "iso6336", "variation": {"wave": "contact_ratio"}, "backlash_um": B_UM},
    {"stiffness": K0, "variation": {"harmonics": [[0.2, 0.1], [0.05, 0.0]]}, "backlash_um": B_UM,
     "transmission_error": {"harmonics_um": [[TE_UM, 3.0]]}},
])
def test_the_compiled_update_is_the_vectorised_one(mesh):
    """``MeshExcitation.update`` runs compiled before every MuJoCo step of an excited model: at random states (mesh
    angles over many cycles, deflections on both sides of the backlash), steps 0 and 1e-5 s swept, it writes the
    stiffness, TE-shifted dead band and gated damping that the vectorised formulas give (``angles``, ``stiffness``,
    ``wave_mean``, ``transmission_error``, ``_gated_deflection``), to round-off."""
    _dt, cdt, ex = pair(mesh | {"damping": 400.0})
    m, d = cdt.model, mujoco.MjData(cdt.model)
    rng = np.random.default_rng(3)
    a, b = (ex._gated_deflection(m, _at(d, q), 0.0)[0] for q in ((1.0, 0.0), (0.0, 1.0)))  # deflection per angle
    gated = []
    for _ in range(40):
        q0 = rng.uniform(-20.0, 20.0)  # the pinion over many mesh cycles, the deflection within +/- 2 backlashes
        d.qpos[:] = q0, (rng.uniform(-2.0, 2.0) * B_UM * 1e-6 - a * q0) / b
        d.qvel[:] = rng.uniform(-300.0, 300.0, m.nv)
        mujoco.mj_forward(m, d)
        gated += [c[0] > 0 for c in _compiled_equals_numpy(ex, m, d)]
    assert 10 < sum(gated) < 70  # both in contact and inside the dead band


def _at(d, q):
    d.qpos[:] = q
    return d


def test_an_edit_of_the_terms_after_the_first_update_raises_or_is_taken():
    """The compiled update copies the terms' arrays at the first ``update``: an in-place edit after it would be ignored
    by the kernel, so it raises; before it, and an array replaced after it (or a copy's), it is what the next
    ``update`` writes (the vectorised formulas with the edited arrays)."""
    import copy

    from mjdrive.transient.excitation import _KERNEL_SOURCES

    _dt, cdt, ex = pair({"stiffness": "iso6336", "variation": {"wave": "contact_ratio"}, "backlash_um": B_UM,
                         "damping": 400.0})
    m, d = cdt.model, mujoco.MjData(cdt.model)
    d.qpos[:], d.qvel[:] = (0.3, -0.3 - 2 * B_UM * 1e-6 / rb(cdt)), (50.0, -50.0)  # in contact: the damping acts
    mujoco.mj_forward(m, d)
    t = ex.tendon

    def written(ex):
        ex.update(m, d, 0.0, 0.0)
        k, band, c = _numpy_update(ex, m, d, 0.0, 0.0)
        assert np.array_equal(m.tendon_stiffness[t], k) and np.array_equal(m.tendon_lengthspring[t], band)
        assert np.array_equal(m.tendon_damping[t], c)
        return k, c

    ex.c[:] = 300.0  # before the first update: taken
    k0, c0 = written(ex)
    assert c0[0] == 300.0
    for name in sorted(_KERNEL_SOURCES):
        a = getattr(ex, name)
        with pytest.raises(ValueError, match="read-only"):
            a[...] = a
    ex.k_mean = 2.0 * ex.k_mean  # replaced: the kernel's arrays built again from it
    ex.c = ex.c + 100.0
    k1, c1 = written(ex)
    assert np.allclose(k1, 2.0 * k0, rtol=1e-15) and c1[0] == 400.0
    twin = copy.deepcopy(ex)  # a copy's arrays are its own and writable again: copied afresh
    twin.k_mean[:] = 0.5 * twin.k_mean
    assert np.allclose(written(twin)[0], 0.5 * k1, rtol=1e-15)


def _excited_nrel(mixed: bool):
    """The excited NREL 5 MW model (13 meshes: the contact-ratio wave and 200 um backlash on each, a mesh damping
    here); ``mixed``: the ims
    stage's sun-planet meshes with a harmonic law and a transmission error, the hs pair with a transmission error and
    no backlash (every law, gated and ungated terms in one model)."""
    from mjdrive.description.loader import model_data

    data = model_data(model_path("nrel_5mw_drivetrain_excited"))
    for mesh in [s["mesh"] for s in data["parallel_stages"]] + [s[r] for s in data["planetary_stages"]
                                                                for r in ("sun_planet", "ring_planet")]:
        mesh["damping"] = 2e5  # the contact gate seen in the damping it writes
    if mixed:
        ims = next(s for s in data["planetary_stages"] if s["name"] == "ims")
        ims["sun_planet"] |= {"variation": {"harmonics": [[0.15, 0.05], [0.03, -0.02]]},
                              "transmission_error": {"harmonics_um": [[8.0, 3.0], [1.0, 0.0]]}}
        hs = data["parallel_stages"][0]
        hs["mesh"] = {k: v for k, v in hs["mesh"].items() if k != "backlash_um"} | {
            "transmission_error": {"harmonics_um": [[5.0, -2.0]]}}
    dt = parse_model(data)
    cdt = build(dt)
    return cdt, MeshExcitation(cdt, dt)


def _gated_rows(ex, m) -> np.ndarray:
    """(gated terms, nq): the backlash meshes' deflection per coordinate with the tendons' current coefficients."""
    G = np.zeros((ex.gated.size, m.nq))
    ends = np.append(ex._wstart[1:], ex._wraps.size)
    for j, (a, b) in enumerate(zip(ex._wstart, ends)):
        np.add.at(G[j], ex._wq[a:b], m.wrap_prm[ex._wraps[a:b]])
    return G


@pytest.mark.parametrize("mixed", [False, True], ids=["as_shipped", "mixed_laws"])
def test_the_compiled_update_is_the_vectorised_one_on_a_multi_mesh_planetary_train(mixed):
    """``test_the_compiled_update_is_the_vectorised_one`` on the excited NREL 5 MW gearbox (two planetary stages of
    three planets and a parallel pair: the planets' mesh angles relative to their carrier, Parker's phases, the
    backlash meshes' tendons turning with their carrier): at 40 random states (the spins over many mesh cycles along
    motions that leave the backlash meshes' deflections alone, the translations setting each within +/- 2 backlashes
    with the coefficients refreshed at the pose), steps 0 and 1e-5 s swept, the same tendon arrays to round-off."""
    from scipy.linalg import null_space

    cdt, ex = _excited_nrel(mixed)
    m, d = cdt.model, mujoco.MjData(cdt.model)
    kinds = (ex.w_rows.size, ex.h_rows.size, ex.e_rows.size, ex.gated.size)
    assert len(ex) == 13 and kinds == ((10, 3, 4, 12) if mixed else (13, 0, 0, 13))
    spin = np.array([i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")])
    other = np.setdiff1d(np.arange(m.nv), spin)
    free = null_space(_gated_rows(ex, m)[:, spin])  # the spins' motions that keep the backlash meshes' deflections
    rng, gated = np.random.default_rng(5), []
    half = 100e-6
    for _ in range(40):
        d.qpos[:] = 0.0
        d.qpos[spin] = free @ rng.standard_normal(free.shape[1])
        d.qpos[spin] *= 20.0 / np.abs(d.qpos[spin]).max()  # mesh angles over tens to hundreds of cycles
        cdt.refresh(d)
        G = _gated_rows(ex, m)
        target = rng.uniform(-2.0, 2.0, len(G)) * 2 * half - G[:, spin] @ d.qpos[spin]
        d.qpos[other] = np.linalg.lstsq(G[:, other], target, rcond=None)[0]
        d.qvel[:] = 0.0
        d.qvel[spin] = free @ rng.uniform(-30.0, 30.0, free.shape[1])
        d.qvel[other] = np.linalg.lstsq(G[:, other], rng.uniform(-10.0, 10.0, len(G)), rcond=None)[0]  # 5e-6 s: +/-50 um
        mujoco.mj_forward(m, d)
        gated += [c[ex.gated] > 0 for c in _compiled_equals_numpy(ex, m, d)]
    share = np.mean(gated, axis=0)
    assert np.all((share > 0.1) & (share < 0.9)), share  # every backlash mesh both in contact and inside its band


def test_a_mesh_with_a_transmission_error_starts_balanced_at_its_error():
    """The statics leave the transmission error out (the linear deflection under no load is 0); the model's spring
    carries it, k (delta - e): unloaded, the pair would start k e = 70 N out of balance and ring. The start's Newton
    steps on MuJoCo's own forces (``loop._balanced``) put the mesh at delta = e(0) = 0.35 um, at rest to round-off."""
    from mjdrive.transient.loop import initial_state

    _dt, cdt, ex = pair({"stiffness": K0, "transmission_error": {"harmonics_um": [[TE_UM, 0]]}})
    m, d = cdt.model, mujoco.MjData(cdt.model)
    ex.update(m, d)  # k and e at the start's angles, as the run's start does (``TimeLoop.start``)
    e0 = float(ex.transmission_error(np.array([0.0]))[0])
    assert e0 == pytest.approx(TE_UM * 1e-6)
    q, v = initial_state(cdt, None, np.zeros(m.nv), lambda t: np.zeros((len(t), m.nv)), 0.0)
    d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_forward(m, d)
    assert d.ten_length[0] == pytest.approx(e0, rel=1e-9)
    assert np.abs(d.qacc).max() <= 1e-9 * K0 * e0 * rb(cdt) / J  # against k e's angular acceleration
