# Bad scene: unknown keys are reported before other errors, all of them.
# expect: 8: unknown key 'world.objects[0] (box).colour'
# expect-errors: 2
name: bad
world:
  size: [10.0, -8.0]
  objects:
    - {type: box, center: [2, 2], size: [1, 1], height: 1, colour: red}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
