# The paper's six omni-wheel "turtle" robot (Table II, Eq.41-47): l = 0.5 m,
# wheels at 0°, 90°, 135°, 180°, -135°, -90°.
name: six-omni
wheels:
  - {x: 0.5, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: 0.0, y: 0.5, alpha_deg: 180, beta_deg: 0, radius: 0.05}
  - {x: -0.35355339059327373, y: 0.35355339059327373, alpha_deg: -135, beta_deg: 0, radius: 0.05}
  - {x: -0.5, y: 0.0, alpha_deg: -90, beta_deg: 0, radius: 0.05}
  - {x: -0.35355339059327373, y: -0.35355339059327373, alpha_deg: -45, beta_deg: 0, radius: 0.05}
  - {x: 0.0, y: -0.5, alpha_deg: 0, beta_deg: 0, radius: 0.05}
