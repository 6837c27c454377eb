# fixed in mjdrive/analysis/linear.py tie_basis (a basis per group of tied DOFs): a polar inertia ~1e24
# beside 1 kg parts made T^T M T indefinite by cancellation in one null space of all ties; was:
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/_lib/_util.py", line 1181, in wrapper
#     return f(*arrays, *other_args, **kwargs)
#            ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^
#   File "/root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/scipy/linalg/_decomp.py", line 594, in eigh
#     raise LinAlgError(f'The leading minor of order {info-n} of B is not '
# numpy.linalg.LinAlgError: The leading minor of order 2 of B is not positive definite. The factorization of B could not be completed and no eigenvalues or eigenvectors were computed.
name: nrel_5mw_elastodyn_1dof
description: ElastoDyn-equivalent drive train of the NREL 5 MW turbine (one torsional
  DOF + rigid gearbox)
level: torsional
components:
- name: rotor
  mass: 110000.0
  inertia:
    polar: 1.0e+30
  role: rotor
- name: gearbox_input
  mass: 10.0
  inertia:
    polar: 1.0
  position:
  - 0
  - 0
  - 2.0
  role: shaft
- name: generator
  mass: 1900.0
  inertia:
    polar: 534.116
  position:
  - 0
  - 0
  - 5.0
  role: generator
couplings:
- name: DTTorSpr
  between:
  - rotor
  - gearbox_input
  kind: torsional
  torsional: 867637000.0
  torsional_damping: 6215000.0
- name: GBRatio
  between:
  - gearbox_input
  - generator
  kind: rigid
  ratio: 97.0
drive:
  input: rotor
  output: generator
