# Bad scene: a MAV that names no partner.
# expect: 9: robot 'mav1': a MAV needs a UGV partner (missing key 'partner')
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0]}  # <-
