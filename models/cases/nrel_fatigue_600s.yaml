# A 600 s fatigue-type run of the NREL 5 MW drive train (the length of an IEC design load case), for the
# cost target of the time-stepping core (docs/transient.md): the rotor held at 12.1 rpm by a flywheel, the
# generator at its rated torque 43 093.55 N m with a 10 % torque fluctuation at 0.2 Hz (a slow stand-in for
# turbulence; the OpenFAST cases carry the real one) and a grid fault at 300 s (the seed's 20 Hz short
# circuit, scaled to the high-speed side of this drive train: 2 x rated). Fatigue loads need the band up to
# 100 Hz (the first drive-train modes and the low-speed mesh), so bandwidth_hz: 100, output at 250 Hz.
name: nrel_fatigue_600s
description: NREL 5 MW, 600 s at rated with a 0.2 Hz torque fluctuation and a grid fault at 300 s, 100 Hz band
duration: 600.0
output_rate_hz: 250
bandwidth_hz: 100
initial: {component: "@input", speed_rpm: 12.1}
rotor: {component: "@input", speed_rpm: 12.1}
generator:
  model: torque
  component: "@output"
  torque_signal:
    sum:
      - {constant: 43093.55}
      - {sine: {amplitude: 4309.4, frequency_hz: 0.2}}
      - {grid_fault: {start: 300.0, frequency_hz: 20.0, periods: 2, peak: 86187.1, decay_s: 0.05}}
damping: {modal_ratio: 0.02, at_hz: 1500}
