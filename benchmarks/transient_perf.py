"""CPU cost and in-band error of transient runs, beside Exudyn's generalized-alpha on the same matrices.

    python -m benchmarks.transient_perf [--duration 1.0] [--models lp,nrel] [--bands 1500,500,100] [--no-exudyn]

The seed grid-fault case (``models/cases/seed_grid_fault.yaml``: start-up ramp, a 9.1 kN m 20 Hz fault at
0.5 s, rotor held by a flywheel, seed mesh damping, 2 % modal damping at 1.5 kHz), ``--duration`` s long,
on Lin & Parker's N = 4 stage (rigid level, 42 DOF) and the NREL 5 MW drive train (247 DOF), per band
(``bandwidth_hz``; output at max(2 kHz, 4 x band) so that the band edge is below Nyquist):

- mjdrive: ``transient.run`` with the scheme and step it chooses and proves; CPU-s per DOF per simulated second
  of the time loop (``CPU-s/DOF/s``) and of the whole process (``whole``: ``run_case`` from the description to the
  written files, the preparation's build and probes, the loop, the shadow windows, the summary; issue 24's
  acceptance counts this one), the preparation (``prep CPU-s``, run.json ``preparation_cpu_s``) and the shadow
  windows (``verif CPU-s``, with their share of the loop) apart, its CPU per step
  (``us/step``) beside one bare ``mj_step`` of the same kind measured in this process (``mj_step``: the floor of
  any scheme calling MuJoCo once per step; nan for the linear map, which does not call MuJoCo per step);
- in-band error: against a converged reference of the same case, RK4 at min(a quarter of the 1.5 kHz band's
  chosen step, omega h = 2 for the stiffest mode), both low-passed at the band edge (zero-phase 4th-order
  Butterworth): the element-scaled in-band error (``mjdrive.transient.probes.element_error``: per mesh and
  bearing, max|x - x_ref| over its largest force swing, max over elements; no floor beyond numerical zeros);
- Exudyn 1.13 generalized-alpha (spectral radius 0.9, modified Newton) on M, C, K of
  ``mjdrive.analysis.linear.linearise`` of the same prepared model, the same loads (a Python load function,
  as a user of Exudyn writes it) and starting state, at several steps; its CPU time at mjdrive's in-band
  error is interpolated (log-log) and the ratio mjdrive / Exudyn printed, measured in this process.
  Skipped with a note when Exudyn is not installed (``pip install exudyn``, or the ``peers`` extra).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from mjdrive.analysis.linear import linearise
from mjdrive.description.case import LoadCase
from mjdrive.description.loader import load_model
from mjdrive.transient import load_run, prepare, run_case
from mjdrive.transient.block import BlockRecorder
from mjdrive.transient.inputs import Loads
from mjdrive.transient.loop import initial_state
from mjdrive.transient.probes import element_error
from mjdrive.transient.recorder import make_recorder

ROOT = Path(__file__).resolve().parents[1]
MODELS = {"lp": ("lin_parker_1999_n4 (rigid)", "lin_parker_1999_n4", "rigid"),
          "nrel": ("nrel_5mw_drivetrain", "nrel_5mw_drivetrain", None)}
# CPU-s per DOF per simulated second (issue 24's acceptance: NREL at 1.5 kHz <= 0.003; issue 13's for the others)
TARGETS = {("lp", 1500.0): 0.003, ("nrel", 1500.0): 0.003, ("nrel", 100.0): 0.001}


def case_for(duration: float, band: float, level: str | None) -> LoadCase:
    data = yaml.safe_load((ROOT / "models" / "cases" / "seed_grid_fault.yaml").read_text())
    data.update(duration=duration, bandwidth_hz=band, output_rate_hz=max(2000.0, 4 * band))
    if duration < 0.6:
        data["generator"]["torque_signal"]["sum"][1]["grid_fault"]["start"] = duration / 2
    if level:
        data["level"] = level
    return LoadCase.model_validate(data)


def error(t, Y, t_ref, Y_ref, names, band) -> float:
    """The in-band error (module docstring) of channels Y (n, channels) against the reference (same names)."""
    stride = int(round((t[1] - t[0]) / (t_ref[1] - t_ref[0])))
    Yr, tr = Y_ref[::stride][:len(t)], t_ref[::stride][:len(t)]
    return element_error(t, Y, tr, Yr, names, band)[0]


def channel_matrix(ch: dict, names: list[str]) -> np.ndarray:
    return np.column_stack([ch[n] for n in names])


def exudyn_runs(p, loads: Loads, duration: float, out_rate: float, steps_per_sample: list[int]) -> list[tuple]:
    """(h, CPU s, times, force channels) of Exudyn generalized-alpha runs on the linearised prepared model."""
    import exudyn as exu
    from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2, SensorNode

    cdt = p.cdt
    lin = linearise(cdt)
    q0, v0 = initial_state(cdt, p.generator, p.qvel0, loads, 0.0)
    tg = np.linspace(0.0, duration, 20001)
    Ug = loads(tg)
    Uu, sv, Vt = np.linalg.svd(Ug, full_matrices=False)
    r = int(np.sum(sv > 1e-12 * max(sv[0], 1e-300)))
    coef, basis = Uu[:, :r] * sv[:r], Vt[:r]  # loads(t) = sum_k coef_k(t) basis_k (exact on the grid)
    rec = make_recorder(cdt, None)
    brec = BlockRecorder(cdt, rec)
    out = []
    for k in steps_per_sample:
        h = 1.0 / out_rate / k
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        n = cdt.nv
        node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n, initialCoordinates=list(q0),
                                           initialCoordinates_t=list(v0), numberOfODE2Coordinates=n))

        def force(mbs, t, item, q, q_t):
            c = [np.interp(t, tg, coef[:, j]) for j in range(r)]
            return np.dot(c, basis)

        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=lin.M, stiffnessMatrix=lin.K,
                                        dampingMatrix=lin.C, forceUserFunction=force))
        sq = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True, outputVariableType=exu.OutputVariableType.Coordinates))
        sv_ = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                       outputVariableType=exu.OutputVariableType.Coordinates_t))
        mbs.Assemble()
        ss = exu.SimulationSettings()
        ss.timeIntegration.numberOfSteps = int(round(duration / h))
        ss.timeIntegration.endTime = duration
        ss.timeIntegration.verboseMode = 0
        ss.timeIntegration.newton.useModifiedNewton = True
        ss.timeIntegration.generalizedAlpha.spectralRadius = 0.9
        ss.solutionSettings.writeSolutionToFile = False
        ss.solutionSettings.sensorsWritePeriod = 1.0 / out_rate
        ss.displayStatistics = False
        c0 = time.process_time()
        mbs.SolveDynamic(ss)
        cpu = time.process_time() - c0
        Q, V = mbs.GetSensorStoredData(sq), mbs.GetSensorStoredData(sv_)
        Y = brec.values(Q[:, 1:], V[:, 1:], np.zeros_like(V[:, 1:]))
        out.append((h, cpu, Q[:, 0], Y))
    return out


def bare_step_cpu(m, step, n: int = 3000) -> float:
    """CPU s of one bare ``mj_step`` as the run's step calls it (the core: ``discrete`` at its substep; the
    pipeline stages the run switches off, off), measured here beside the run: the floor of any scheme that
    calls MuJoCo once per step."""
    import mujoco

    from mjdrive.transient.core import disable_unused
    from mjdrive.transient.probes import set_method

    set_method(m, step.dt, step.scheme)
    disable_unused(m)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, 100)
    c0 = time.process_time()
    mujoco.mj_step(m, d, n)
    return (time.process_time() - c0) / n


def at_equal_error(err: float, runs: list[tuple]) -> tuple[float, str]:
    """Exudyn's CPU time at in-band error ``err`` (log-log interpolation between its runs) and how it was had."""
    e = np.array([x[0] for x in runs])
    c = np.array([x[1] for x in runs])
    order = np.argsort(e)
    e, c = e[order], c[order]
    if err < e[0]:
        # extrapolate along its last clear convergence (errors at least 1.5x apart); none: an error floor (its
        # linear model's own: the soft ties, the frozen coefficients)
        far = np.flatnonzero(e >= 1.5 * e[0])
        slope = np.log(c[far[0]] / c[0]) / np.log(e[far[0]] / e[0]) if len(far) else 0.0
        floor = len(e) < 2 or e[1] < 1.5 * e[0]  # its two smallest errors alike: no convergence left
        if floor or not slope < -0.1:  # its cheapest run at its floor: mjdrive is at least this much better
            at = int(np.flatnonzero(e <= 1.1 * e[0])[np.argmin(c[e <= 1.1 * e[0]])])
            return float(c[at]), f"its floor {e[0]:.2g} > mjdrive's error: its cheapest run at the floor"
        return float(c[0] * (err / e[0]) ** slope), "extrapolated"
    if err > e[-1]:
        return float(c[-1]), "at its largest step"
    return float(np.exp(np.interp(np.log(err), np.log(e), np.log(c)))), "interpolated"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--models", default="lp,nrel")
    ap.add_argument("--bands", default="1500,500,100")
    ap.add_argument("--no-exudyn", action="store_true")
    ap.add_argument("--spin-s", type=float, default=1.0, help="duration of the spinning comparison (0: none)")
    a = ap.parse_args(argv)
    bands = [float(b) for b in a.bands.split(",")]
    try:
        if a.no_exudyn:
            raise ImportError
        import exudyn  # noqa: F401
        have_exudyn = True
    except ImportError:
        have_exudyn = False
    tmp = Path(tempfile.mkdtemp(prefix="mjdrive_perf_"))
    print(f"seed grid-fault case, {a.duration:g} s (fault at {min(0.5, a.duration / 2) if a.duration < 0.6 else 0.5:g} s)")
    head = (f"{'model':27s} {'band Hz':>7s} {'scheme':>9s} {'h [s]':>9s} {'CPU-s/DOF/s':>11s} {'target':>7s} "
            f"{'in-band err':>11s} {'whole':>8s} {'prep CPU-s':>10s} {'verif CPU-s':>16s} {'us/step':>8s} {'mj_step':>8s} | "
            f"{'Exudyn CPU-s/DOF/s at equal err':>31s} {'mjdrive/Exudyn':>14s}")
    print(head)
    for key in a.models.split(","):
        label, model, level = MODELS[key]
        for line in _model_rows(key, label, model, level, bands, a.duration, tmp, have_exudyn):
            print(line, flush=True)
    if not have_exudyn:
        print("Exudyn column skipped: exudyn is not installed (pip install exudyn, or the 'peers' extra)")
    if a.spin_s > 0:
        for line in spin_rows(a.spin_s, tmp):
            print(line, flush=True)
    print("error: the element-scaled in-band error (probes.element_error: per mesh and bearing, max |x - x_ref| after a "
          "low-pass at the band edge over the element's peak-to-peak swing); reference RK4 at min(h_1500 / 4, "
          "2 / omega_max)")
    return 0


def _model_rows(key, label, model, level, bands, duration, tmp, have_exudyn):
    """The table's lines of one model (a generator: each printed when ready)."""
    dt_model = load_model(ROOT / "models" / f"{model}.yaml")
    runs = {}
    for band in bands:
        case = case_for(duration, band, level)
        c0 = time.process_time()
        r = run_case(dt_model, case, case_dir=ROOT / "models" / "cases", out_dir=tmp / f"{key}_{band:g}")
        runs[band] = (r, time.process_time() - c0, case)
    h_ref_max = min(runs[max(bands)][0].step.dt / 4, runs[max(bands)][0].step.dt)
    ref_case = case_for(duration, max(bands), level)
    p = prepare(dt_model, ref_case, ROOT / "models" / "cases", integrator="rk4", time_step=1e-9, unchecked=True)
    wmax = float(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(linearise(p.cdt).M, linearise(p.cdt).K))).max()))
    h_ref = min(h_ref_max, 2.0 / wmax)
    ref = run_case(dt_model, ref_case, case_dir=ROOT / "models" / "cases", out_dir=tmp / f"{key}_ref",
                   integrator="rk4", time_step=h_ref, unchecked=True)
    t_ref, ch_ref = load_run(ref.out_dir)
    names = ref.channels
    Y_ref = channel_matrix(ch_ref, names)
    for band in bands:
        r, whole, case = runs[band]
        rec = json.loads((r.out_dir / "run.json").read_text())
        prep, v = rec["preparation_cpu_s"], r.verification
        verif = f"{v.cpu_s:.3g} ({100 * v.share:.3g} %)" if v is not None else "-"
        t, ch = load_run(r.out_dir)
        err = error(t, channel_matrix(ch, names), t_ref, Y_ref, names, band)
        target = TARGETS.get((key, band))
        ex = "skipped (not installed)"
        pe = prepare(dt_model, case, ROOT / "models" / "cases", integrator="rk4", time_step=1e-9, unchecked=True)
        per_step = r.cpu_s / (duration / r.step.dt)
        bare = bare_step_cpu(pe.cdt.model, r.step) if not r.step.scheme.linear else float("nan")  # MuJoCo does not step
        if have_exudyn:
            loads = Loads(pe.cdt, pe.inputs, pe.generator, pe.flywheel, pe.qvel0, pe.rotor_speed, duration)
            k0 = max(1, int(round(1.0 / case.output_rate_hz / r.step.dt)))
            # the linear map's step is the output interval: Exudyn needs smaller steps to reach its error
            ks = [1, 2, 4, 8, 16] if r.step.scheme.linear else sorted({max(1, k0 // 4), max(1, k0 // 2), k0, 2 * k0})
            xr = exudyn_runs(pe, loads, duration, case.output_rate_hz, ks)
            pts = [(error(tx, Yx, t_ref, Y_ref, names, band), cpu) for h, cpu, tx, Yx in xr]
            cpu_x, how = at_equal_error(err, pts)
            per = cpu_x / (pe.cdt.nv * duration)
            ex = f"{per:10.4g} ({how}; " + ", ".join(f"h {h:.3g}: {e:.2g}" for (h, *_), (e, _) in zip(xr, pts)) + ")"
            floor = "floor" in how  # mjdrive's error below anything Exudyn reaches: the ratio is an upper bound
            ex += (f" {'<=' if floor else ''}{r.cpu_s / cpu_x:.3g}x" if np.isfinite(cpu_x) and cpu_x > 0
                   else " mjdrive only")
        yield (f"{label:27s} {band:7g} {r.step.integrator:>9s} {r.step.dt:9.3g} {r.cpu_s_per_dof_per_sim_s:11.4g} "
               f"{(f'{target:g}' if target else '-'):>7s} {err:11.3g} {whole / (rec['n_dof'] * rec['time_reached_s']):8.4g} "
               f"{prep:10.3g} {verif:>16s} {1e6 * per_step:8.2f} "
               f"{1e6 * bare:8.2f} | {ex}")
    yield f"{'':27s} reference: rk4 at {ref.step.dt:.3g} s, {ref.cpu_s_per_dof_per_sim_s:.4g} CPU-s/DOF/s"


def spin_rows(duration: float, tmp: Path) -> list[str]:
    """The flexible pinion at 1500 rpm (benchmarks.flex_spin's case, ``duration`` s): the old choice (RK4 at its
    stability step) beside the automatic one, CPU-s/DOF/s in this process, flex_spin's checks on both."""
    from benchmarks.flex_spin import CASE, MODEL, evaluate
    from mjdrive import build
    from mjdrive.description.case import load_case

    case, case_dir = load_case(CASE)
    case = case.model_copy(update={"duration": duration})
    dm = load_model(MODEL)
    cdt = build(dm)
    out = []
    res = {}
    for label, kw in (("old choice (rk4)", {"integrator": "rk4"}), ("automatic", {})):
        r = run_case(dm, case, case_dir=case_dir, out_dir=tmp / f"spin_{len(res)}", **kw)
        t, ch = load_run(r.out_dir)
        e = evaluate(cdt, t, ch)
        res[label] = r
        out.append(f"flexible pinion 1500 rpm, {duration:g} s, {label:17s}: {r.step.integrator} at {r.step.dt:.3g} s, "
                   f"{r.cpu_s_per_dof_per_sim_s:.4g} CPU-s/DOF/s; settled error {100 * e['settled_error']:.4f} % "
                   f"(tolerance 1 %), RMS first/last {e['rms_first_um']:.4f} / {e['rms_last_um']:.4f} um")
    old, new = res["old choice (rk4)"], res["automatic"]
    out.append(f"  CPU efficiency automatic / old: {old.cpu_s_per_dof_per_sim_s / new.cpu_s_per_dof_per_sim_s:.2f}x "
               "(target >= 2x; 10 s tolerances: python -m benchmarks.flex_spin)")
    return out


if __name__ == "__main__":
    sys.exit(main())
