# Bad scene: a map YAML with a wrong key: reported at the scene's map_image line, naming the map's line.
# expect: 6: world.map_image: maps/bad_key.yaml:3: unknown key 'resolutoin'
# expect-errors: 1
name: bad
world:
  map_image: maps/bad_key.yaml  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
