# Paper Fig. 12 (d-f): six omni wheels, moving target (sinusoid), P-I law.
name: "six omni, sinusoid, P-I"
robot: ../robots/six_omni.yaml
controller: {type: pi, kp: 0.8, ki: 0.4}     # Scheme 2, Eq.38
target: {type: trajectory, x: "t", y: "4*sin(2*pi*t)"}
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}   # given for the three-omni case only; used for all
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
