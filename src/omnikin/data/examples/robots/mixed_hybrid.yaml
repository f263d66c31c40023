# A mixed robot: two mecanum wheels in front, two smaller omni wheels behind that drive sideways.
# Per-wheel radii; angles in degrees (alpha_rad / beta_rad work too).
name: hybrid-mecanum-omni
wheels:
  - {x: 0.20, y: 0.15, alpha_deg: 0, beta_deg: -45, radius: 0.05}    # front-left mecanum
  - {x: -0.20, y: 0.15, alpha_deg: 90, beta_deg: 0, radius: 0.04}    # rear-left omni
  - {x: -0.20, y: -0.15, alpha_deg: 90, beta_deg: 0, radius: 0.04}   # rear-right omni
  - {x: 0.20, y: -0.15, alpha_deg: 0, beta_deg: 45, radius: 0.05}    # front-right mecanum
