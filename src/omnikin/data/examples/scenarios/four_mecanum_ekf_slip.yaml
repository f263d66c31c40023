# Not from the paper: the four-mecanum robot steered by its Kalman estimate (encoders, gyro and a
# 10 Hz camera fix arriving 50 ms late) while two wheels slip; see docs/estimation.md.
name: "four mecanum, circle, EKF with slip detection"
robot: {preset: four_mecanum}
controller: {type: exponential, gain: 2.0}
target: {type: trajectory, x: "sin(t)", y: "1 - cos(t)"}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 12
dt: 0.01
sensors:
  encoders: {counts_per_revolution: 2048, noise: 0.001}   # rad per sample, random walk
  gyro: {noise_density: 2.0e-4, bias: 2.0e-3}
  pose: {rate: 10, noise: {x: 0.01, y: 0.01, theta: 0.005}, latency: 0.05}
estimator: {type: ekf}
slip_detector: {threshold: 0.15, hold_time: 0.05, window: 0.1}
slip:
  events:
    - {wheel: 2, start: 3.0, duration: 0.5, fraction: 0.3}
    - {wheel: 4, start: 7.0, duration: 1.0, fraction: 0.2}
latency: 1        # command latency, control steps
seed: 1
