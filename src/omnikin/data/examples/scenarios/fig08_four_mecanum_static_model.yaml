# Paper Fig. 8 (a-c): four mecanum wheels, static target, model-based law.
name: "four mecanum, static, model-based"
robot: ../robots/four_mecanum.yaml
controller: {type: exponential, gain: 0.8}   # Scheme 1, Eq.36 (lambda)
target: {type: static, x: -5.0, y: -8.0, theta_deg: 90}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
