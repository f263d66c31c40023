# Paper Fig. 8 (d-f): four mecanum wheels, static target, P-I law.
name: "four mecanum, static, P-I"
robot: ../robots/four_mecanum.yaml
controller: {type: pi, kp: 0.8, ki: 0.4}     # Scheme 2, Eq.38
target: {type: static, x: -5.0, y: -8.0, theta_deg: 90}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
