# Bad scene: the required name is missing (reported at line 1).
# expect: 1: missing required key 'name'
# expect-errors: 1
# (the name key would be here)
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
