# Five omni wheels placed irregularly, with different radii: not a layout of the paper.
name: five-omni-irregular
wheels:
  - {x: 0.30, y: 0.05, alpha_deg: 95, beta_deg: 0, radius: 0.05}
  - {x: 0.05, y: 0.28, alpha_deg: 175, beta_deg: 0, radius: 0.045}
  - {x: -0.22, y: 0.18, alpha_deg: -130, beta_deg: 0, radius: 0.05}
  - {x: -0.25, y: -0.15, alpha_deg: -60, beta_deg: 0, radius: 0.06}
  - {x: 0.10, y: -0.27, alpha_deg: 10, beta_deg: 0, radius: 0.05}
