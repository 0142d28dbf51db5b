# Bad scene: a map_image that does not exist.
# expect: 6: world.map_image: maps/nowhere.yaml: map YAML file not found
# expect-errors: 1
name: bad
world:
  map_image: maps/nowhere.yaml  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
