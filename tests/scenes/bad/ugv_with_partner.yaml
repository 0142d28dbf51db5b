# Bad scene: a UGV naming a partner.
# expect: 8: robot 'ugv1': partner is for MAVs
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0], partner: mav1}  # <-
  - {name: mav1, type: mav, pose: [1.0, 2.0, 0], partner: ugv1}
