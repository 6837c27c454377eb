# The NREL 5 MW reference drive train (Nejad, Guo, Gao, Moan, Wind Energy 19 (2016) 1089-1106; the
# data as transcribed in benchmarks/reference/nrel_5mw_gearbox.yaml; turbine: Jonkman et al. 2009).
# z runs downwind along the drive line from the hub flange (z = 0); the high-speed stage sits
# beside it at x = 0.861 m (its centre distance).
#
# Parts and levels:
# - rotor: rigid inertia (110 t, 3.8677e7 kg m^2 polar = ElastoDyn's rotor incl. hub; transverse
#   half of it), mounted on the main shaft's hub flange;
# - main shaft: beam shaft d 700 mm x 2000 mm (solid; shafts table), steel; INP-A (CARB, front) on the
#   bed plate, INP-B (SRB, locating) in the gearbox housing: with the two torque arms this is the
#   three-point suspension. DOUBTFUL: the table's bearing positions 0.333 L and 1.167 L (the second
#   lies beyond the shaft); chosen: INP-A at 0.333 L = 0.666 m, INP-B at L - 0.333 m = 1.667 m;
# - stage 1 (spur planetary 19/17/56, m 45, three planets) and stage 2 (18/36/93, m 21) from their
#   real geometry (profile shifts, face widths; the centre distances 863/584 mm follow); carriers
#   and planets take mass and inertia from their solids, steel 7850 kg/m^3 (carrier plates as
#   discs of the stated sizes: a simplification); carrier 1 is mounted on the main shaft's end;
# - the housing is ring 1 (20 t, a cylinder R 1.3 m x 2.5 m: assumed, not published); ring 2 is bolted
#   to it (1e11 N/m, N m/rad: assumed); the housing hangs on two torque arms at +/-1.2 m (bushings
#   6e8 N/m vertical, 2e8 N/m horizontal each: assumed, no published value);
# - planet bearings PL-A + PL-B (and IMS-PL-A + B): each pair lumped at the planet centre, radial =
#   2 x mean(K_y, K_z), tilt = 2 k_r (s/2)^2 + 2 K_beta with s = 0.3 m (stage 1) / 0.25 m (stage 2);
#   axial: the CRBs carry none (9.1e4 N/m), the planets are located by 1e8 N/m (assumed);
# - DOUBTFUL stage-2 bearing cells: K_y 6e7 (radial) next to K_z 1.2e9 looks like a column swap with
#   K_x; chosen: radial 1.2e9 both directions for IMS-PL, IMS-PLC and IMS-A, axial as given;
# - intermediate shaft (sun 1 to carrier 2, d 533 x 500 mm) and high-speed intermediate shaft (sun 2
#   to wheel 3, d 333 x 666 mm): six-DOF couplings, torsion G J / L and axial E A / L of the shafts; the
#   suns are splined to them (floating suns, the design intent: equal load sharing), so radial and
#   tilt stiffness are those of a spline, 1e7 N/m and 1e7 N m/rad (assumed);
# - high-speed shaft d 333 x 1000 mm: beam shaft carrying the pinion (24 teeth, at 0.3 m), HS-A, B, C,
#   the brake disc (at 0.85 m) and the flexible coupling (at its end) to the generator;
# - stage-3 wheel (95 teeth) rigid on IMS-A, B, C (positions assumed: -0.35, +0.30, +0.40 m);
# - mesh stiffness: the SIMPACK values of the reference file (not ISO 6336); the file's mesh damping
#   5e8 N s/m is not used (implausible; load cases set mesh damping);
# - bearing stiffness as the tables (full 6x6 diagonal: K_y, K_z radial, K_x axial, K_beta, K_gamma
#   tilt) with the SIMPACK bearing damping of the notes;
# - flexible coupling 5e5 N m/rad (no published value: the study varies it 50 / 100 / 1000 %);
# - generator rotor 534.116 kg m^2 (ElastoDyn), torsional only;
# - levels: both beam shafts are flexible; `flexible: false` on a shaft gives its rigid level (one body).
name: nrel_5mw_drivetrain
description: NREL 5 MW reference drive train (three-point suspension, beam main and high-speed shafts)
level: rigid
shafts:
  - name: main_shaft
    position: [0, 0, 0]
    sections: [{length: 2.0, outer_diameter: 0.7}]
    max_frequency_hz: 1500
  - name: hs_shaft
    position: [0.861, 0, 4.35]
    sections: [{length: 1.0, outer_diameter: 0.333}]
    max_frequency_hz: 3000
components:
  - {name: rotor, mounted_on: main_shaft, at: 0.0, mass: 110.0e3, inertia: {polar: 3.8677e7}, role: rotor,
     shape: {cylinder: {outer_radius: 1.5, length: 1.0}}}    # shape: the hub, for the pictures only
  - name: carrier1
    mounted_on: main_shaft
    at: 2.0
    inertia: from_geometry
    density: 7850.0
    shape: {cylinder: {outer_radius: 1.15, inner_radius: 0.35, length: 0.30}}
    role: carrier
  - name: sun1
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 19, normal_module_mm: 45, profile_shift: 0.617, face_width: 0.491, bore_radius: 0.15}}
    position: [0, 0, 2.45]
    role: gear
  - {name: ring1, mass: 20000.0, inertia: {polar: 16900.0, transverse: 18870.0}, position: [0, 0, 2.45], role: housing}
  - name: carrier2
    inertia: from_geometry
    density: 7850.0
    shape: {cylinder: {outer_radius: 0.80, inner_radius: 0.20, length: 0.25}}
    position: [0, 0, 3.2]
    role: carrier
  - name: sun2
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 18, normal_module_mm: 21, profile_shift: 0.389, face_width: 0.55, bore_radius: 0.08}}
    position: [0, 0, 3.6]
    role: gear
  - {name: ring2, mass: 3000.0, inertia: {polar: 3000.0}, position: [0, 0, 3.6], role: ring}
  - name: wheel3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 95, normal_module_mm: 14, helix_angle_deg: 10, profile_shift: 0.669, face_width: 0.36, bore_radius: 0.15}}
    position: [0, 0, 4.65]
    role: gear
  - name: pinion3
    mounted_on: hs_shaft
    at: 0.3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 24, normal_module_mm: 14, helix_angle_deg: -10, profile_shift: 0.48, face_width: 0.36, bore_radius: 0.0}}
    role: gear
  - name: brake_disc
    mounted_on: hs_shaft
    at: 0.85
    inertia: from_geometry
    density: 7850.0
    shape: {cylinder: {outer_radius: 0.35, inner_radius: 0.17, length: 0.04}}
    role: shaft
  - {name: generator, mass: 1900.0, inertia: {polar: 534.116}, position: [0.861, 0, 6.5], level: torsional, role: generator,
     shape: {cylinder: {outer_radius: 0.45, length: 1.2}}}   # shape: the generator rotor, for the pictures only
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
      bearing: {radial: 1.26e10, axial: 1.0e8, tilt: 2.863e8}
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
      bearing: {radial: 2.4e9, axial: 1.0e8, tilt: 3.7515e7}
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
  # [x, y radial; z axial; tilt_x, tilt_y; spin] = [K_y, K_z, K_x, K_beta, K_gamma, 0] of the tables
  - {name: INP-A, component: main_shaft, at: 0.666,
     matrix: [[1.5e10,0,0,0,0,0],[0,1.5e10,0,0,0,0],[0,0,0,0,0,0],[0,0,0,5.0e6,0,0],[0,0,0,0,5.0e6,0],[0,0,0,0,0,0]],
     damping_matrix: [[4.2e4,0,0,0,0,0],[0,3.06e4,0,0,0,0],[0,0,453,0,0,0],[0,0,0,34.3,0,0],[0,0,0,0,47.8,0],[0,0,0,0,0,0]]}
  - {name: INP-B, component: main_shaft, at: 1.667, to: ring1,
     matrix: [[1.54e10,0,0,0,0,0],[0,1.54e10,0,0,0,0],[0,0,4.06e8,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]],
     damping_matrix: [[4.2e4,0,0,0,0,0],[0,3.06e4,0,0,0,0],[0,0,453,0,0,0],[0,0,0,34.3,0,0],[0,0,0,0,47.8,0],[0,0,0,0,0,0]]}
  - {name: PLC-A, component: carrier1, to: ring1, offset: -0.35,
     matrix: [[1.7e9,0,0,0,0,0],[0,1.1e9,0,0,0,0],[0,0,6.6e4,0,0,0],[0,0,0,5.6e5,0,0],[0,0,0,0,1.3e5,0],[0,0,0,0,0,0]]}
  - {name: PLC-B, component: carrier1, to: ring1, offset: 0.35,
     matrix: [[1.7e9,0,0,0,0,0],[0,1.1e9,0,0,0,0],[0,0,6.6e7,0,0,0],[0,0,0,5.6e5,0,0],[0,0,0,0,1.3e5,0],[0,0,0,0,0,0]]}
  - {name: IMS-PLC-A, component: carrier2, to: ring1, offset: -0.3, radial: 1.2e9, axial: 9.1e4, tilt: 7.5e4}
  - {name: IMS-PLC-B, component: carrier2, to: ring1, offset: 0.3, radial: 1.2e9, axial: 9.1e7, tilt: 7.5e4}
  - {name: IMS-A, component: wheel3, to: ring1, offset: -0.35, radial: 1.2e9, tilt: 7.5e4}
  - {name: IMS-B, component: wheel3, to: ring1, offset: 0.30,
     matrix: [[5.0e8,0,0,0,0,0],[0,5.0e8,0,0,0,0],[0,0,7.4e7,0,0,0],[0,0,0,1.6e6,0,0],[0,0,0,0,1.8e6,0],[0,0,0,0,0,0]]}
  - {name: IMS-C, component: wheel3, to: ring1, offset: 0.40,
     matrix: [[7.4e8,0,0,0,0,0],[0,3.3e8,0,0,0,0],[0,0,7.8e7,0,0,0],[0,0,0,1.1e6,0,0],[0,0,0,0,2.5e6,0],[0,0,0,0,0,0]]}
  - {name: HS-A, component: hs_shaft, at: 0.05, to: ring1,
     matrix: [[8.2e8,0,0,0,0,0],[0,8.2e8,0,0,0,0],[0,0,1.3e8,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]]}
  - {name: HS-B, component: hs_shaft, at: 0.55, to: ring1,
     matrix: [[8.0e8,0,0,0,0,0],[0,1.3e8,0,0,0,0],[0,0,6.7e7,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]]}
  - {name: HS-C, component: hs_shaft, at: 0.65, to: ring1,
     matrix: [[1.0e9,0,0,0,0,0],[0,7.3e7,0,0,0,0],[0,0,8.0e7,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]]}
  - {name: ring2_bolts, component: ring2, to: ring1, radial: 1.0e11, axial: 1.0e11, tilt: 1.0e11, torsional: 1.0e11}
  # torque arms: two bushings at +/-1.2 m: y 2 x 6e8, x and z 2 x 2e8, spin 2 x 6e8 x 1.2^2
  - {name: torque_arms, component: ring1, matrix: [[4.0e8,0,0,0,0,0],[0,1.2e9,0,0,0,0],[0,0,4.0e8,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,1.728e9]]}
couplings:
  - {name: intermediate_shaft, between: [sun1, carrier2], kind: six_dof, torsional: 1.27e9, radial: 1.0e7, axial: 4.6e10, tilt: 1.0e7}
  - {name: hs_intermediate_shaft, between: [sun2, wheel3], kind: six_dof, torsional: 1.45e8, radial: 1.0e7, axial: 2.7e10, tilt: 1.0e7}
  - {name: flexible_coupling, between: [hs_shaft, generator], kind: torsional, torsional: 5.0e5, at: [1.0, null]}
drive: {input: rotor, output: generator}
