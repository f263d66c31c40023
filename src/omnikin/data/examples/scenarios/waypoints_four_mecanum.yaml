# Not from the paper: the four mecanum robot drives through five waypoints as fast as its
# wheels allow (60 rad/s, 300 rad/s²), turning to each point's heading on the way
# (the trajectory is planned by omnikin.time_optimal_trajectory, docs/limits.md).
name: "four mecanum, time-optimal waypoints, P-I"
robot: ../robots/four_mecanum.yaml
controller: {type: pi, kp: 2.0, ki: 0.5}
target:
  type: waypoints
  points:
    - {x: 0.0, y: 0.0, theta_deg: 0}
    - {x: 1.5, y: 0.5, theta_deg: 45}
    - {x: 3.0, y: 0.0, theta_deg: 90}
    - {x: 3.0, y: 2.0, theta_deg: 180}
    - {x: 0.5, y: 2.0, theta_deg: 180}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 10
dt: 0.01
wheel_speed_limit: 60               # rad/s: the plan's limit, and the simulated wheels' limit
wheel_acceleration_limit: 300       # rad/s²: the same for the wheel accelerations
