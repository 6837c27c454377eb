# A representative helical parallel stage for the seed's table 6.1 / 6.2 study (own geometry, steel):
# pinion 23 teeth, wheel 97, normal module 8 mm, 20 deg, face width 120 mm, helix angle set by the
# study (benchmarks.stage_stiffness). Both gears sit on stepped beam shafts (mjdrive.beam: rigid
# elements with Timoshenko joints) between two bearings each; the wheel shaft's output end is held in
# the study. Bearings: radial 1e9 N/m, the locating bearings axial 5e8 N/m, tilt 1e6 N m/rad.
name: helical_stage_flexible_shafts
description: helical stage, gears on beam shafts (table 6.1 study)
level: rigid
shafts:
  - name: pinion_shaft
    position: [0, 0, -0.3]
    sections:
      - {length: 0.2, outer_diameter: 0.11}
      - {length: 0.2, outer_diameter: 0.13}
      - {length: 0.2, outer_diameter: 0.11}
    segments: 12
  - name: wheel_shaft
    position: [0.499738, 0, -0.3]
    sections:
      - {length: 0.2, outer_diameter: 0.2}
      - {length: 0.2, outer_diameter: 0.24}
      - {length: 0.2, outer_diameter: 0.2}
    segments: 12
components:
  - name: pinion
    mounted_on: pinion_shaft
    at: 0.3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 23, normal_module_mm: 8, helix_angle_deg: -15, face_width: 0.12, bore_radius: 0.065}}
    role: gear
  - name: wheel
    mounted_on: wheel_shaft
    at: 0.3
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 97, normal_module_mm: 8, helix_angle_deg: 15, face_width: 0.12, bore_radius: 0.12}}
    role: gear
  - {name: output_hub, mounted_on: wheel_shaft, at: 0.6, mass: 5.0, inertia: {polar: 0.05}, role: shaft}
parallel_stages:
  - name: hs
    pinion: pinion
    wheel: wheel
    pressure_angle_deg: 20.0
    base_helix_angle_deg: 15.0
    pinion_gear: {base_radius: 0.0900}
    wheel_gear: {base_radius: 0.3796}
    mesh: {stiffness: 1.0e9}
bearings:
  - {name: pinion_A, component: pinion_shaft, at: 0.05, radial: 1.0e9, axial: 5.0e8, tilt: 1.0e6}
  - {name: pinion_B, component: pinion_shaft, at: 0.55, radial: 1.0e9, tilt: 1.0e6}
  - {name: wheel_A, component: wheel_shaft, at: 0.05, radial: 1.0e9, axial: 5.0e8, tilt: 1.0e6}
  - {name: wheel_B, component: wheel_shaft, at: 0.55, radial: 1.0e9, tilt: 1.0e6}
drive: {input: pinion, output: output_hub}
