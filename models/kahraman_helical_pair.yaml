# Kahraman's helical gear pair as used in the seed (Peeters 2006, section 5.2, figure 5.1),
# spur variant (base helix angle 0). Each shaft with its gear is one rigid body in two bearings,
# lumped into one equivalent radial, axial and tilt stiffness. Both shafts free in rotation.
name: kahraman_helical_pair
description: Kahraman (1993) parallel gear pair, beta'_b = 0, free-free (seed fig. 5.1)
level: rigid
components:
  - name: pinion
    mass: 2.0
    inertia: {polar: 2.9e-3, transverse: 1.45e-3}
    position: [0.0, 0.0, 0.0]
  - name: wheel
    mass: 2.0
    inertia: {polar: 2.9e-3, transverse: 1.45e-3}
    position: [0.10641777724759121, 0.0, 0.0]   # r'_b1 + r'_b2 over cos(alpha'_t)
parallel_stages:
  - name: mesh
    pinion: pinion
    wheel: wheel
    pinion_gear: {base_radius: 0.050}
    wheel_gear: {base_radius: 0.050}
    pressure_angle_deg: 20.0
    base_helix_angle_deg: 0.0
    mesh: {stiffness: 2.0e8}
bearings:
  - {name: pinion_bearings, component: pinion, radial: 3.5e8, axial: 1.0e8, tilt: 277.5e3}
  - {name: wheel_bearings, component: wheel, radial: 3.5e8, axial: 1.0e8, tilt: 277.5e3}
drive: {input: pinion, output: wheel}
