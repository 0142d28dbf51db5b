# Bad scene: robots but no UGV.
# expect: 7: robots: the scene needs at least one UGV
# expect-errors: 2
name: bad
world:
  size: [10.0, 8.0]
robots:  # <-
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0], partner: ugv1}
