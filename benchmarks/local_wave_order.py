"""The order of linear-local's map with each local stiffness law (issue 24, item 5): the toothed Lin & Parker stage of
tests/test_phasing_lin_parker.py at 600 rpm (carrier; mesh frequency 1030 Hz, its eight meshes turning with the
carrier), 200 N m, the followed map with the local forces (``angle_follow._steps``) stepped over 0.04 s at 4e-5, 2e-5,
1e-5 and 5e-6 s from one state (the translations displaced by ``--displace`` m, random), optionally with a torque ramp
on the sun (300 N m over 5-15 ms: the spins accelerate). Printed: the largest difference of the translations between
successive steps (at 1 ms samples), relative to the finest run's largest translation, and the ratios (4: second order,
2: first order).

    python -m benchmarks.local_wave_order [--law harmonic|rect|mean] [--ramp] [--displace 2e-5] [--backlash 0]
        [--save states.npz]

Also printed: the local forces' solves a step and the steps with a contact event (``angle_follow._Local.stats``);
``--backlash`` (um) gives every mesh's local force a dead band of +/- half of it (the map's only: the contact
losses and regains of the displaced start); ``--save``: the runs' positions, to compare two versions' states.

``harmonic``: the stage's own k = k0 (1 + 0.05 cos + 0.04 cos 2 + ...); ``rect``: every mesh a rectangular wave, high
(1.133 k0) over 0.6 of a cycle, low (0.8 k0) over the rest (mean k0); ``mean``: k = k0 (the bulk's own law).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def stage(rpm: float = 600.0):
    """The toothed Lin & Parker stage (tests/test_phasing_lin_parker.py) at ``rpm``, 200 N m, prepared for a direct
    run of the linear maps: (compiled model, its loads, its mesh excitation restored to the bulk as compiled, start
    positions, start velocities). Shared with tests/test_local_forces.py."""
    sys.path.insert(0, str(ROOT / "tests"))
    from test_phasing_lin_parker import toothed_lin_parker

    from mjdrive.description.case import load_case
    from mjdrive.description.loader import parse_model
    from mjdrive.transient.excitation import MeshExcitation
    from mjdrive.transient.inputs import Loads
    from mjdrive.transient.loop import initial_state
    from mjdrive.transient.run import prepare

    case = {"name": "lp", "duration": 0.05, "output_rate_hz": 2000, "bandwidth_hz": 300,
            "initial": {"component": "@input", "speed_rpm": rpm}, "rotor": {"component": "@input", "speed_rpm": rpm},
            "generator": {"model": "torque", "component": "@output", "torque_signal": {"constant": 200.0}},
            "damping": {"modal_ratio": 0.05, "at_hz": 300, "mesh_seed_ratio": True}}
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "lp.yaml"
        p.write_text(yaml.safe_dump(case))
        c, d = load_case(p)
    dt = parse_model(toothed_lin_parker())
    pp = prepare(dt, c, d, integrator="rk4", time_step=1e-5, unchecked=True)
    cdt = pp.cdt
    loads = Loads(cdt, pp.inputs, pp.generator, pp.flywheel, pp.qvel0, pp.rotor_speed, c.duration)
    gears = MeshExcitation(cdt, dt)
    q0, v0 = initial_state(cdt, pp.generator, pp.qvel0, loads, 0.0)
    gears.restore()  # the bulk as compiled
    return cdt, loads, gears, q0, v0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--law", choices=("harmonic", "rect", "mean"), default="rect")
    ap.add_argument("--ramp", action="store_true")
    ap.add_argument("--displace", type=float, default=2e-5)
    ap.add_argument("--backlash", type=float, default=0.0, help="um: a dead band of +/- half of it on every mesh")
    ap.add_argument("--save", help="an .npz of the runs' positions (to compare two versions' states)")
    a = ap.parse_args(argv)
    from mjdrive.transient.angle_follow import FollowingMap
    from mjdrive.transient.linear_map import LinearEquations, LinearMap
    from mjdrive.transient.local_forces import LocalForces

    cdt, loads, gears, q0, v0 = stage()
    lm = LinearEquations(cdt, q0, v0)
    local = LocalForces(gears)
    if a.law == "mean":
        local.hA[:] = 0.0
    elif a.law == "rect":
        local.kind[:] = 1
        local.wave[:, 0], local.wave[:, 1], local.wave[:, 2] = 0.6, 0.8, 1.0 + 0.4 * 0.2 / 0.6
    local.lo0[:], local.hi0[:] = -0.5e-6 * a.backlash, 0.5e-6 * a.backlash
    ll = lm.with_local(local)
    spin = [i for i, lb in enumerate(cdt.dof_labels) if lb.endswith(":spin")]
    trans = [i for i, lb in enumerate(cdt.dof_labels) if not lb.endswith(":spin")]
    dq = np.zeros(cdt.nv)
    dq[trans] = a.displace * np.random.default_rng(1).standard_normal(len(trans))
    res, saved, counts = {}, {}, []
    for h in (4e-5, 2e-5, 1e-5, 5e-6):
        n = int(round(0.04 / h))
        t = h * np.arange(n + 1)
        F = loads(t)
        if a.ramp:
            F[:, spin[0]] += 300.0 * np.clip((t - 0.005) / 0.01, 0, 1)
        fm = FollowingMap(ll, h, LinearMap(ll, h))
        W, _ = fm.run(ll.to_w(q0 + dq, v0, 0.0), F, np.arange(n + 1), t)
        steps, solves, events, unsettled, in_events = fm.local.stats
        counts.append(f"{h:g} s: {solves / steps:.4f} solves a step ({solves} in {steps}), {events} steps with an event "
                      f"({in_events} solves), {unsettled} unsettled")
        Q = ll.physical(W, t)[0]
        saved[f"Q_{h:g}"] = Q
        k = int(round(1e-3 / h))
        res[h] = (Q[::k] - q0 - np.outer(t[::k], v0))[:, trans]
    if a.save:
        np.savez(a.save, **saved)
    print("local forces' solves (angle_follow._Local.stats): " + "; ".join(counts))
    hs = sorted(res, reverse=True)
    scale = np.abs(res[hs[-1]]).max()
    diff = [np.abs(res[x] - res[y]).max() / scale for x, y in zip(hs, hs[1:])]
    print(f"law {a.law}{', torque ramp' if a.ramp else ''}{f', backlash {a.backlash:g} um' if a.backlash else ''}: differences between successive steps "
          f"{', '.join(f'{x:.3g}' for x in diff)} (relative to the largest translation {scale:.3g} m), ratios "
          f"{', '.join(f'{x / y:.2f}' for x, y in zip(diff, diff[1:]))} (4: second order, 2: first)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
