# A room with a desk in the open and a second desk at the end of a 0.7 m wide alcove: a UGV's
# LRF sees into the alcove from its mouth and a MAV's sonar passes over the desk there, but no
# MAV fits in (the planner keeps 0.38 m from walls), so its top stays unmapped and is listed as
# unreachable in the run's leftover.
name: alcove
seed: 5
world:
  size: [8.0, 5.0]
  walls:
    - [[5.95, 2.6], [5.95, 5.0]]
    - [[6.75, 2.6], [6.75, 5.0]]
  objects:
    - {type: desk, center: [2.5, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [6.35, 4.5], size: [0.6, 0.8], height: 0.75}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 4.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 4.7, 0], partner: ugv1}
