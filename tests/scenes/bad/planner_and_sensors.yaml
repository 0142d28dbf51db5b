# Bad scene: problems in both settings sections are all reported.
# expect: 11: sensors.lrf.range_max: out of range (0.01)
# expect-errors: 2
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
sensors:
  lrf: {range_max: 0.01}
planner:
  resolution: 0
