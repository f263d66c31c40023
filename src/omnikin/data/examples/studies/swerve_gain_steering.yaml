# A swerve study (docs/swerve.md): the model-based law's gain against the modules' steering rate
# limit on the figure-8 of swerve_square_eight.yaml (wheel speed limit 40 rad/s): how much
# tracking a faster steering servo buys, and what gain it takes.
name: swerve gain and steering rate
scenario: ../scenarios/swerve_square_eight.yaml
parameters:
  controller.gain: {grid: [1.0, 2.0, 4.0]}
  steering_rate_limit: {grid: [4, 8, 16]}      # rad/s, every module
metrics: [mean_error, final_error, peak_wheel_speed, settling_time]
summary: {best: mean_error, pareto: [mean_error, peak_wheel_speed], top: 3}
