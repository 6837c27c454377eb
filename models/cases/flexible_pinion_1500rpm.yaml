# A flexible pinion spinning at 1500 rpm under a steady 500 N m: starts from the static deflection
# spinning rigidly; the elastic coordinates must stay there (benchmarks.flex_spin).
name: flexible_pinion_1500rpm
description: motor held at 1500 rpm, steady 500 N m x 95/24 on the wheel
duration: 10.0
output_rate_hz: 1000
bandwidth_hz: 1500
initial: {component: "@input", speed_rpm: 1500.0}
generator:
  model: torque
  component: "@output"
  torque_signal: {constant: -1979.1666666666667}
rotor: {component: "@input", speed_rpm: 1500.0}
