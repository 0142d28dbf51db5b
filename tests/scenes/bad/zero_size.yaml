# Bad scene: a desk of zero depth.
# expect: 8: world.objects[0].size[1]: must be positive (0)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: desk, center: [3, 3], size: [1.6, 0], height: 0.75}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
