# Bad scene: a map YAML whose image is missing.
# expect: 6: world.map_image: maps/missing_image.yaml: map image 'missing.pgm' not found
# expect-errors: 1
name: bad
world:
  map_image: maps/missing_image.yaml  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
