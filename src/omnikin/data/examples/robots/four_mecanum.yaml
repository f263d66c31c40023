# The paper's four mecanum-wheel robot (Table I, Eq.40): l1 = 0.25 m, l2 = 0.1 m.
# W1..W4 = front-left, rear-left, rear-right, front-right (counter-clockwise from front-left).
name: four-mecanum
wheels:
  - {x: 0.25, y: 0.1, alpha_deg: 0, beta_deg: -45, radius: 0.05}
  - {x: -0.25, y: 0.1, alpha_deg: 0, beta_deg: 45, radius: 0.05}
  - {x: -0.25, y: -0.1, alpha_deg: 0, beta_deg: -45, radius: 0.05}
  - {x: 0.25, y: -0.1, alpha_deg: 0, beta_deg: 45, radius: 0.05}
