# A four-mecanum FRC-size robot with its motors (issue 23, docs/drivetrain.md): 4 x NEO at
# 8.45:1 on 6 in wheels, 40 A stator limit, 54.4 kg (120 lb) with battery and bumpers.
name: four mecanum, 4 x NEO 8.45:1
preset: four_mecanum
l1: 0.26
l2: 0.28
radius: 0.0762
drivetrain:
  motor: neo
  gearing: 8.45
  current_limit: 40
  current_limit_kind: stator
  battery_voltage: 12.0
  battery_resistance: 0.015
  mass: 54.4
  mu: 1.1
