# Massé et al.'s comparison (ICUAS 2018) in this simulator: the PID cascade, the LQR and
# the H∞ autopilot hold a position and fly a 2 m/s step in Dryden turbulence of
# increasing level (none, light, moderate, severe: Beard & McLain's Table 4.1 below
# 1000 ft, severe = 3 × light, the `book` turbulence model its documented results were
# run with; `--set robustness.wind.turbulence_model=mil-f-8785c` flies MIL-F-8785C's
# altitude-dependent one), 8 drones per controller, level and task, every
# controller meeting the same gusts. Writes robustness.csv and plots/robustness.png. The wind is an
# unmeasured disturbance for all three (`--set robustness.pid_knows_wind=true` lets the
# PID cancel the drag with the true wind). Try `--set preset=crazyflie`,
# `--set robustness.drones_per_case=16`, `--set robustness.wind.speed=3`.
scenario: wind-robustness
description: PID vs LQR vs H-infinity holding a position and flying a step in turbulence
seed: 0
vehicle: quadcopter
fidelity: realistic
integrator: rk4
duration: 15.0
start: {altitude: 20.0}
rates:
  physics_hz: 500
  autopilot_hz: 500
  outer_loop_hz: 100
  command_hz: 50
  wind_hz: 100
  record_hz: 50
robustness:
  controllers: [pid, lqr, hinf]
  turbulence: [none, light, moderate, severe]
  drones_per_case: 8
  velocity_step: 2.0
  step_time: 2.0
  settle_time: 2.0
