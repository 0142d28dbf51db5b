# Bad scene: a cylinder of negative radius.
# expect: 8: world.objects[0].radius: must be positive (-0.2)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: cylinder, center: [3, 3], radius: -0.2, height: 0.9}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
