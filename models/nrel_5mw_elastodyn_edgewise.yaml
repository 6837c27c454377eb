# The ElastoDyn-equivalent drive train of models/nrel_5mw_elastodyn_1dof.yaml with the blades' collective edgewise
# flexibility as one torsional mode, from ElastoDyn's own blade input (models/inputs/NRELOffshrBsline5MW_Blade.dat:
# the distributed mass x AdjBlMs 1.04536, EdgStff and the 1st edge mode polynomial BldEdgSh; Jonkman et al. 2009,
# NREL/TP-500-38060; `mjdrive.mechanics.blade_modes`, `tests/test_blade_modes.py`). Per blade M = int m phi^2 = 1416 kg,
# K = int EI phi''^2 = 6.713e4 N/m (1.0958 Hz with the root held; the full-system asymmetric edgewise modes, which put
# no torque on the hub, are 1.0793 / 1.0898 Hz, Table 9-1), S = int m r phi = 1.2570e5 kg m (r from the shaft axis,
# hub radius 1.5 m): the blades' modal inertia J_b = 3 S^2 / M = 0.8704 of the blades' 3.8561e7 kg m^2 (the rotor's
# 3.8677e7 less the hub's 115.926e3, Table 4-1) = 3.35633e7 kg m^2, on a spring k_e = J_b (2 pi 1.0958 Hz)^2 =
# 1.59106e9 N m/rad; the hub side keeps 3.8677e7 - J_b = 5.11370e6 (the hub and the blades' non-participating
# inertia). Blade damping: ElastoDyn's BldEdDmp 0.477465 % of the edge mode, c = 2 zeta J_b w_e = 2.2067e6 N m s/rad.
# Not included: centrifugal stiffening at 12 rpm (+0.4 % in frequency), precone (-2.5 deg) and the structural twist's
# share of the edge mode out of the rotor plane (S -0.3 %; -1.9 % with ElastoDyn's twisted shape functions,
# `pitched_modes`), the pitch turning the edge mode out of the plane as the blades feather and the flap mode into it
# (measured outside the time loop with ElastoDyn's twisted flap and edge modes turning with the file's pitch:
# grid-loss ring 1.745 -> 1.709 Hz, 2.55 -> 2.77 %, RMS difference 0.438 -> 0.390; `python -m
# benchmarks.grid_loss_rotor_physics`, docs/study.md). (The previous version took J_b = 0.9638 J from the 0.6205 Hz
# locked-generator torsion of Table 9-1, a frequency that hardly depends on J_b: 0.50-0.99 of J give 0.661-0.620 Hz;
# the free-free ring, which depends on it strongly, came out at 1.80 Hz.) With the generator free the coupled
# drive-train mode is 1.75 Hz (`mjdrive modes`; rigid blades: 2.22 Hz). DTTorSpr, DTTorDmp, GBRatio and the generator
# as the one-DOF model. The aerodynamic torque acts on the blades: they are the drive input; `rotor` is the hub (where
# hub loads act, as on the other models).
# Assumption: the torque and its damper -dQ/dOmega act on the blades' disc alone. Spread over the sections instead
# (a section's in-plane speed is the hub's plus the modal one; section dampers chord x r, loads chord x r^2, AeroDyn's
# chord, models/inputs/NRELOffshrBsline5MW_AeroDyn_blade.dat; `mjdrive.mechanics.blade_modes.aero_shares`) the disc
# takes 1.064 of the torque and the hub -0.064, and the grid-loss ring's damping moves from 2.34 to 2.39 % (`python -m
# benchmarks.grid_loss_rotor_physics`): the disc alone is within 0.05 points of it.
name: nrel_5mw_elastodyn_edgewise
description: ElastoDyn-equivalent NREL 5 MW drive train with the blades' collective edgewise mode (two torsional DOFs + rigid gearbox)
level: torsional
components:
  - {name: blades, mass: 53.22e3, inertia: {polar: 3.35633e7}, position: [0, 0, -0.5], role: rotor}
  - {name: rotor, mass: 56.78e3, inertia: {polar: 5.11370e6}, role: rotor}   # the hub with the blades' non-participating inertia
  - {name: gearbox_input, mass: 10.0, inertia: {polar: 1.0}, position: [0, 0, 2.0], role: shaft}
  - {name: generator, mass: 1900.0, inertia: {polar: 534.116}, position: [0, 0, 5.0], role: generator}
couplings:
  - {name: blade_edgewise, between: [blades, rotor], kind: torsional, torsional: 1.59106e9, torsional_damping: 2.2067e6}
  - {name: DTTorSpr, between: [rotor, gearbox_input], kind: torsional, torsional: 8.67637e8, torsional_damping: 6.215e6}
  - {name: GBRatio, between: [gearbox_input, generator], kind: rigid, ratio: 97.0}
drive: {input: blades, output: generator}
