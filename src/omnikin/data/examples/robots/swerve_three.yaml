# Three swerve modules on a circle of 0.3 m, 120 deg apart (a triangular base), 5 cm wheels.
name: swerve-three
wheels:
  - {type: swerve, x: 0.3, y: 0.0, radius: 0.05, steering_rate_limit: 10.0}
  - {type: swerve, x: -0.15, y: 0.2598076211353316, radius: 0.05, steering_rate_limit: 10.0}
  - {type: swerve, x: -0.15, y: -0.2598076211353316, radius: 0.05, steering_rate_limit: 10.0}
