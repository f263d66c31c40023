# Paper Fig. 12 (a-c): six omni wheels, moving target (sinusoid), model-based law.
name: "six omni, sinusoid, model-based"
robot: ../robots/six_omni.yaml
controller: {type: exponential, gain: 0.8}   # Scheme 1, Eq.36 (lambda)
target: {type: trajectory, x: "t", y: "4*sin(2*pi*t)"}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}   # given for the three-omni case only; used for all
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
