# Not from the paper: the three omni robot replays a recorded lap (t,x,y,theta at 20 Hz,
# heading wrapped as a log holds it; interpolated by cubic splines).
name: "three omni, recorded lap, model-based"
robot: ../robots/three_omni.yaml
controller: {type: exponential, gain: 2.0}
target: {type: recorded, file: ../paths/recorded_lap.csv}
initial_pose: {x: 0.0, y: 0.0, theta_deg: 0}
duration: 9
dt: 0.01
