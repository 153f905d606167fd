# Downwash between two drones (issue 17): a Crazyflie crosses 0.3 m above another at
# 0.5 m/s while the lower one holds its position; the jet below the upper one (a round
# turbulent jet, aero.downwash) pushes the lower one down through its body and rotor
# drag. summary.json: downwash.altitude_dip_m and the model's predicted_dip_m; plot
# downwash.png. Try `--set downwash.separation_m=0.6`, `--set preset=hummingbird`.
scenario: downwash
description: one drone crosses above another; the lower one's dip in the downwash
seed: 0
drones: 2
vehicle: quadcopter
preset: crazyflie
fidelity: realistic
integrator: rk4
autopilot: position
duration: 12.0
start: {altitude: 2.0}
aero: {downwash: true, rotor_drag: true, downwash_hz: 100}
downwash: {separation_m: 0.3, crossing_speed: 0.5, half_length: 2.0, start_time: 1.0}
rates:
  physics_hz: 500
  autopilot_hz: 500
  outer_loop_hz: 100
  command_hz: 50
  record_hz: 100
