# Bad scene: a robot without a pose (reported at the robot's line).
# expect: 8: missing required key 'robots[0].pose'
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv}  # <-
