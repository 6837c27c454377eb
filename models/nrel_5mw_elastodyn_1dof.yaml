# The NREL 5 MW drive train as the design codes see it (OpenFAST ElastoDyn; Jonkman et al. 2009):
# rotor inertia 3.8677e7 kg m^2 (incl. hub), one torsional spring DTTorSpr = 8.67637e8 N m/rad on
# the low-speed side, an ideal gearbox GBRatio = 97 and the generator inertia 534.116 kg m^2 on the
# high-speed side. The gearbox input is a massless point in ElastoDyn; here a 1 kg m^2 disc tied
# rigidly (ratio 97) to the generator (its own mode is far above the drive-train mode).
name: nrel_5mw_elastodyn_1dof
description: ElastoDyn-equivalent drive train of the NREL 5 MW turbine (one torsional DOF + rigid gearbox)
level: torsional
components:
  - {name: rotor, mass: 110.0e3, inertia: {polar: 3.8677e7}, role: rotor}
  - {name: gearbox_input, mass: 10.0, inertia: {polar: 1.0}, position: [0, 0, 2.0], role: shaft}
  - {name: generator, mass: 1900.0, inertia: {polar: 534.116}, position: [0, 0, 5.0], role: generator}
couplings:
  - {name: DTTorSpr, between: [rotor, gearbox_input], kind: torsional, torsional: 8.67637e8, torsional_damping: 6.215e6}
  - {name: GBRatio, between: [gearbox_input, generator], kind: rigid, ratio: 97.0}
drive: {input: rotor, output: generator}
