# Bad scene: a sensor setting out of range, reported at its key's line.
# expect: 12: sensors.robots.ugv1.lrf.range_max: out of range (0.01)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
sensors:
  robots:
    ugv1:
      lrf: {range_max: 0.01}
