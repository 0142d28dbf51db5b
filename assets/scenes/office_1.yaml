# Office 1 (in the spirit of the paper's Map1): a corridor across the middle with five rooms
# off it: an open-plan office, a meeting room with a table on legs, a room with cabinets, a
# second office and a lab. 20 m x 14 m, three UGV+MAV pairs starting in the corridor.
name: office_1
seed: 1
world:
  size: [20.0, 14.0]
  wall_height: 2.5
  wall_thickness: 0.1
  walls:
    # corridor, south side (doors at x 3.0-4.2, 9.0-10.2, 15.0-16.2)
    - [[0.0, 6.0], [3.0, 6.0]]
    - [[4.2, 6.0], [9.0, 6.0]]
    - [[10.2, 6.0], [15.0, 6.0]]
    - [[16.2, 6.0], [20.0, 6.0]]
    # corridor, north side (doors at x 5.0-6.2, 12.0-13.2)
    - [[0.0, 8.0], [5.0, 8.0]]
    - [[6.2, 8.0], [12.0, 8.0]]
    - [[13.2, 8.0], [20.0, 8.0]]
    # room dividers
    - [[8.0, 0.0], [8.0, 6.0]]
    - [[14.0, 0.0], [14.0, 6.0]]
    - [[10.0, 8.0], [10.0, 14.0]]
  objects:
    # open-plan office (0-8 x 0-6): two rows of desks with modesty panels
    - {type: desk, center: [1.6, 1.4], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.4, 1.4], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [5.8, 1.4], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [1.6, 3.6], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [5.8, 3.6], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [7.6, 0.4], size: [0.5, 0.6], height: 1.9}     # tall cabinet
    - {type: cylinder, center: [0.4, 5.4], radius: 0.2, height: 0.6}     # waste bin
    # meeting room (8-14 x 0-6): a table on legs and a low sideboard
    - {type: desk, center: [11.0, 3.0], size: [2.4, 1.2], height: 0.74, legs: true}
    - {type: box, center: [13.55, 3.0], size: [0.5, 1.6], height: 1.2}   # sideboard: too high to map
    # cabinet room (14-20 x 0-6)
    - {type: box, center: [19.6, 1.0], size: [0.6, 1.2], height: 1.9}
    - {type: box, center: [19.6, 3.0], size: [0.6, 1.2], height: 1.9}
    - {type: desk, center: [16.5, 2.0], size: [1.4, 0.7], height: 0.72, yaw_deg: 90}
    - {type: desk, center: [17.8, 4.6], size: [1.2, 0.7], height: 0.72, legs: true}
    # second office (0-10 x 8-14)
    - {type: desk, center: [1.6, 10.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.4, 10.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [1.6, 12.6], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.4, 12.6], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [7.5, 11.5], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: cylinder, center: [9.5, 13.5], radius: 0.25, height: 0.9}   # plant pot
    # lab (10-20 x 8-14): benches and a table on legs
    - {type: desk, center: [12.5, 10.5], size: [3.0, 0.9], height: 0.9}
    - {type: desk, center: [17.0, 10.5], size: [3.0, 0.9], height: 0.9}
    - {type: desk, center: [15.0, 12.8], size: [1.8, 0.9], height: 0.74, legs: true}
    - {type: box, center: [19.6, 13.5], size: [0.6, 0.8], height: 1.9}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 6.7, 0]}
  - {name: mav1, type: mav, pose: [1.0, 7.4, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [2.2, 6.7, 0]}
  - {name: mav2, type: mav, pose: [2.2, 7.4, 0], partner: ugv2}
  - {name: ugv3, type: ugv, pose: [3.4, 6.7, 0]}
  - {name: mav3, type: mav, pose: [3.4, 7.4, 0], partner: ugv3}
