# Bad scene: a robot on an unknown cell of the map image (outside the world).
# expect: 8: robot 'ugv1': start (-11, -11) is outside the world
# expect-errors: 1
name: bad
world:
  map_image: ../../../assets/maps/room_with_corner.yaml
robots:
  - {name: ugv1, type: ugv, pose: [-11.0, -11.0, 0]}  # <-
