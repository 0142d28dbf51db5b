# Office 2 (in the spirit of the paper's Map2): a cross of corridors with eight rooms: two
# offices with desks in rows, a meeting room, a lab, a storage room, a cafeteria with tables on
# legs and an open-plan office with a pillar. 30 m x 20 m, two UGV+MAV pairs.
name: office_2
seed: 2
world:
  size: [30.0, 20.0]
  walls:
    # east-west corridor (y 9-11), south side: doors at x 3.0-4.2, 10.0-11.2, 26.0-27.2
    - [[0.0, 9.0], [3.0, 9.0]]
    - [[4.2, 9.0], [10.0, 9.0]]
    - [[11.2, 9.0], [14.0, 9.0]]
    - [[16.0, 9.0], [26.0, 9.0]]
    - [[27.2, 9.0], [30.0, 9.0]]
    # north side: doors at x 2.0-3.2, 11.0-12.2, 20.0-21.2
    - [[0.0, 11.0], [2.0, 11.0]]
    - [[3.2, 11.0], [11.0, 11.0]]
    - [[12.2, 11.0], [14.0, 11.0]]
    - [[16.0, 11.0], [20.0, 11.0]]
    - [[21.2, 11.0], [30.0, 11.0]]
    # north-south corridor (x 14-16): doors at y 2.0-3.2 (west), 4.0-5.2 (east),
    # 16.0-17.2 (west), 17.0-18.2 (east)
    - [[14.0, 0.0], [14.0, 2.0]]
    - [[14.0, 3.2], [14.0, 9.0]]
    - [[14.0, 11.0], [14.0, 16.0]]
    - [[14.0, 17.2], [14.0, 20.0]]
    - [[16.0, 0.0], [16.0, 4.0]]
    - [[16.0, 5.2], [16.0, 9.0]]
    - [[16.0, 11.0], [16.0, 17.0]]
    - [[16.0, 18.2], [16.0, 20.0]]
    # room dividers
    - [[7.0, 0.0], [7.0, 9.0]]
    - [[23.0, 0.0], [23.0, 9.0]]
    - [[16.0, 15.5], [30.0, 15.5]]
  objects:
    # office (0-7 x 0-9)
    - {type: desk, center: [1.8, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.6, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [1.8, 4.6], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [3.6, 4.6], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [1.8, 7.2], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [6.6, 0.4], size: [0.6, 0.6], height: 1.9}
    # meeting room (7-14 x 0-9)
    - {type: desk, center: [10.5, 4.5], size: [3.0, 1.4], height: 0.74, legs: true}
    - {type: box, center: [13.6, 6.0], size: [0.5, 2.0], height: 0.9}     # sideboard, mappable
    # open-plan office (0-14 x 11-20)
    - {type: desk, center: [2.5, 13.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 13.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [9.0, 13.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [10.8, 13.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [2.5, 15.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 15.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [9.0, 15.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [10.8, 15.5], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [2.5, 18.2], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [4.3, 18.2], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [9.0, 18.2], size: [1.6, 0.8], height: 0.75}
    - {type: cylinder, center: [6.7, 15.5], radius: 0.3, height: 2.5}   # pillar
    # lab (16-23 x 0-9)
    - {type: desk, center: [19.5, 2.0], size: [3.0, 0.9], height: 0.9}
    - {type: desk, center: [19.5, 6.5], size: [3.0, 0.9], height: 0.9}
    - {type: box, center: [22.6, 1.0], size: [0.6, 1.2], height: 1.9}
    # storage (23-30 x 0-9)
    - {type: box, center: [25.0, 2.0], size: [1.0, 1.0], height: 0.8}
    - {type: box, center: [27.0, 2.0], size: [1.0, 1.0], height: 1.3}     # too high to map
    - {type: box, center: [29.6, 4.5], size: [0.6, 2.0], height: 1.9}
    - {type: desk, center: [26.0, 6.2], size: [1.2, 0.7], height: 0.72, legs: true}
    # cafeteria (16-30 x 11-15.5)
    - {type: desk, center: [18.0, 13.3], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: desk, center: [23.0, 13.3], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: desk, center: [26.0, 13.3], size: [1.2, 0.8], height: 0.72, legs: true}
    - {type: cylinder, center: [29.5, 11.5], radius: 0.2, height: 0.6}
    # office (16-30 x 15.5-20)
    - {type: desk, center: [18.5, 18.0], size: [1.6, 0.8], height: 0.75, yaw_deg: 90}
    - {type: desk, center: [21.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [24.5, 18.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [27.5, 18.0], size: [1.6, 0.8], height: 0.75}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 9.7, 0]}
  - {name: mav1, type: mav, pose: [1.0, 10.4, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [2.2, 9.7, 0]}
  - {name: mav2, type: mav, pose: [2.2, 10.4, 0], partner: ugv2}
