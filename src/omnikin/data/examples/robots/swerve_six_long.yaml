# A long six-module swerve platform (1.2 m x 0.6 m), three modules per side, 8 cm wheels.
# Order: left side front to rear, then right side front to rear.
name: swerve-six-long
wheels:
  - {type: swerve, x: 0.6, y: 0.3, radius: 0.08, steering_rate_limit: 6.0}
  - {type: swerve, x: 0.0, y: 0.3, radius: 0.08, steering_rate_limit: 6.0}
  - {type: swerve, x: -0.6, y: 0.3, radius: 0.08, steering_rate_limit: 6.0}
  - {type: swerve, x: 0.6, y: -0.3, radius: 0.08, steering_rate_limit: 6.0}
  - {type: swerve, x: 0.0, y: -0.3, radius: 0.08, steering_rate_limit: 6.0}
  - {type: swerve, x: -0.6, y: -0.3, radius: 0.08, steering_rate_limit: 6.0}
