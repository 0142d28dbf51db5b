# Bad scene: planner settings of the wrong kind or out of range, each at its key's line.
# expect: 11: planner.constraints: must be full or relaxed (loose)
# expect-errors: 4
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
planner:
  constraints: loose
  min_gain: -1
  passive_depth_detection: sometimes
  ip: {node_limit: 0.5}
