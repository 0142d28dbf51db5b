# Bad scene: a misspelt planner setting (planner settings are checked once the rest is valid).
# expect: 11: unknown key 'planner.pasive_depth_detection' (did you mean 'planner.passive_depth_detection'?)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
planner:
  pasive_depth_detection: false
