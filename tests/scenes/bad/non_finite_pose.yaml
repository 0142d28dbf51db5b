# Bad scene: an infinite pose.
# expect: 8: robots[0].pose[0]: must be finite (.inf)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [.inf, 1.0, 0]}  # <-
