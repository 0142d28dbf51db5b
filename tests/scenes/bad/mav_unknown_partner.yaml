# Bad scene: a MAV whose partner does not exist.
# expect: 10: robot 'mav1': partner 'ugv7' is not a robot of this scene
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0],
     partner: ugv7}  # <-
