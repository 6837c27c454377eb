# fixed in mjdrive/analysis/linear.py tie_basis (a basis per group of tied DOFs): a polar inertia ~1e24
# beside 1 kg parts made T^T M T indefinite by cancellation in one null space of all ties; was:
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/_lib/_util.py", line 1181, in wrapper
#     return f(*arrays, *other_args, **kwargs)
#            ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/linalg/_decomp.py", line 594, in eigh
#     raise LinAlgError(f'The leading minor of order {info-n} of B is not '
# numpy.linalg.LinAlgError: The leading minor of order 2 of B is not positive definite. The factorization of B could not be completed and no eigenvalues or eigenvectors were computed.
name: seed_appendix_a_two_mass
description: two-mass drive train of the seed's appendix A (rotor, 5 GN m/rad, ratio
  100, generator)
level: torsional
components:
- name: rotor
  mass: 110000.0
  inertia:
    polar: 4.38e+24
  role: rotor
- name: low_speed_shaft
  mass: 1.0
  inertia:
    polar: 0.01
  role: shaft
  position:
  - 0
  - 0
  - 2.0
- name: generator
  mass: 1900.0
  inertia:
    polar: 147.0
  role: generator
  position:
  - 0
  - 0
  - 4.0
couplings:
- name: drive_train
  between:
  - rotor
  - low_speed_shaft
  kind: torsional
  torsional: 5000000000.0
- name: gearbox
  between:
  - low_speed_shaft
  - generator
  kind: rigid
  ratio: 100.0
drive:
  input: rotor
  output: generator
