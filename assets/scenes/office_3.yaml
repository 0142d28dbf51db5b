# Office 3 (in the spirit of the paper's Map3): a long corridor with five rooms on its south
# side and, to the north, a large open-plan office with pillars, a cafeteria and a library with
# tall shelves. 40 m x 24 m, four UGV+MAV pairs.
name: office_3
seed: 3
world:
  size: [40.0, 24.0]
  walls:
    # corridor (y 10-12), south side: doors at x 3.0-4.2, 11.0-12.2, 19.0-20.2, 27.0-28.2, 35.0-36.2
    - [[0.0, 10.0], [3.0, 10.0]]
    - [[4.2, 10.0], [11.0, 10.0]]
    - [[12.2, 10.0], [19.0, 10.0]]
    - [[20.2, 10.0], [27.0, 10.0]]
    - [[28.2, 10.0], [35.0, 10.0]]
    - [[36.2, 10.0], [40.0, 10.0]]
    # north side: wide openings at x 5-7 and 16-18, doors at 27.0-28.2 and 35.0-36.2
    - [[0.0, 12.0], [5.0, 12.0]]
    - [[7.0, 12.0], [16.0, 12.0]]
    - [[18.0, 12.0], [27.0, 12.0]]
    - [[28.2, 12.0], [35.0, 12.0]]
    - [[36.2, 12.0], [40.0, 12.0]]
    # room dividers
    - [[8.0, 0.0], [8.0, 10.0]]
    - [[16.0, 0.0], [16.0, 10.0]]
    - [[24.0, 0.0], [24.0, 10.0]]
    - [[32.0, 0.0], [32.0, 10.0]]
    - [[24.0, 12.0], [24.0, 24.0]]
    - [[32.0, 12.0], [32.0, 24.0]]
  objects:
    # office (0-8 x 0-10)
    - {type: desk, center: [2.0, 2.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.8, 2.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [2.0, 6.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.8, 6.0], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [7.6, 1.0], size: [0.6, 1.2], height: 1.9}
    # meeting room (8-16 x 0-10)
    - {type: desk, center: [12.0, 5.0], size: [3.2, 1.4], height: 0.74, legs: true}
    - {type: box, center: [15.6, 5.0], size: [0.5, 2.0], height: 1.1}     # sideboard, too high to map
    # lab (16-24 x 0-10)
    - {type: desk, center: [20.0, 2.5], size: [4.0, 0.9], height: 0.9}
    - {type: desk, center: [20.0, 6.5], size: [4.0, 0.9], height: 0.9}
    - {type: cylinder, center: [17.0, 9.0], radius: 0.25, height: 0.9}
    # office (24-32 x 0-10)
    - {type: desk, center: [26.0, 4.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: desk, center: [28.0, 4.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: desk, center: [30.0, 4.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: desk, center: [28.0, 8.0], size: [1.2, 0.7], height: 0.72, legs: true}
    # storage (32-40 x 0-10)
    - {type: box, center: [34.0, 2.0], size: [1.0, 1.0], height: 0.8}
    - {type: box, center: [36.0, 2.0], size: [1.0, 1.0], height: 1.3}
    - {type: box, center: [39.6, 5.0], size: [0.6, 3.0], height: 1.9}
    - {type: desk, center: [35.0, 6.5], size: [1.4, 0.8], height: 0.72, legs: true}
    # open-plan office (0-24 x 12-24): three rows of desk pairs, pillars between
    - {type: desk, center: [2.5, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [8.5, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [10.3, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [14.5, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [16.3, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [20.5, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [22.3, 15.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [2.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [8.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [10.3, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [14.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [16.3, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [20.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [22.3, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [2.5, 21.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 21.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [8.5, 21.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [10.3, 21.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [14.5, 21.0], size: [1.6, 0.8], height: 0.75, legs: true}
    - {type: desk, center: [16.3, 21.0], size: [1.6, 0.8], height: 0.75, legs: true}
    - {type: cylinder, center: [6.4, 18.0], radius: 0.3, height: 2.5}
    - {type: cylinder, center: [12.4, 18.0], radius: 0.3, height: 2.5}
    - {type: cylinder, center: [18.4, 18.0], radius: 0.3, height: 2.5}
    # cafeteria (24-32 x 12-24)
    - {type: desk, center: [26.0, 16.0], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: desk, center: [29.0, 16.0], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: desk, center: [26.0, 20.0], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: desk, center: [29.0, 20.0], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: box, center: [31.6, 18.0], size: [0.6, 4.0], height: 0.9}    # counter
    # library (32-40 x 12-24): tall shelves, a reading table
    - {type: box, center: [34.0, 18.5], size: [0.4, 3.0], height: 1.9}
    - {type: box, center: [36.0, 18.5], size: [0.4, 3.0], height: 1.9}
    - {type: box, center: [38.0, 18.5], size: [0.4, 3.0], height: 1.9}
    - {type: desk, center: [36.0, 14.5], size: [2.0, 1.0], height: 0.74, legs: true}
    - {type: desk, center: [36.0, 22.6], size: [1.6, 0.8], height: 0.75}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 10.7, 0]}
  - {name: mav1, type: mav, pose: [1.0, 11.4, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [2.2, 10.7, 0]}
  - {name: mav2, type: mav, pose: [2.2, 11.4, 0], partner: ugv2}
  - {name: ugv3, type: ugv, pose: [3.4, 10.7, 0]}
  - {name: mav3, type: mav, pose: [3.4, 11.4, 0], partner: ugv3}
  - {name: ugv4, type: ugv, pose: [4.6, 10.7, 0]}
  - {name: mav4, type: mav, pose: [4.6, 11.4, 0], partner: ugv4}
