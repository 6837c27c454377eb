# The seed's grid-fault case (section 6.5.2.3, fig. 6.17b): the start-up ramp plus, at t = 0.5 s,
# a damped 20 Hz sinusoid of two periods (100 ms) peaking at 9.1 kN m (a DFIG short circuit).
name: seed_grid_fault
description: start-up ramp with a 9.1 kN m, 20 Hz, two-period grid fault at 0.5 s (seed fig. 6.17b)
duration: 1.0
output_rate_hz: 2000
bandwidth_hz: 1500
generator:
  model: torque
  component: "@output"
  torque_signal:
    sum:
      - {ramp: {slope: -1000.0, start: 0.0, end: 1.0}}
      - {grid_fault: {start: 0.5, frequency_hz: 20.0, periods: 2, peak: -9100.0, decay_s: 0.05}}
# The rotor is far heavier than the drive train (seed: 4.38e6 kg m^2): a flywheel holds its speed, so
# the generator torque loads the drive train instead of spinning a light test gearbox away.
rotor: {component: "@input", speed_rpm: 0.0}
damping: {mesh_seed_ratio: true, modal_ratio: 0.02, at_hz: 1500}
