# Large rotation (GUIDE section 3): the carrier of a planetary stage driven at 60 rpm for ten
# revolutions against a steady sun torque. The rotor is the model's drive input (the carrier of
# the Lin & Parker files and of seed_two_stage_gearbox), held at 60 rpm by a flywheel; the output
# carries the steady torque that balances it; the run starts in the steady state, so every mesh
# force should stay at its static value. Usable with any model whose drive input is a carrier.
name: carrier_spin_60rpm
description: carrier at 60 rpm for 10 revolutions against a steady output torque
duration: 10.0
output_rate_hz: 200
initial: {component: "@input", speed_rpm: 60}
rotor: {component: "@input", speed_rpm: 60}
generator: {model: torque, component: "@output", torque_signal: {constant: -24.07}}
