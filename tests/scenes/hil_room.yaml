# A 30 m x 3.2 m hall cut into five bays by baffle walls (1.2 m gaps, alternating sides), for the
# ROS bridge's hardware-in-the-loop test (tools/ros/ros_bridge_test.py): ugv1 is the "real"
# robot the test plays (its scans cast by the test against these walls, its Kinect's detections
# of mav2, the simulated MAV it leads, from mav2's ground truth) in the last bay, ugv2 and mav1 a
# simulated pair in the first; no bay is seen whole from the next.
name: hil_room
seed: 3
world:
  size: [30.0, 3.2]
  walls:
    - [[6.0, 0.0], [6.0, 2.0]]
    - [[12.0, 1.2], [12.0, 3.2]]
    - [[18.0, 0.0], [18.0, 2.0]]
    - [[24.0, 1.2], [24.0, 3.2]]
robots:
  - {name: ugv1, type: ugv, pose: [27.0, 1.6, 180]}
  - {name: mav2, type: mav, pose: [27.0, 2.4, 180], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [1.0, 1.2, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.2, 0], partner: ugv2}
