# Bad scene: a scene name outside [a-z0-9_]+.
# expect: 4: name: must match [a-z0-9_]+ (Office-1)
# expect-errors: 1
name: Office-1  # <-
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
