# Bad scene: two robots starting on top of each other.
# expect: 9: robot 'mav1': start overlaps robot 'ugv1' (line 8): 0.3 m apart, footprints need 0.51 m
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.3, 0],  # <-
     partner: ugv1}
