# A robustness study of the EKF (docs/studies.md): how the estimate and the slip detector hold up
# as the encoders get noisier and the injected slips larger, on the four-mecanum figure-8. Each
# case is its own closed loop with sensing (the controller sees the estimate), with a sensor seed
# derived from the study's seed and the case id.
name: ekf robustness
robot: ../robots/four_mecanum.yaml
scenario:
  controller: {type: exponential, gain: 2.0}
  target: {type: trajectory, x: "0.7*sin(2*pi*t/6)", y: "0.35*sin(4*pi*t/6)"}
  initial_pose: {x: 0, y: 0, theta_deg: 0}
  duration: 6
  dt: 0.01
  wheel_speed_limit: 30
  sensors:
    encoders: {counts_per_revolution: 2048, noise: 0.0}      # noise: rad of random walk / sample
    gyro: {noise_density: 2.0e-4, bias: 2.0e-3, bias_drift: 1.0e-5}
    pose: {rate: 10, noise: {x: 0.01, y: 0.01, theta: 0.005}, latency: 0.05}
  estimator: {type: ekf}
  slip_detector: {threshold: 0.15, hold_time: 0.05, window: 0.1}
  slip:                                  # two slips, on the rear-left and front-right wheels
    events:
      - {wheel: 2, start: 1.5, duration: 0.5, fraction: 0.2}
      - {wheel: 4, start: 4.0, duration: 0.5, fraction: 0.2}
parameters:
  sensors.encoders.noise: {grid: [0.0, 1.0e-3, 3.0e-3, 1.0e-2]}
  slip.events[*].fraction: {grid: [0.1, 0.2, 0.35, 0.5]}     # both events' slip
  slip.events[0].start: {uniform: [1.0, 2.5]}                # when the first one happens
samples: 2
seed: 1
metrics: [estimate_rms_error, estimate_final_error, slip_detection_rate, slip_false_alarms,
          mean_error, final_error]
summary: {best: estimate_rms_error, pareto: [estimate_rms_error, mean_error], top: 5}
