# Bad scene: a world with neither size nor map_image.
# expect: 5: missing required key 'world.size'
# expect-errors: 1
name: bad
world:  # <-
  wall_height: 2.5
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
