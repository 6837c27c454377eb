# The seed's normal start-up (Peeters 2006, section 6.5.2.3, fig. 6.17a): the generator torque
# rises at 1 kN m/s for 1 s.
name: seed_startup
description: generator torque ramp 1 kN m/s over 1 s (seed fig. 6.17a)
duration: 1.0
output_rate_hz: 2000
bandwidth_hz: 1500
generator:
  model: torque
  component: "@output"
  torque_signal: {ramp: {slope: -1000.0, start: 0.0, end: 1.0}}
# The rotor is far heavier than the drive train (seed: 4.38e6 kg m^2): a flywheel holds its speed, so
# the generator torque loads the drive train instead of spinning a light test gearbox away.
rotor: {component: "@input", speed_rpm: 0.0}
damping: {mesh_seed_ratio: true, modal_ratio: 0.02, at_hz: 1500}
