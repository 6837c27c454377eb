# fixed in description/case.py (_file_errors): a missing OpenFAST file was reported without its field
# (generator.torque_signal.openfast.file); was:
#   File "/work/wt-safety2/benchmarks/fuzz.py", line 220, in body
#     out = check(copy.deepcopy(data))
#           ^^^^^^^^^^^^^^^^^^^^^^^^^^
#   File "/work/wt-safety2/benchmarks/fuzz.py", line 176, in check_case
#     assert any(str(exc).startswith(f) for f in fields), f"signal error without its field: {exc}"
# AssertionError: signal error without its field: /work/wt-safety2/models/cases/abc: no such file
name: openfast_dlc11_14ms
description: NREL 5 MW, OC3 spar, DLC 1.1 at 14 m/s (OpenFAST 3.5.5); aerodynamic
  torque, generator torque and hub loads
duration: 10.0
output_rate_hz: 200
bandwidth_hz: 200
initial:
  component: '@input'
  speed_rpm: 12.126
rotor:
  component: '@input'
  torque:
    openfast:
      file: ../inputs/DLC1.1_0_NREL5MW_OC3_spar_0.outb
      channel: RtFldMxh
generator:
  model: torque
  component: '@output'
  torque_signal:
    openfast:
      file: abc
      channel: GenTq
      scale: 1.0
hub_loads:
  file: ../inputs/DLC1.1_0_NREL5MW_OC3_spar_0.outb
  component: '@input'
  axes:
  - ys
  - zs
  - xs
  moments_at: tip
  rotor_inertia: polar_only
damping:
  mesh_seed_ratio: true
  modal_ratio: 0.02
  at_hz: 1500
