# Bad scene: a MAV whose partner is a MAV.
# expect: 10: robot 'mav2': partner 'mav1' is a MAV, not a UGV
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0], partner: ugv1}
  - {name: mav2, type: mav, pose: [3.0, 2.0, 0], partner: mav1}  # <-
