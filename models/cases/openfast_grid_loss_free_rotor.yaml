# The grid loss of openfast_grid_loss.yaml (NREL 5 MW, DLC 2.3, FAST v6.10a; models/inputs/README.md) with a
# free rotor on quasi-steady aerodynamics instead of a prescribed speed: file time 55-71 s, run time 0-16 s, the
# generator-torque drop at run time 5.05 s, so the 10 s after it are inside.
#
# Rotor: free, driven by Q = 1/2 rho pi R^3 V^2 Cq(lambda, beta) from the NREL 5 MW Cq surface (ROSCO,
# models/inputs/Cp_Ct_Cq.NREL5MW.txt), R 63 m, rho 1.225 kg/m^3 (Jonkman et al. 2009), the file's hub-height
# wind WindVxi (the gust of DLC 2.3) and blade pitch BldPitch1; linearised about the file's RotSpeed (low-passed
# at 1 Hz; mjdrive.transient.rotor_aero): its slope is the rotor's aerodynamic damping, so the torque follows the
# model's own rotor speed to first order and the drive train rings with its free rotor. Limits: the surface
# stops at 30 deg pitch and the blades feather to 90 deg (the run warns where the operating point leaves the
# table; `outside_table: linear` continues its last two pitch columns there: against this file's own aerodynamic
# torque beyond 30 deg, the drive train's angular momentum, an RMS error of 1.42 MN m, where the table's edge value
# misses by 3.67 and a BEM from the airfoil polars by 0.85; `python -m benchmarks.grid_loss_ring_budget`, part 7;
# FAST's RotCq in the file is its shaft torque coefficient, not an aerodynamic torque); the ROSCO surface gives 10 % more torque than this
# FAST run's AeroDyn before the drop (2.75 vs 2.49 MN m mean over file time 40-60 s, RotTorq + J dRotSpeed/dt).
# Generator and hub loads as in openfast_grid_loss.yaml (`generating: true`: runs on both NREL models).
# The acceptance case of issue 26 is this case on models/nrel_5mw_drivetrain_edgewise.yaml: OpenFAST's ring is that of
# a drive train with flexible blades (the file's blade root moments RootMxc1-3 ring with RotTorq), so the blades'
# edgewise mode belongs in the model (docs/study.md). On another OpenFAST grid-loss file:
# `python -m benchmarks.grid_loss_openfast --openfast FILE` (the window placed on that file's own drop).
name: openfast_grid_loss_free_rotor
description: NREL 5 MW grid loss (DLC 2.3, FAST v6.10a), file time 55-71 s; free rotor on the Cq surface, generator torque to zero at 60.05 s, hub loads
duration: 16.0
output_rate_hz: 200
bandwidth_hz: 200
rotor:
  component: "@input"
  aerodynamics:
    file: ../inputs/Cp_Ct_Cq.NREL5MW.txt
    radius_m: 63.0
    air_density_kg_m3: 1.225
    wind_speed: {openfast: {file: ../inputs/DLC2.3_1.out, channel: WindVxi, window: [55.0, 71.0]}}
    pitch: {openfast: {file: ../inputs/DLC2.3_1.out, channel: BldPitch1, window: [55.0, 71.0]}}
    reference_speed: {openfast: {file: ../inputs/DLC2.3_1.out, channel: RotSpeed, window: [55.0, 71.0], lowpass_hz: 1.0}}
    outside_table: linear
generator:
  model: torque
  component: "@output"
  torque_signal: {openfast: {file: ../inputs/DLC2.3_1.out, channel: GenTq, window: [55.0, 71.0]}}
  generating: true
hub_loads:
  file: ../inputs/DLC2.3_1.out
  window: [55.0, 71.0]
  component: rotor           # the hub (on the edgewise models the drive input is the blades)
  axes: [ys, zs, xs]
  moments_at: gauge
  rotor_inertia: polar_only   # the rotor's mass and tilt inertia are in OpenFAST's shaft loads
damping: {mesh_seed_ratio: true, modal_ratio: 0.02, at_hz: 1500}
