# Bad scene: a key given twice.
# expect: 8: duplicate key 'world.wall_height' (first at line 7)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  wall_height: 2.0
  wall_height: 3.0  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
