# Bad scene: a robot starting inside a desk.
# expect: 10: robot 'ugv1': start (3, 3.5) with footprint radius 0.25 m is inside an obstacle: world.objects[0], a desk (line 8)
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0]
  objects:
    - {type: desk, center: [3, 3], size: [1.6, 0.8], height: 0.75}
robots:
  - {name: ugv1, type: ugv, pose: [3.0, 3.5, 0]}  # <-
