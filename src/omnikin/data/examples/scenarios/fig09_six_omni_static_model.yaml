# Paper Fig. 9 (a-c): six omni wheels, static target, model-based law.
name: "six omni, static, model-based"
robot: ../robots/six_omni.yaml
controller: {type: exponential, gain: 0.8}   # Scheme 1, Eq.36 (lambda)
target: {type: static, x: 5.0, y: 3.0, theta_deg: 135}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
