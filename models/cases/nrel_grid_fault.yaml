# A grid fault on the NREL 5 MW drive train at rated: the rotor held at 12.1 rpm by a flywheel, the generator
# at its rated torque 43 093.55 N m (Jonkman et al. 2009) plus, at t = 0.1 s, a one-period 8 Hz grid fault
# of -150 kN m peak (about 3.5x rated, decaying over 0.2 s): the generator torque reverses to -107 kN m, so
# the high-speed mesh of models/nrel_5mw_drivetrain_excited.yaml (200 um backlash) unloads, separates and
# strikes its back flank (a 20 Hz fault of this size is taken by the generator's own inertia: no reversal).
# The fault's size is a demonstration figure (short-circuit torques of 3-7x rated are quoted for DFIGs).
# Used by benchmarks/excitation_cost.py (excited vs constant-stiffness model, same case and bandwidth).
name: nrel_grid_fault
description: NREL 5 MW at rated (rotor 12.1 rpm held), 8 Hz one-period grid fault of -150 kN m at 0.1 s
duration: 0.4
output_rate_hz: 2000
bandwidth_hz: 200
initial: {component: "@input", speed_rpm: 12.1}
rotor: {component: "@input", speed_rpm: 12.1}
generator:
  model: torque
  component: "@output"
  torque_signal:
    sum:
      - {constant: 43093.55}
      - {grid_fault: {start: 0.1, frequency_hz: 8.0, periods: 1, peak: -150000.0, decay_s: 0.2}}
damping: {modal_ratio: 0.02, at_hz: 1500}
