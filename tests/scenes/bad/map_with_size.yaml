# Bad scene: map_image together with size.
# expect: 7: world.size: cannot be used with world.map_image
# expect-errors: 1
name: bad
world:
  map_image: ../../../assets/maps/room_with_corner.yaml
  size: [10, 10]  # <-
robots:
  - {name: ugv1, type: ugv, pose: [-5.0, 2.0, 0]}
