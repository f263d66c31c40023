# OptiOdom's omni4 robot (four mecanum wheels, WPILib order FL, FR, RL, RR, right motors mirrored), nominal geometry of its _metadata.csv (Sousa et al., J. Intell. Robot. Syst. 105:39, 2022; MIT).
# Same forward kinematics as upstream's simulateRobot_omni4.m: wheel order = the run files' odo_1 .. odo_M columns.
# counts_per_revolution = ngear * encRes (this robot's 'ticks' are wheel revolutions).
name: "optiodom-omni4"
counts_per_revolution: 1.0
wheels:
  - {x: 0.1, y: 0.1, alpha_deg: 0.0, beta_deg: -45.0, radius: 0.03}
  - {x: 0.1, y: -0.1, alpha_deg: 180.0, beta_deg: 45.0, radius: 0.03}
  - {x: -0.1, y: 0.1, alpha_deg: 0.0, beta_deg: 45.0, radius: 0.03}
  - {x: -0.1, y: -0.1, alpha_deg: 180.0, beta_deg: -45.0, radius: 0.03}
