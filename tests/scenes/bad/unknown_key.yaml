# Bad scene: an unknown key, with a suggestion.
# expect: 7: unknown key 'world.wall_heigth' (did you mean 'world.wall_height'?)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  wall_heigth: 2.0  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
