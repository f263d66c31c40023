# Paper Fig. 11 (a-c): four mecanum wheels, moving target (figure-8), model-based law.
name: "four mecanum, figure-8, model-based"
robot: ../robots/four_mecanum.yaml
controller: {type: exponential, gain: 0.8}   # Scheme 1, Eq.36 (lambda)
target: {type: trajectory, x: "1.2 + 0.7*sin(2*pi*t)", y: "0.9 + 0.7*sin(4*pi*t)"}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}   # given for the three-omni case only; used for all
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
