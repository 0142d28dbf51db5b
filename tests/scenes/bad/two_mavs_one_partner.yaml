# Bad scene: two MAVs naming the same UGV.
# expect: 10: robot 'mav2': UGV 'ugv1' is already the partner of MAV 'mav1' (one MAV per UGV)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0], partner: ugv1}
  - {name: mav2, type: mav, pose: [3.0, 2.0, 0], partner: ugv1}  # <-
