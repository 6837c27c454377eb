# A representative three-stage multi-megawatt drive train for transient and modal studies, built
# from the public NREL 5 MW reference gearbox (Nejad et al., Wind Energy 19 (2016) 1089-1106; data
# transcribed in benchmarks/reference/nrel_5mw_gearbox.yaml): the real gear geometry of the three
# stages (spur planetary 19/17/56, spur planetary 18/36/93, helical parallel 24/95, three planets
# each; total ratio 96.354), the SIMPACK mesh stiffnesses, and bearing stiffnesses from the tables
# lumped per shaft at the centre of mass. Simplifications (this is NOT the detailed NREL model of the
# wind-turbine issue): rotor and main shaft torsional only (rotor inertia 3.8677e7 kg m^2, ElastoDyn);
# main, intermediate and high-speed shafts as torsional springs G J / L (G = 80 GPa, sizes from the
# reference); ring gears fixed to the housing; floating suns on a soft radial support (1e9 N/m);
# the stage-2 planet/carrier radial stiffness taken as 1.2e9 N/m (the transcription flags a
# suspected column swap with 6e7); planet axial stiffness 1e8 N/m (the CRBs of the table carry no
# axial load: 9.1e4 N/m; the planets are located axially by other parts); flexible coupling
# 5e5 N m/rad (no published value);
# generator inertia 534.116 kg m^2 (ElastoDyn). Gears, planets and carriers take mass and
# inertia from their solids, steel 7850 kg/m^3.
name: mw_three_stage_drivetrain
description: representative 5 MW three-stage drive train (NREL 5 MW gear data, simplified supports)
level: rigid
components:
  - {name: rotor, mass: 110.0e3, inertia: {polar: 3.8677e7}, position: [0, 0, -4.0], level: torsional, role: rotor}
  - name: carrier1
    inertia: from_geometry
    density: 7850.0
    shape: {cylinder: {outer_radius: 1.15, inner_radius: 0.35, length: 0.30}}
    position: [0, 0, -0.45]
    role: carrier
  - name: sun1
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 19, normal_module_mm: 45, profile_shift: 0.617, face_width: 0.491, bore_radius: 0.15}}
    role: gear
  - {name: ring1, mass: 5000.0, inertia: {polar: 9000.0}, boundary: {x: fixed, y: fixed, z: fixed, tilt_x: fixed, tilt_y: fixed, spin: fixed}, role: ring}
  - name: carrier2
    inertia: from_geometry
    density: 7850.0
    shape: {cylinder: {outer_radius: 0.80, inner_radius: 0.20, length: 0.25}}
    position: [0, 0, 0.75]
    role: carrier
  - name: sun2
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 18, normal_module_mm: 21, profile_shift: 0.389, face_width: 0.55, bore_radius: 0.08}}
    position: [0, 0, 1.15]
    role: gear
  - {name: ring2, mass: 3000.0, inertia: {polar: 3000.0}, position: [0, 0, 1.15], boundary: {x: fixed, y: fixed, z: fixed, tilt_x: fixed, tilt_y: fixed, spin: fixed}, role: ring}
  - name: wheel3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 95, normal_module_mm: 14, helix_angle_deg: 10, profile_shift: 0.669, face_width: 0.36, bore_radius: 0.15}}
    position: [0, 0, 2.2]
    role: gear
  - name: pinion3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 24, normal_module_mm: 14, helix_angle_deg: -10, profile_shift: 0.48, face_width: 0.36, bore_radius: 0.05}}
    position: [0.861, 0, 2.2]
    role: shaft
  - {name: generator, mass: 1900.0, inertia: {polar: 534.116}, position: [0.861, 0, 4.0], level: torsional, role: generator}
planetary_stages:
  - name: ls
    sun: sun1
    ring: ring1
    carrier: carrier1
    geometry: {normal_module_mm: 45, normal_pressure_angle_deg: 20, helix_angle_deg: 0}
    sun_gear: {teeth: 19, profile_shift: 0.617, face_width: 0.491}
    ring_gear: {teeth: 56, profile_shift: -0.501, face_width: 0.491}
    planets:
      count: 3
      inertia: from_geometry
      density: 7850.0
      shape: {gear: {teeth: 17, normal_module_mm: 45, profile_shift: 0.802, face_width: 0.491, bore_radius: 0.20}}
      gear: {teeth: 17, profile_shift: 0.802, face_width: 0.491}
      bearing: {radial: 1.26e10, axial: 1.0e8, tilt: 1.0e9}     # PL-A + PL-B radial; axial: see header
      offset: 0.45
    sun_planet: {stiffness: 8.8807e9}
    ring_planet: {stiffness: 1.006e10}
  - name: ims
    sun: sun2
    ring: ring2
    carrier: carrier2
    geometry: {normal_module_mm: 21, normal_pressure_angle_deg: 20, helix_angle_deg: 0}
    sun_gear: {teeth: 18, profile_shift: 0.389, face_width: 0.55}
    ring_gear: {teeth: 93, profile_shift: 0.117, face_width: 0.55}
    planets:
      count: 3
      inertia: from_geometry
      density: 7850.0
      shape: {gear: {teeth: 36, normal_module_mm: 21, profile_shift: 0.504, face_width: 0.55, bore_radius: 0.19}}
      gear: {teeth: 36, profile_shift: 0.504, face_width: 0.55}
      bearing: {radial: 2.4e9, axial: 1.0e8, tilt: 1.5e8}       # IMS-PL-A + IMS-PL-B (radial, axial: see header)
      offset: 0.40
    sun_planet: {stiffness: 5.6255e9}
    ring_planet: {stiffness: 2.88e10}
parallel_stages:
  - name: hs
    pinion: wheel3          # gear A: the 95-tooth wheel drives the 24-tooth pinion
    wheel: pinion3
    geometry: {normal_module_mm: 14, normal_pressure_angle_deg: 20, helix_angle_deg: 10, centre_distance: 0.861}
    pinion_gear: {teeth: 95, profile_shift: 0.669, face_width: 0.36}
    wheel_gear: {teeth: 24, profile_shift: 0.48, face_width: 0.36}
    mesh: {stiffness: 8.06e9}
bearings:
  - {name: carrier1_bearings, component: carrier1, radial: 2.8e9, axial: 6.6e7, tilt: 1.0e9}      # PLC-A + PLC-B
  - {name: sun1_support, component: sun1, radial: 1.0e9, axial: 1.0e8, tilt: 1.0e8}
  - {name: carrier2_bearings, component: carrier2, radial: 2.4e9, axial: 9.1e7, tilt: 1.5e8}     # IMS-PLC-A + B
  - {name: sun2_support, component: sun2, radial: 1.0e9, axial: 1.0e8, tilt: 1.0e8}
  - {name: wheel3_bearings, component: wheel3, radial: 1.6e9, axial: 1.5e8, tilt: 5.0e8}         # IMS-A, B, C
  - {name: pinion3_bearings, component: pinion3, radial: 1.9e9, axial: 2.8e8, tilt: 5.0e8}       # HS-A, B, C
couplings:
  - {name: main_shaft, between: [rotor, carrier1], kind: torsional, torsional: 9.43e8}           # d 700, L 2000
  - {name: intermediate_shaft, between: [sun1, carrier2], kind: torsional, torsional: 1.27e9}    # d 533, L 500
  - {name: hs_intermediate_shaft, between: [sun2, wheel3], kind: torsional, torsional: 1.45e8}   # d 333, L 666
  - {name: flexible_coupling, between: [pinion3, generator], kind: torsional, torsional: 5.0e5}
drive: {input: rotor, output: generator}
