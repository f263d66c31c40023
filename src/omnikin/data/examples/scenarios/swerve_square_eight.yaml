# A swerve drive (issue 22) follows a figure-8 with the paper's model-based law, on the ideal
# swerve plant: each module steers at most 8 rad/s and spins at most 40 rad/s (2 m/s at the
# 5.08 cm wheel).  omnikin simulate / compare run it like any other scenario; the CSV gains the
# module angles a_1..a_4.
name: "swerve square, figure-8, model-based"
robot: ../robots/swerve_square.yaml       # four modules, WPILib's order FL, FR, RL, RR
controller: {type: exponential, gain: 2.0}
target: {type: trajectory, x: "1.5*sin(2*pi*t/8)", y: "0.75*sin(4*pi*t/8)"}  # heading: Eq.48
initial_pose: {x: 0.2, y: -0.2, theta_deg: 30}
duration: 16      # s: two laps
dt: 0.01          # s
steering_rate_limit: 8      # rad/s, every module (the robot file says 12)
wheel_speed_limit: 40       # rad/s, each module's spin
