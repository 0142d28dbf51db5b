# Bad scene: a pair that is a word.
# expect: 6: world.size: must be a pair [a, b] of numbers (big)
# expect-errors: 1
name: bad
world:
  size: big  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
