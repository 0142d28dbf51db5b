# Bad scene: a map YAML whose image is corrupt.
# expect: 6: world.map_image: maps/corrupt.yaml: map image 'corrupt.pgm' is not a readable PGM/PNG image
# expect-errors: 1
name: bad
world:
  map_image: maps/corrupt.yaml  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
