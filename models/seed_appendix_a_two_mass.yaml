# The 'traditional design code' drive train of the seed's appendix A (fig. A.1, eq. A.1/A.2): the
# rotor inertia and one torsional spring (the whole drive train, referred to the rotor side), a
# gear ratio of 100 and the generator inertia on the high-speed side. The gearbox is a rigid tie
# (ratio 100) between a light low-speed shaft and the generator; a slip-damper generator model
# in a load case (or the sweep in the tests) moves the drive-train mode from the free value
# (10.7 Hz, eq. A.2) to the free-fixed one, sqrt(K / I_rotor) / 2 pi = 5.38 Hz.
name: seed_appendix_a_two_mass
description: two-mass drive train of the seed's appendix A (rotor, 5 GN m/rad, ratio 100, generator)
level: torsional
components:
  - {name: rotor, mass: 110.0e3, inertia: {polar: 4.38e6}, role: rotor}
  - {name: low_speed_shaft, mass: 1.0, inertia: {polar: 1.0e-2}, role: shaft, position: [0, 0, 2.0]}
  - {name: generator, mass: 1900.0, inertia: {polar: 147.0}, role: generator, position: [0, 0, 4.0]}
couplings:
  - {name: drive_train, between: [rotor, low_speed_shaft], kind: torsional, torsional: 5.0e9}
  - {name: gearbox, between: [low_speed_shaft, generator], kind: rigid, ratio: 100.0}
drive: {input: rotor, output: generator}
