"""The flank the NREL 5 MW planetary stages mesh on: a wind turbine's rotor drives the carrier of the
low-speed stage (+z, the rotor's direction of rotation), the carrier the planets, the planets the sun; the
sun of the intermediate stage is driven the same way, and the high-speed wheel drives the pinion. Under the
rated driving torque every mesh spring must be compressed (force > 0, docs/channels.md): the teeth push,
and the loads report's "drive" flank is the loaded one. Magnitudes: the hand calculation of test_nrel
(T / (N r_b cos beta_b) with the ideal ratios)."""

import numpy as np
import pytest

import mjdrive as md
from mjdrive.analysis.static import static_stiffness
from mjdrive.analysis.steady import rigid_rotation

from tests.test_nrel import MODEL, RATED_ROTOR, hand_mesh_forces


def test_rated_driving_torque_compresses_every_mesh():
    cdt = md.build(md.load_model(MODEL))
    mode = rigid_rotation(cdt, "rotor")
    assert mode[cdt.components["rotor"].dofs["spin"]] > 0  # +RATED_ROTOR on the rotor turning +z: driving, P > 0
    r = static_stiffness(cdt, torque=RATED_ROTOR, input="rotor", fix="generator")
    hand = hand_mesh_forces(RATED_ROTOR)
    meshes = [f"{s}_{k}{i}" for s in ("ls", "ims") for k in ("sun_planet", "ring_planet") for i in (1, 2, 3)] + ["hs"]
    assert set(meshes) == {n for n, e in cdt.elements.items() if e.kind == "mesh"}
    for name in meshes:
        f = r.meshes[name]["force_N"]
        assert f == pytest.approx(hand[name.split("_")[0]], rel=5e-3), name  # positive: compressed
