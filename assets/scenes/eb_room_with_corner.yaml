# Explore-Bench "room_with_corner" (ICRA 2022 benchmark blueprint, see assets/maps/README.md)
# imported from its ROS map_server map: occupied cells become 2.5 m wall columns, unknown
# cells lie outside the world. Desks and tables are added so that MAVs have elevated area to
# map. World coordinates are the map's frame (origin -12.5, -12.5). Two UGV+MAV pairs.
name: eb_room_with_corner
seed: 4
world:
  map_image: ../maps/room_with_corner.yaml
  wall_height: 2.5
  objects:
    - {type: desk, center: [-4.0, -4.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [-4.0, -6.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [-2.0, -2.5], size: [1.4, 0.9], height: 0.72, legs: true}
    - {type: desk, center: [6.0, 2.5], size: [1.6, 0.9], height: 0.74, legs: true}
    - {type: box, center: [4.0, -8.5], size: [0.6, 0.6], height: 1.9}
    - {type: cylinder, center: [9.0, -5.0], radius: 0.25, height: 0.9}
robots:
  - {name: ugv1, type: ugv, pose: [-5.0, 2.0, 0]}
  - {name: mav1, type: mav, pose: [-5.0, 2.7, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [-3.5, 2.0, 0]}
  - {name: mav2, type: mav, pose: [-3.5, 2.7, 0], partner: ugv2}
