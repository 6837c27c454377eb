# models/nrel_5mw_drivetrain.yaml with the blades' collective edgewise mode (as models/nrel_5mw_elastodyn_edgewise.yaml,
# where the derivation is): the rotor's 3.8677e7 kg m^2 splits into the hub on the main shaft (`rotor`, 5.11370e6 kg m^2:
# the hub and the blades' non-participating inertia) and the blades' modal inertia (`blades`, 3.35633e7, torsional) on
# the edgewise spring 1.59106e9 N m/rad with the blades' 0.477 % structural damping (2.2067e6 N m s/rad), all from
# ElastoDyn's blade input (models/inputs/NRELOffshrBsline5MW_Blade.dat: distributed mass and edgewise stiffness, the
# 1st edge mode shape; participation 3 S^2 / M = 0.8704 of the blades' inertia, 1.0958 Hz with the root held; Jonkman
# et al. 2009). The drive input is the blades (the aerodynamic torque acts on them); hub loads act on `rotor`.
# (The torque on the blades' disc alone is an assumption; spread over the span it changes the ElastoDyn-equivalent
# model's ring damping by 0.05 points: models/nrel_5mw_elastodyn_edgewise.yaml.)
# `mjdrive modes`: the drive-train mode 1.40 Hz, zeta 4.1 % (DTTorDmp; rigid blades 1.60 Hz, 6.3 %). Everything else, and every note below, as
# models/nrel_5mw_drivetrain.yaml.
#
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
# - flank: -1 on both planetary stages: the rotor drives the carrier (+z), the planets drive the suns,
#   so the driving torque compresses the other flank than flank 1's (sun driving); hs keeps flank 1 (the
#   wheel drives the pinion). Every mesh force is then positive under driving torque (tests/test_nrel_flank.py);
# - flexible coupling 5e5 N m/rad (no published value: the study varies it 50 / 100 / 1000 %);
# - generator rotor 534.116 kg m^2 (ElastoDyn), torsional only;
# - drive-train damping: one torsional damper DTTorDmp from the rotor to the generator on the low-speed side,
#   6.215e6 N m s/rad, the reference turbine's "equivalent drive-shaft torsional-damping constant" (Jonkman et
#   al. 2009, NREL/TP-500-38060, Table 5-1; ElastoDyn's DTTorDmp): what the aeroelastic codes carry for the
#   drive train's losses (gear and bearing friction, oil churning, shaft hysteresis) that this model's elements
#   do not have (the meshes carry no damping of their own; a case adds the seed's). Its ratio -96.3541667 is the
#   rigid rotation's (75/19 x 111/18 x 95/24, the generator turning against the rotor); modes: mode 2 (1.49 Hz)
#   gets zeta ~5 % from it (`mjdrive modes`);
# - levels: both beam shafts are flexible; `flexible: false` on a shaft gives its rigid level (one body).
# - bearing life data (`life`, used only by `mjdrive loads`; no effect on stiffness or modes): the reference
#   gives type and d x D x B, no designation or load rating. ASSUMED, every cell: C is the ISO 281:2007
#   formula for radial roller bearings, C_r = b_m f_c (i L_we cos a)^(7/9) Z^(3/4) D_we^(29/27), on a roller
#   geometry estimated from the envelope by one rule (`python -m benchmarks.nrel_bearing_ratings` prints
#   it): D_pw = (D + d)/2, D_we = (D - d)/4, i L_we = 0.7 B, Z = floor(0.8 pi D_pw / D_we) (caged), contact
#   angle a = 0 (CRB, CARB), 10 deg (SRB, two rows), 15 deg (TRB), b_m 1.15 (SRB) else 1.1; uncertain by
#   about +/-25 % (the rule gives 238 kN for the NU 220 envelope, catalogues 183-285 kN), i.e. L10 x 0.47-2.1.
#   Load factors ISO 281 Table 8: SRB e = 1.5 tan a = 0.2645, X = 0.67, Y = 3.80, Y_below_e = 2.55; TRB
#   e = 0.402, X = 0.4, Y = 1.49 (the induced axial load of a TRB pair is not modelled: each takes the
#   axial load its own stiffness carries); CRB and CARB radial only (P = Fr). Per bearing
#   (d x D x B mm: D_we mm, i L_we mm, Z, a deg -> C kN):
#     INP-A CARB 1250x1750x375: 125, 262.5, 30, 0 -> 15689 | INP-B SRB 750x1220x365: 117.5, 255.5, 21, 10 -> 11971
#     PL-A/PL-B CRB 400x600x272: 50, 190.4, 25, 0 -> 4104 each; the planet bearing lumps the pair: count 2,
#       each takes half the load (the tilt moment's share between them is not used)
#     PLC-A SRB 710x1030x315: 80, 220.5, 27, 10 -> 8212 | PLC-B CRB 1000x1220x128: 55, 89.6, 50, 0 -> 3736
#     IMS-PL-A/B CRB 380x520x140: 35, 98, 32, 0 -> 1926 each (count 2, as stage 1)
#     IMS-PLC-A CARB 710x1030x236: 80, 165.2, 27, 0 -> 6366 | IMS-PLC-B CRB 600x870x155: 67.5, 108.5, 27, 0 -> 3824
#     IMS-A CRB 200x360x98: 40, 68.6, 17, 0 -> 1141 | IMS-B, IMS-C TRB 200x460x100: 65, 70, 12, 15 -> 1479
#     HS-A CRB 400x500x100: 25, 70, 45, 0 -> 1250 | HS-B, HS-C TRB 410x550x86: 35, 60.2, 34, 15 -> 1319
#   ring2_bolts and torque_arms are not rolling bearings (no life data).
name: nrel_5mw_drivetrain_edgewise
description: NREL 5 MW reference drive train with the blades' collective edgewise mode (three-point suspension, beam main and high-speed shafts)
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
  - {name: blades, mass: 53.22e3, inertia: {polar: 3.35633e7}, position: [0, 0, -0.5], level: torsional, role: rotor}
  - {name: rotor, mounted_on: main_shaft, at: 0.0, mass: 110.0e3, inertia: {polar: 5.11370e6, transverse: 1.93385e7}, role: rotor,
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
    flank: -1             # drive torque from the rotor (+z) loads the other flank of the planetary meshes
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
      bearing:
        {radial: 1.26e10, axial: 1.0e8, tilt: 2.863e8,
         life: {dynamic_load_rating_N: 4.104e6, type: roller, count: 2, designation: "CRB 400x600x272", basis: "ISO 281 estimate, see header"}}
      offset: 0.45
    sun_planet: {stiffness: 8.8807e9}
    ring_planet: {stiffness: 1.006e10}
  - name: ims
    flank: -1             # drive torque from the rotor (+z) loads the other flank of the planetary meshes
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
      bearing:
        {radial: 2.4e9, axial: 1.0e8, tilt: 3.7515e7,
         life: {dynamic_load_rating_N: 1.926e6, type: roller, count: 2, designation: "CRB 380x520x140", basis: "ISO 281 estimate, see header"}}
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
     damping_matrix: [[4.2e4,0,0,0,0,0],[0,3.06e4,0,0,0,0],[0,0,453,0,0,0],[0,0,0,34.3,0,0],[0,0,0,0,47.8,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.569e7, type: roller, designation: "CARB 1250x1750x375", basis: "ISO 281 estimate, see header"}}
  - {name: INP-B, component: main_shaft, at: 1.667, to: ring1,
     matrix: [[1.54e10,0,0,0,0,0],[0,1.54e10,0,0,0,0],[0,0,4.06e8,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]],
     damping_matrix: [[4.2e4,0,0,0,0,0],[0,3.06e4,0,0,0,0],[0,0,453,0,0,0],[0,0,0,34.3,0,0],[0,0,0,0,47.8,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.197e7, type: roller, e: 0.2645, X: 0.67, Y: 3.8, Y_below_e: 2.552, designation: "SRB 750x1220x365", basis: "ISO 281 estimate, see header"}}
  - {name: PLC-A, component: carrier1, to: ring1, offset: -0.35,
     matrix: [[1.7e9,0,0,0,0,0],[0,1.1e9,0,0,0,0],[0,0,6.6e4,0,0,0],[0,0,0,5.6e5,0,0],[0,0,0,0,1.3e5,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 8.212e6, type: roller, e: 0.2645, X: 0.67, Y: 3.8, Y_below_e: 2.552, designation: "SRB 710x1030x315", basis: "ISO 281 estimate, see header"}}
  - {name: PLC-B, component: carrier1, to: ring1, offset: 0.35,
     matrix: [[1.7e9,0,0,0,0,0],[0,1.1e9,0,0,0,0],[0,0,6.6e7,0,0,0],[0,0,0,5.6e5,0,0],[0,0,0,0,1.3e5,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 3.736e6, type: roller, designation: "CRB 1000x1220x128", basis: "ISO 281 estimate, see header"}}
  - {name: IMS-PLC-A, component: carrier2, to: ring1, offset: -0.3, radial: 1.2e9, axial: 9.1e4, tilt: 7.5e4,
     life: {dynamic_load_rating_N: 6.366e6, type: roller, designation: "CARB 710x1030x236", basis: "ISO 281 estimate, see header"}}
  - {name: IMS-PLC-B, component: carrier2, to: ring1, offset: 0.3, radial: 1.2e9, axial: 9.1e7, tilt: 7.5e4,
     life: {dynamic_load_rating_N: 3.824e6, type: roller, designation: "CRB 600x870x155", basis: "ISO 281 estimate, see header"}}
  - {name: IMS-A, component: wheel3, to: ring1, offset: -0.35, radial: 1.2e9, tilt: 7.5e4,
     life: {dynamic_load_rating_N: 1.141e6, type: roller, designation: "CRB 200x360x98", basis: "ISO 281 estimate, see header"}}
  - {name: IMS-B, component: wheel3, to: ring1, offset: 0.30,
     matrix: [[5.0e8,0,0,0,0,0],[0,5.0e8,0,0,0,0],[0,0,7.4e7,0,0,0],[0,0,0,1.6e6,0,0],[0,0,0,0,1.8e6,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.479e6, type: roller, e: 0.4019, X: 0.4, Y: 1.493, designation: "TRB 200x460x100", basis: "ISO 281 estimate, see header"}}
  - {name: IMS-C, component: wheel3, to: ring1, offset: 0.40,
     matrix: [[7.4e8,0,0,0,0,0],[0,3.3e8,0,0,0,0],[0,0,7.8e7,0,0,0],[0,0,0,1.1e6,0,0],[0,0,0,0,2.5e6,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.479e6, type: roller, e: 0.4019, X: 0.4, Y: 1.493, designation: "TRB 200x460x100", basis: "ISO 281 estimate, see header"}}
  - {name: HS-A, component: hs_shaft, at: 0.05, to: ring1,
     matrix: [[8.2e8,0,0,0,0,0],[0,8.2e8,0,0,0,0],[0,0,1.3e8,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.25e6, type: roller, designation: "CRB 400x500x100", basis: "ISO 281 estimate, see header"}}
  - {name: HS-B, component: hs_shaft, at: 0.55, to: ring1,
     matrix: [[8.0e8,0,0,0,0,0],[0,1.3e8,0,0,0,0],[0,0,6.7e7,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.319e6, type: roller, e: 0.4019, X: 0.4, Y: 1.493, designation: "TRB 410x550x86", basis: "ISO 281 estimate, see header"}}
  - {name: HS-C, component: hs_shaft, at: 0.65, to: ring1,
     matrix: [[1.0e9,0,0,0,0,0],[0,7.3e7,0,0,0,0],[0,0,8.0e7,0,0,0],[0,0,0,1.7e5,0,0],[0,0,0,0,1.0e6,0],[0,0,0,0,0,0]],
     life: {dynamic_load_rating_N: 1.319e6, type: roller, e: 0.4019, X: 0.4, Y: 1.493, designation: "TRB 410x550x86", basis: "ISO 281 estimate, see header"}}
  - {name: ring2_bolts, component: ring2, to: ring1, radial: 1.0e11, axial: 1.0e11, tilt: 1.0e11, torsional: 1.0e11}
  # torque arms: two bushings at +/-1.2 m: y 2 x 6e8, x and z 2 x 2e8, spin 2 x 6e8 x 1.2^2
  - {name: torque_arms, component: ring1, matrix: [[4.0e8,0,0,0,0,0],[0,1.2e9,0,0,0,0],[0,0,4.0e8,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,1.728e9]]}
couplings:
  - {name: blade_edgewise, between: [blades, rotor], kind: torsional, torsional: 1.59106e9, torsional_damping: 2.2067e6}
  - {name: intermediate_shaft, between: [sun1, carrier2], kind: six_dof, torsional: 1.27e9, radial: 1.0e7, axial: 4.6e10, tilt: 1.0e7}
  - {name: hs_intermediate_shaft, between: [sun2, wheel3], kind: six_dof, torsional: 1.45e8, radial: 1.0e7, axial: 2.7e10, tilt: 1.0e7}
  - {name: flexible_coupling, between: [hs_shaft, generator], kind: torsional, torsional: 5.0e5, at: [1.0, null]}
dampers:
  - {name: DTTorDmp, between: [rotor, generator], damping_Nms_per_rad: 6.215e6, ratio: -96.3541667}
drive: {input: blades, output: generator}
