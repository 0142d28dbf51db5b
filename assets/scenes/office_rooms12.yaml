# A many-room office: a 2.0 m corridor along x with 12 rooms off it (6 on each side),
# one 1.2 m door each; 24 desks against the walls and in the middle, 8 of them tables on legs; tall
# cabinets in the rooms without a table. 30.0 m x 15.0 m, 3 UGV+MAV pairs starting in the corridor.
# Generated (do not edit by hand): tools/make-office-scene --name office_rooms12 --columns 6 --size 30.0 15.0 --desks 24 --tables 8 --pairs 3 --seed 12 --out assets/scenes/office_rooms12.yaml
name: office_rooms12
seed: 12
world:
  size: [30.0, 15.0]
  wall_height: 2.5
  wall_thickness: 0.1
  walls:
    # corridor, south side (doors at x 1.8-3.0, 7.3-8.5, 12.3-13.5, 16.0-17.2, 20.6-21.8, 26.6-27.8)
    - [[0.0, 6.5], [1.8, 6.5]]
    - [[3.0, 6.5], [7.3, 6.5]]
    - [[8.5, 6.5], [12.3, 6.5]]
    - [[13.5, 6.5], [16.0, 6.5]]
    - [[17.2, 6.5], [20.6, 6.5]]
    - [[21.8, 6.5], [26.6, 6.5]]
    - [[27.8, 6.5], [30.0, 6.5]]
    # corridor, north side (doors at x 1.3-2.5, 7.7-8.9, 12.4-13.6, 17.2-18.4, 22.1-23.3, 27.3-28.5)
    - [[0.0, 8.5], [1.3, 8.5]]
    - [[2.5, 8.5], [7.7, 8.5]]
    - [[8.9, 8.5], [12.4, 8.5]]
    - [[13.6, 8.5], [17.2, 8.5]]
    - [[18.4, 8.5], [22.1, 8.5]]
    - [[23.3, 8.5], [27.3, 8.5]]
    - [[28.5, 8.5], [30.0, 8.5]]
    # room dividers
    - [[5.0, 0.0], [5.0, 6.5]]
    - [[5.0, 8.5], [5.0, 15.0]]
    - [[10.0, 0.0], [10.0, 6.5]]
    - [[10.0, 8.5], [10.0, 15.0]]
    - [[15.0, 0.0], [15.0, 6.5]]
    - [[15.0, 8.5], [15.0, 15.0]]
    - [[20.0, 0.0], [20.0, 6.5]]
    - [[20.0, 8.5], [20.0, 15.0]]
    - [[25.0, 0.0], [25.0, 6.5]]
    - [[25.0, 8.5], [25.0, 15.0]]
  objects:
    # room 1 (south, x 0.0-4.95)
    - {type: desk, center: [2.15, 0.4], size: [1.2, 0.7], height: 0.72}
    - {type: desk, center: [2.67, 3.32], size: [1.8, 0.9], height: 0.72, legs: true}
    # room 2 (south, x 5.05-9.95)
    - {type: desk, center: [8.97, 0.45], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [7.6, 3.51], size: [1.8, 0.9], height: 0.74, legs: true}
    # room 3 (south, x 10.05-14.95)
    - {type: desk, center: [12.7, 0.4], size: [1.2, 0.7], height: 0.72}
    - {type: desk, center: [10.5, 3.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: box, center: [10.4, 0.3], size: [0.6, 0.5], height: 1.9}
    # room 4 (south, x 15.05-19.95)
    - {type: desk, center: [17.83, 0.4], size: [1.2, 0.7], height: 0.75}
    - {type: desk, center: [17.58, 2.97], size: [1.8, 0.9], height: 0.72, legs: true}
    # room 5 (south, x 20.05-24.95)
    - {type: desk, center: [21.69, 0.4], size: [1.2, 0.7], height: 0.75}
    - {type: desk, center: [22.27, 3.07], size: [1.4, 0.8], height: 0.74, legs: true}
    # room 6 (south, x 25.05-30.0)
    - {type: desk, center: [27.56, 0.4], size: [1.4, 0.7], height: 0.72}
    - {type: desk, center: [25.45, 3.8], size: [1.4, 0.7], height: 0.75, yaw_deg: 90}
    - {type: box, center: [25.4, 0.3], size: [0.6, 0.5], height: 1.9}
    # room 7 (north, x 0.0-4.95)
    - {type: desk, center: [2.53, 14.55], size: [1.6, 0.8], height: 0.72}
    - {type: desk, center: [2.41, 11.94], size: [1.8, 0.9], height: 0.72, legs: true}
    # room 8 (north, x 5.05-9.95)
    - {type: desk, center: [6.55, 14.6], size: [1.2, 0.7], height: 0.72}
    - {type: desk, center: [9.5, 11.71], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: box, center: [9.6, 14.7], size: [0.6, 0.5], height: 1.9}
    # room 9 (north, x 10.05-14.95)
    - {type: desk, center: [12.83, 14.6], size: [1.4, 0.7], height: 0.72}
    - {type: desk, center: [12.33, 11.64], size: [1.4, 0.8], height: 0.74, legs: true}
    # room 10 (north, x 15.05-19.95)
    - {type: desk, center: [19.06, 14.6], size: [1.2, 0.7], height: 0.75}
    - {type: desk, center: [17.48, 11.8], size: [1.6, 0.8], height: 0.72, legs: true}
    # room 11 (north, x 20.05-24.95)
    - {type: desk, center: [23.3, 14.55], size: [1.6, 0.8], height: 0.72}
    - {type: desk, center: [22.75, 11.96], size: [1.4, 0.8], height: 0.72, legs: true}
    # room 12 (north, x 25.05-30.0)
    - {type: desk, center: [28.42, 14.55], size: [1.6, 0.8], height: 0.72}
    - {type: desk, center: [25.5, 12.67], size: [1.6, 0.8], height: 0.72, yaw_deg: 90}
    - {type: box, center: [25.4, 14.7], size: [0.6, 0.5], height: 1.9}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 7.15, 0]}
  - {name: mav1, type: mav, pose: [1.0, 7.9, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [2.2, 7.15, 0]}
  - {name: mav2, type: mav, pose: [2.2, 7.9, 0], partner: ugv2}
  - {name: ugv3, type: ugv, pose: [3.4, 7.15, 0]}
  - {name: mav3, type: mav, pose: [3.4, 7.9, 0], partner: ugv3}
