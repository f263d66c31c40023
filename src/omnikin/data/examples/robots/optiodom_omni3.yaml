# OptiOdom's omni3 robot (three omni wheels, 120 deg apart), nominal geometry of its _metadata.csv (Sousa et al., J. Intell. Robot. Syst. 105:39, 2022; MIT).
# Same forward kinematics as upstream's simulateRobot_omni3.m: wheel order = the run files' odo_1 .. odo_M columns.
# counts_per_revolution = ngear * encRes.
name: "optiodom-omni3"
counts_per_revolution: 12288.0
wheels:
  - {x: 0.0975, y: -0.16887495373796554, alpha_deg: -150.0, beta_deg: 0.0, radius: 0.051}
  - {x: 0.0975, y: 0.16887495373796554, alpha_deg: -29.999999999999996, beta_deg: 0.0, radius: 0.051}
  - {x: -0.195, y: 0.0, alpha_deg: 90.0, beta_deg: 0.0, radius: 0.051}
