# Bad scene: walls thicker than an indoor wall can be (at most 1 m).
# expect: 6: world.wall_thickness: must be at most 1 m (50)
# expect-errors: 1
name: bad
world:
  wall_thickness: 50
  size: [10.0, 8.0]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
