# Bad scene: an inner wall ending outside the world.
# expect: 8: world.walls[0]: end (12, 2) is outside the world
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  walls:
    - [[5.0, 2.0], [12.0, 2.0]]  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
