# Not from the paper: the mixed mecanum/omni robot with a wheel-speed limit and motor lag,
# an inline P-I controller and the exact integrator.
name: "hybrid robot, static target, limited wheels"
robot: ../robots/mixed_hybrid.yaml
controller: {type: pi, kp: 1.5, ki: 0.5}
target: {type: static, x: 3.0, y: -2.0, theta_deg: 120}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 15
dt: 0.01
integrator: exact
wheel_speed_limit: 40        # rad/s, the whole wheel vector is scaled (direction kept)
motor_time_constant: 0.05    # s, first-order motor lag
