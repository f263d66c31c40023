# Paper Fig. 10 (d-f): three omni wheels, moving target (circle), P-I law.
name: "three omni, circle, P-I"
robot: ../robots/three_omni.yaml
controller: {type: pi, kp: 0.8, ki: 0.4}     # Scheme 2, Eq.38
target: {type: trajectory, x: "2*cos(2*pi*t)", y: "2*sin(2*pi*t)"}   # Eq.51-52, heading Eq.48
initial_pose: {x: 0.2, y: 0.2, theta_deg: -30}   # given for the three-omni case only; used for all
duration: 12      # s
dt: 0.01          # s
integrator: euler # the paper's forward-Euler step of Eq.28 (omnikin's default is exact)
