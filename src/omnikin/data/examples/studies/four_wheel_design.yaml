# A four-wheel design study (docs/studies.md): roller angle beta and wheel position against the
# top speed in the slowest direction and the tracking error of a figure-8 at a wheel-speed limit.
name: four-wheel design
robot: ../robots/four_mecanum.yaml      # W1..W4 = FL, RL, RR, FR; its values are the defaults
scenario:
  controller: {type: exponential, gain: 2.0}
  # a figure-8 of 1.4 m x 0.7 m in 6 s (0.48 to 1.04 m/s), heading along the path; the robot starts
  # on it, so the tracking error is what the wheel-speed limit costs
  target: {type: trajectory, x: "0.7*sin(2*pi*t/6)", y: "0.35*sin(4*pi*t/6)"}
  initial_pose: {x: 0, y: 0, theta_deg: 45}
  duration: 12
  dt: 0.01
  wheel_speed_limit: 20         # rad/s: 1 m/s at the rim of a 0.05 m wheel
plant: ideal
parameters:
  wheels[*].beta_deg: {grid: [0, 15, 25, 35, 45, 55, 65], signs: [-1, 1, -1, 1]}
  wheels[*].x: {linspace: [0.15, 0.35, 5], signs: [1, -1, -1, 1]}     # half wheelbase l1
  wheels[*].y: {grid: [0.1, 0.2, 0.3], signs: [1, 1, -1, -1]}         # half track l2
  controller.gain: {grid: [1.0, 2.0, 4.0]}
metrics: [top_speed_slowest, mean_error, peak_wheel_speed, final_error, condition_number]
summary: {best: mean_error, pareto: [top_speed_slowest, mean_error], top: 5}
