# fixed in mjdrive/analysis/linear.py tie_basis (a basis per group of tied DOFs): a huge inertia beside
# small tied parts made T^T M T indefinite by cancellation; was:
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/_lib/_util.py", line 1181, in wrapper
#     return f(*arrays, *other_args, **kwargs)
#            ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/linalg/_decomp.py", line 594, in eigh
#     raise LinAlgError(f'The leading minor of order {info-n} of B is not '
# numpy.linalg.LinAlgError: The leading minor of order 47 of B is not positive definite. The factorization of B could not be completed and no eigenvalues or eigenvectors were computed.
name: seed_two_stage_gearbox
description: Lin & Parker N=4 stage torsionally coupled to the beta'_b = 20 deg Kahraman
  pair (seed fig. 5.13)
level: rigid
components:
- name: sun
  mass: 1.0e+30
  inertia:
    polar_mass_equivalent_kg: 0.39
    radius: 0.0387
  role: gear
- name: ring
  mass: 2.35
  inertia:
    polar_mass_equivalent_kg: 3.0
    radius: 0.1375
  role: ring
- name: carrier
  mass: 5.43
  inertia:
    polar_mass_equivalent_kg: 6.29
    radius: 0.0884
  role: carrier
- name: pinion
  mass: 2.0
  inertia:
    polar: 0.0029
    transverse: 0.00145
  position:
  - 0.0
  - 0.0
  - 0.25
  role: shaft
- name: wheel
  mass: 2.0
  inertia:
    polar: 0.0029
    transverse: 0.00145
  position:
  - 0.10641777724759122
  - 0.0
  - 0.25
  role: shaft
planetary_stages:
- name: s1
  sun: sun
  ring: ring
  carrier: carrier
  sun_gear:
    base_radius: 0.0387
  ring_gear:
    base_radius: 0.1375
  planets:
    count: 4
    mass: 0.66
    inertia:
      polar_mass_equivalent_kg: 0.61
      radius: 0.05015
    gear:
      base_radius: 0.05015
    bearing:
      radial: 100000000.0
      axial: 100000000.0
      tilt: 1000000.0
  planet_centre_radius: 0.0884
  sun_planet_pressure_angle_deg: 24.6
  ring_planet_pressure_angle_deg: 24.6
  sun_planet:
    stiffness: 500000000.0
  ring_planet:
    stiffness: 500000000.0
  held:
    member: ring
    torsional_stiffness: 18906250.0
parallel_stages:
- name: hs_mesh
  pinion: pinion
  wheel: wheel
  pinion_gear:
    base_radius: 0.05
  wheel_gear:
    base_radius: 0.05
  pressure_angle_deg: 20.0
  base_helix_angle_deg: 20.0
  mesh:
    stiffness: 200000000.0
bearings:
- name: sun_bearing
  component: sun
  radial: 100000000.0
  axial: 100000000.0
  tilt: 1000000.0
- name: ring_bearing
  component: ring
  radial: 100000000.0
  axial: 100000000.0
  tilt: 1000000.0
- name: carrier_bearing
  component: carrier
  radial: 100000000.0
  axial: 100000000.0
  tilt: 1000000.0
- name: pinion_bearings
  component: pinion
  radial: 350000000.0
  axial: 100000000.0
  tilt: 277500.0
- name: wheel_bearings
  component: wheel
  radial: 350000000.0
  axial: 100000000.0
  tilt: 277500.0
couplings:
- name: sun_pinion_link
  between:
  - sun
  - pinion
  kind: rigid
  ratio: 1.0
drive:
  input: carrier
  output: wheel
