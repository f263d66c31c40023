# Not from the paper: the waypoints of waypoints_four_mecanum.yaml, driven through the motors.
# The robot file has a drivetrain: section, so the run uses the dynamic plant (per-wheel
# velocity loops driving the NEOs through the rigid-body dynamics, docs/drivetrain.md), and
# the drivetrain's limits (no-load wheel speed, acceleration reached from rest in every
# direction) replace the hand-set wheel_speed_limit / wheel_acceleration_limit below, both for
# the command limiter and for timing the waypoints.
name: "four mecanum with NEO drivetrain, time-optimal waypoints, model-based law"
robot: ../robots/mecanum_neo_drivetrain.yaml
controller: {type: exponential, gain: 3.0}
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
wheel_speed_limit: 60               # replaced by the drivetrain's (the output says so)
wheel_acceleration_limit: 300       # replaced by the drivetrain's
