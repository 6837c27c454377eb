# fixed by MAX_TEETH (description/schema.py; parts' gear shapes and stage gears, checks.py): 95 000 000
# teeth made the solid's involute mesh take 20+ GB (MemoryError under a 5 GB limit); was:
#   File "/work/wt-safety2/mjdrive/mechanics/solids.py", line 193, in part_mesh
#     sec = involute_section(teeth=p.teeth, module=p.module, pressure_angle=p.pressure_angle,
#           ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^
#   File "/work/wt-safety2/mjdrive/mechanics/solids.py", line 59, in involute_section
#     pts += [tuple(p) for p in rot]
# MemoryError
name: mw_three_stage_drivetrain
description: representative 5 MW three-stage drive train (NREL 5 MW gear data, simplified
  supports)
level: rigid
components:
- name: rotor
  mass: 110000.0
  inertia:
    polar: 38677000.0
  position:
  - 0
  - 0
  - -4.0
  level: torsional
  role: rotor
- name: carrier1
  inertia: from_geometry
  density: 7850.0
  shape:
    cylinder:
      outer_radius: 1.15
      inner_radius: 0.35
      length: 0.3
  position:
  - 0
  - 0
  - -0.45
  role: carrier
- name: sun1
  inertia: from_geometry
  density: 7850.0
  shape:
    gear:
      teeth: 19
      normal_module_mm: 45
      profile_shift: 0.617
      face_width: 0.491
      bore_radius: 0.15
  role: gear
- name: ring1
  mass: 5000.0
  inertia:
    polar: 9000.0
  boundary:
    x: fixed
    y: fixed
    z: fixed
    tilt_x: fixed
    tilt_y: fixed
    spin: fixed
  role: ring
- name: carrier2
  inertia: from_geometry
  density: 7850.0
  shape:
    cylinder:
      outer_radius: 0.8
      inner_radius: 0.2
      length: 0.25
  position:
  - 0
  - 0
  - 0.75
  role: carrier
- name: sun2
  inertia: from_geometry
  density: 7850.0
  shape:
    gear:
      teeth: 18
      normal_module_mm: 21
      profile_shift: 0.389
      face_width: 0.55
      bore_radius: 0.08
  position:
  - 0
  - 0
  - 1.15
  role: gear
- name: ring2
  mass: 3000.0
  inertia:
    polar: 3000.0
  position:
  - 0
  - 0
  - 1.15
  boundary:
    x: fixed
    y: fixed
    z: fixed
    tilt_x: fixed
    tilt_y: fixed
    spin: fixed
  role: ring
- name: wheel3
  inertia: from_geometry
  density: 7850.0
  shape:
    gear:
      teeth: 95
      normal_module_mm: 14
      helix_angle_deg: 10
      profile_shift: 0.669
      face_width: 0.36
      bore_radius: 0.15
  position:
  - 0
  - 0
  - 2.2
  role: gear
- name: pinion3
  inertia: from_geometry
  density: 7850.0
  shape:
    gear:
      teeth: 24000000
      normal_module_mm: 14
      helix_angle_deg: -10
      profile_shift: 0.48
      face_width: 0.36
      bore_radius: 0.05
  position:
  - 0.861
  - 0
  - 2.2
  role: shaft
- name: generator
  mass: 1900.0
  inertia:
    polar: 534.116
  position:
  - 0.4305
  - 0
  - 4.0
  level: torsional
  role: generator
planetary_stages:
- name: ls
  sun: sun1
  ring: ring1
  carrier: carrier1
  geometry:
    normal_module_mm: 45
    normal_pressure_angle_deg: 20
    helix_angle_deg: 0
  sun_gear:
    teeth: 19
    profile_shift: 0.617
    face_width: 0.491
  ring_gear:
    teeth: 56
    profile_shift: -0.501
    face_width: 0.491
  planets:
    count: 3
    inertia: from_geometry
    density: 7850.0
    shape:
      gear:
        teeth: 17
        normal_module_mm: 45
        profile_shift: 0.802
        face_width: 0.491
        bore_radius: 0.2
    gear:
      teeth: 17
      profile_shift: 0.802
      face_width: 0.491
    bearing:
      radial: 12600000000.0
      axial: 100000000.0
      tilt: 1000000000.0
    offset: 0.45
  sun_planet:
    stiffness: 8880700000.0
  ring_planet:
    stiffness: 10060000000.0
- name: ims
  sun: sun2
  ring: ring2
  carrier: carrier2
  geometry:
    normal_module_mm: 21
    normal_pressure_angle_deg: 20
    helix_angle_deg: 0
  sun_gear:
    teeth: 18
    profile_shift: 0.389
    face_width: 0.55
  ring_gear:
    teeth: 93
    profile_shift: 0.117
    face_width: 0.55
  planets:
    count: 3
    inertia: from_geometry
    density: 7850.0
    shape:
      gear:
        teeth: 36
        normal_module_mm: 21
        profile_shift: 0.504
        face_width: 0.55
        bore_radius: 0.19
    gear:
      teeth: 36
      profile_shift: 0.504
      face_width: 0.55
    bearing:
      radial: 2400000000.0
      axial: 100000000.0
      tilt: 150000000.0
    offset: 0.4
  sun_planet:
    stiffness: 5625500000.0
  ring_planet:
    stiffness: 28800000000.0
parallel_stages:
- name: hs
  pinion: wheel3
  wheel: pinion3
  geometry:
    normal_module_mm: 14
    normal_pressure_angle_deg: 20
    helix_angle_deg: 10
    centre_distance: 0.861
  pinion_gear:
    teeth: 95
    profile_shift: 0.669
    face_width: 0.36
  wheel_gear:
    teeth: 24
    profile_shift: 0.48
    face_width: 0.36
  mesh:
    stiffness: 8060000000.0
bearings:
- name: carrier1_bearings
  component: carrier1
  radial: 2800000000.0
  axial: 66000000.0
  tilt: 1000000000.0
- name: sun1_support
  component: sun1
  radial: 1000000000.0
  axial: 100000000.0
  tilt: 100000000.0
- name: carrier2_bearings
  component: carrier2
  radial: 2400000000.0
  axial: 91000000.0
  tilt: 150000000.0
- name: sun2_support
  component: sun2
  radial: 1000000000.0
  axial: 100000000.0
  tilt: 100000000.0
- name: wheel3_bearings
  component: wheel3
  radial: 1600000000.0
  axial: 150000000.0
  tilt: 500000000.0
- name: pinion3_bearings
  component: pinion3
  radial: 1900000000.0
  axial: 280000000.0
  tilt: 500000000.0
couplings:
- name: main_shaft
  between:
  - rotor
  - carrier1
  kind: torsional
  torsional: 943000000.0
- name: intermediate_shaft
  between:
  - sun1
  - carrier2
  kind: torsional
  torsional: 1270000000.0
- name: hs_intermediate_shaft
  between:
  - sun2
  - wheel3
  kind: torsional
  torsional: 145000000.0
- name: flexible_coupling
  between:
  - pinion3
  - generator
  kind: torsional
  torsional: 500000.0
drive:
  input: rotor
  output: generator
