# Ground effect (issue 17): a Crazyflie hovers at 1, 2, 4 and 8 rotor radii and at 1 m
# (one drone per height, 3 m apart); near the ground it needs less rotor speed for the
# same thrust (Cheeseman-Bennett, aero.ground_effect). summary.json:
# ground_effect.rotor_speed_ratio per height and the model's model_ratio; plot
# ground_effect.png. Try `--set ground_effect.heights_m=[0.05,0.1,0.2]`.
scenario: ground-effect
description: a drone hovering at a ladder of heights; rotor speed against the model
seed: 0
vehicle: quadcopter
preset: crazyflie
fidelity: realistic
integrator: rk4
autopilot: position
duration: 5.0
start: {spacing: 3.0}
aero: {ground_effect: true}
rates:
  physics_hz: 500
  autopilot_hz: 500
  outer_loop_hz: 100
  command_hz: 50
  record_hz: 100
