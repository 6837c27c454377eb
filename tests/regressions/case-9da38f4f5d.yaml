# fixed in benchmarks/fuzz.py check_case: a window error raised when the signal is evaluated (named, as
# check_signals reports it before a run) was taken for a broken property; was:
#   File "/work/wt-safety2/benchmarks/fuzz.py", line 175, in check_case
#     continue
#              
#   File "/work/wt-safety2/mjdrive/description/aeroelastic.py", line 102, in __call__
#     raise TimeWindowError(
# mjdrive.io.openfast.TimeWindowError: generator.torque_signal.openfast.window: the run asks for file times 0 to 11 s (run time + 0 s), the window holds -1.35e-08 to 10 s: shorten the case's duration, widen the window or set shift_to_zero
name: openfast_dlc11_14ms
description: NREL 5 MW, OC3 spar, DLC 1.1 at 14 m/s (OpenFAST 3.5.5); aerodynamic
  torque, generator torque and hub loads
duration: 11.0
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
      file: ../inputs/DLC1.1_0_NREL5MW_OC3_spar_0.outb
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
