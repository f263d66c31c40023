# The paper's three omni-wheel robot (Table I, Sec V): l = 0.5 m, wheels at 60°, 180°, -60°.
# The paper gives no wheel radius; omnikin's default is 0.05 m.
name: three-omni
wheels:
  - {x: 0.25, y: 0.4330127018922193, alpha_deg: 150, beta_deg: 0, radius: 0.05}
  - {x: -0.5, y: 0.0, alpha_deg: -90, beta_deg: 0, radius: 0.05}
  - {x: 0.25, y: -0.4330127018922193, alpha_deg: 30, beta_deg: 0, radius: 0.05}
