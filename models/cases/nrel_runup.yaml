# A run-up of the NREL 5 MW drive train through its operating range, 6.9 -> 12.1 rpm rotor speed
# (Jonkman et al. 2009: cut-in to rated), for the waterfall / order plot (mjdrive waterfall; issue 15):
# the rotor speed prescribed (flywheel), rising linearly over 10 s, and the generator torque rising with it
# from 14.0 kN m to the rated 43.09 kN m (about the optimal-mode torque k w^2 at 6.9 rpm, then linear, so the
# meshes stay loaded on their drive flanks). 10 s is a FAST ramp (a turbine takes about a minute), chosen so
# the run fits a benchmark: the mesh frequencies sweep fast (the high-speed mesh 266 -> 466 Hz, 20 Hz/s),
# so a resonance crossing shows as a short burst, not a steady peak. 1400 Hz band: the high-speed mesh order
# and its second and third harmonics (up to 466 / 933 / 1399 Hz at 12.1 rpm: the third crosses the 1219 Hz
# pinion mode, the strongest resonance of the run-up, docs/excitation.md) inside the band the step is proven
# for; output at 5 kHz: the order's harmonics up to the fifth (2.3 kHz) below Nyquist
# (at 2 kHz the third, 0.8-1.4 kHz, folded back into the plot as a falling line; the samples are not filtered). Run on models/nrel_5mw_drivetrain_excited.yaml
# (TVMS + backlash on every mesh): benchmarks/runup.py.
name: nrel_runup
description: NREL 5 MW run-up 6.9 -> 12.1 rpm in 10 s (rotor speed prescribed), generator torque 14.0 -> 43.09 kN m
duration: 10.0
output_rate_hz: 5000
bandwidth_hz: 1400
initial: {component: "@input"}
rotor:
  component: "@input"
  speed: {ramp: {slope: 0.054454, start: 0.0, end: 10.0, offset: 0.722566}}  # rad/s: 6.9 rpm + 0.52 rpm/s
generator:
  model: torque
  component: "@output"
  torque_signal: {ramp: {slope: 2908.0, start: 0.0, end: 10.0, offset: 14013.0}}
damping: {modal_ratio: 0.02, at_hz: 1500}
