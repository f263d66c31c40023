# An FRC-style swerve drive: four modules on a 0.58 m square, 4-inch wheels (r = 0.0508 m).
# Module order FL, FR, RL, RR: WPILib's usual order for SwerveDriveKinematics.
# steering_rate_limit [rad/s]: how fast a module can turn about its vertical axis.
name: swerve-square
wheels:
  - {type: swerve, x: 0.29, y: 0.29, radius: 0.0508, steering_rate_limit: 12.0}    # front-left
  - {type: swerve, x: 0.29, y: -0.29, radius: 0.0508, steering_rate_limit: 12.0}   # front-right
  - {type: swerve, x: -0.29, y: 0.29, radius: 0.0508, steering_rate_limit: 12.0}   # rear-left
  - {type: swerve, x: -0.29, y: -0.29, radius: 0.0508, steering_rate_limit: 12.0}  # rear-right
