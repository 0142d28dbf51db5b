# Bad scene: an object type that does not exist.
# expect: 8: world.objects[0].type: must be desk, box or cylinder (sofa)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: sofa, center: [3, 3], size: [2, 1], height: 0.8}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
