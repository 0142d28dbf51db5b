# Bad scene: two robots with one name.
# expect: 9: robots[1].name: duplicate robot name 'ugv1' (first at line 8)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: ugv1, type: ugv, pose: [3.0, 1.0, 0]}  # <-
