"""The accumulated-phase bound weighs each in-band mode by the share of an element's force swing that the case's
loads can leave ringing in it (``stepping.modal_participation``): a mode the loads cannot excite does not set the
step, a mode a load step excites fully weighs 1 (issue 24: taking every mode at full amplitude asked the 600 s NREL
fatigue case for 18.7x its CPU target)."""

import numpy as np
from conftest import model_path

import mjdrive as md
from mjdrive.analysis.linear import linearise_state
from mjdrive.transient.block import BlockRecorder
from mjdrive.transient.recorder import make_recorder
from mjdrive.transient.stepping import Excitation, accumulated_phase, modal_participation


def _excitation(cdt, f: np.ndarray) -> Excitation:
    rec = make_recorder(cdt, None)
    brec = BlockRecorder(cdt, rec)
    cols = [i for i, n in enumerate(rec.names) if n.startswith(("mesh/", "bearing/")) and n.endswith("_N")]

    def channels(Q, V, pose=None):
        return brec.values(Q, V, np.zeros_like(V), pose=pose)[:, cols]

    def loads(t):  # a step of f at 0.5 s
        return (np.asarray(t)[:, None] >= 0.5) * f[None, :]

    return Excitation(loads, None, channels, 0.4, 0.2, tuple(rec.names[i] for i in cols))


def test_a_torque_step_leaves_the_symmetric_stages_translational_modes_unexcited():
    cdt = md.build(md.load_model(model_path("lin_parker_1999_n4")), level="rigid")
    rest = linearise_state(cdt, np.zeros(cdt.nv), np.zeros(cdt.nv))
    f = np.zeros(cdt.nv)
    f[cdt.components["sun"].dofs["spin"]] = 100.0
    f[cdt.components["carrier"].dofs["spin"]] = -100.0 * 4.0  # a balanced-ish torque pair (inertia relief takes the rest)
    fhz, w = modal_participation(rest, _excitation(cdt, f), 1.0)
    assert np.all((w >= 0) & (w <= 1))
    # Lin & Parker's translational modes come in degenerate pairs; a torque on a symmetric stage excites none of them
    pairs = [i for i in range(len(fhz) - 1) if abs(fhz[i + 1] - fhz[i]) <= 1e-6 * fhz[i]]
    assert pairs, fhz
    assert max(max(w[i], w[i + 1]) for i in pairs) < 1e-6, (fhz, w)
    assert w.max() > 0.1  # the rotational modes it does excite weigh
    # the weight is a ratio: the load's size does not change it
    np.testing.assert_allclose(modal_participation(rest, _excitation(cdt, 10 * f), 1.0)[1], w, rtol=1e-8, atol=1e-12)


def test_accumulated_phase_takes_the_nearest_modes_weight():
    modes = [{"frequency_hz": 100.0, "damping_ratio": 1e-3, "frequency_error": 1e-4}]
    full = accumulated_phase(modes, 10.0)["phase_error_over_memory"]
    # delta / (e zeta): its memory 1.59 s is shorter than the run, the ring's error peaks there at e^-1 of its start
    assert abs(full - 1e-4 / 1e-3 / np.e) < 1e-12
    short = accumulated_phase(modes, 0.5)  # the run ends before the memory: 2 pi f delta T exp(-T / tau)
    assert abs(short["phase_error_over_memory"] - 2 * np.pi * 100 * 1e-4 * 0.5 * np.exp(-0.5 * 2 * np.pi * 0.1)) < 1e-12
    undamped = accumulated_phase([dict(modes[0], damping_ratio=0.0)], 10.0)  # no decay: the whole run
    assert abs(undamped["phase_error_over_memory"] - 2 * np.pi * 100 * 1e-4 * 10.0) < 1e-12
    half = accumulated_phase(modes, 10.0, (np.array([50.0, 101.0]), np.array([1.0, 0.5])))
    assert abs(half["phase_error_over_memory"] - 0.5 * full) < 1e-15 and half["phase_worst_weight"] == 0.5
    far = accumulated_phase(modes, 10.0, (np.array([50.0, 120.0]), np.array([0.0, 0.0])))  # none within 5 %: 1
    assert far["phase_error_over_memory"] == full
