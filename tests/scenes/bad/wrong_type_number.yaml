# Bad scene: a number that is a word.
# expect: 9: world.objects[0].height: must be a number (tall)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: desk, center: [3, 3], size: [1.6, 0.8],
       height: tall}  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
