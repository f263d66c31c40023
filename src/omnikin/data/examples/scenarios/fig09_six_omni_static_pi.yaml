# Paper Fig. 9 (d-f): six omni wheels, static target, P-I law.
name: "six omni, static, P-I"
robot: ../robots/six_omni.yaml
controller: {type: pi, kp: 0.8, ki: 0.4}     # Scheme 2, Eq.38
target: {type: static, x: 5.0, y: 3.0, theta_deg: 135}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
