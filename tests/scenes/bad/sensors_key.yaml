# Bad scene: a sensor key where none exists yet.
# expect: 11: unknown key 'sensors.lrf' (sensors takes no keys yet)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
sensors:
  lrf: {beams: 10}  # <-
