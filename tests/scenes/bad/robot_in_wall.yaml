# Bad scene: a robot starting across an inner wall.
# expect: 10: is inside an obstacle: world.walls[0] (line 8)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  walls:
    - [[5.0, 0.0], [5.0, 8.0]]
robots:
  - {name: ugv1, type: ugv, pose: [5.1, 3.0, 0]}  # <-
