# Paper Fig. 7 (a-c): three omni wheels, static target, model-based law.
name: "three omni, static, model-based"
robot: ../robots/three_omni.yaml
controller: {type: exponential, gain: 0.8}   # Scheme 1, Eq.36 (lambda)
target: {type: static, x: 7.5, y: 8.0, theta_deg: 170}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -90}
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
