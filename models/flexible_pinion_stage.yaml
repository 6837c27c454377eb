# A helical pinion on a flexible (Craig-Bampton reduced) shaft driving a rigid wheel: the check of
# the flexible-components issue that a reduced body spinning at 1500 rpm under steady torque settles
# at its static deflection (benchmarks.flex_spin). Own geometry, steel: pinion shaft a tube bore 40,
# outside 100 mm, 600 mm long (built-in FE, quadratic tetrahedra), interfaces: bearing seats A and B
# at the ends, the gear seat G at mid-length (mesh plane); 24/95 teeth, module 5 mm, 10 deg helix.
name: flexible_pinion_stage
description: flexible pinion shaft (Craig-Bampton) meshing with a rigid wheel
level: rigid
flexible_bodies:
  - name: pinion_shaft
    fe:
      tube: {inner_radius: 0.02, outer_radius: 0.05, length: 0.6, divisions: [1, 12, 16]}
    interfaces:
      - {name: A, position: [0, 0, 0.0], region_z: [0.0, 0.0]}
      - {name: G, position: [0, 0, 0.3], region_z: [0.2625, 0.3375], region_r: [0.05, 0.05]}
      - {name: B, position: [0, 0, 0.6], region_z: [0.6, 0.6]}
    modes: {cutoff_hz: 6000}
    damping_ratio: 0.02
    position: [0, 0, -0.3]
    role: shaft
components:
  - {name: motor, mass: 50.0, inertia: {polar: 2.0}, position: [0, 0, -0.8], level: torsional, role: rotor}
  - name: wheel
    inertia: from_geometry
    density: 7850.0
    shape: {gear: {teeth: 95, normal_module_mm: 5, helix_angle_deg: 10, face_width: 0.08, bore_radius: 0.05}}
    position: [0.3020894, 0, 0.0]
    role: generator
parallel_stages:
  - name: mesh
    pinion: pinion_shaft
    wheel: wheel
    geometry: {normal_module_mm: 5, normal_pressure_angle_deg: 20, helix_angle_deg: 10}
    pinion_gear: {teeth: 24, face_width: 0.08, offset: 0.3}
    wheel_gear: {teeth: 95, face_width: 0.08}
    mesh: {stiffness: 5.0e8}
bearings:
  - {name: brg_A, component: pinion_shaft, offset: 0.0, radial: 1.0e9, axial: 2.0e8, tilt: 1.0e5}
  - {name: brg_B, component: pinion_shaft, offset: 0.6, radial: 1.0e9, tilt: 1.0e5}
  - {name: wheel_bearings, component: wheel, radial: 2.0e9, axial: 5.0e8, tilt: 5.0e7}
couplings:
  - {name: drive_coupling, between: [motor, pinion_shaft], kind: torsional, torsional: 2.0e5, at: [null, 0.0]}
drive: {input: motor, output: wheel}
