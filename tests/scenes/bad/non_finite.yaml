# Bad scene: a NaN height.
# expect: 8: world.objects[0].height: must be finite (.nan)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: box, center: [3, 3], size: [1, 1], height: .nan}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
