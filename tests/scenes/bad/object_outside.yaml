# Bad scene: a desk reaching past the world's edge.
# expect: 8: world.objects[0]: desk at (9.5, 4) is outside the world
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: desk, center: [9.5, 4.0], size: [1.6, 0.8], height: 0.75}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
