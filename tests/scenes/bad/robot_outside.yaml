# Bad scene: a robot starting outside the world.
# expect: 8: robot 'ugv1': start (11, 1) is outside the world
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [11.0, 1.0, 0]}  # <-
