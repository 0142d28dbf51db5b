# Bad scene: walls of zero height.
# expect: 7: world.wall_height: must be positive (0)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  wall_height: 0  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
