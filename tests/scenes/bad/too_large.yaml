# Bad scene: a world whose planning grid would pass the memory cap.
# expect: 6: world: 1000 m x 500 m needs 200000000 planning cells at 0.05 m, above the cap of 67108864 cells (1 GiB
# expect-errors: 1
name: bad
world:
  size: [1000.0, 500.0]  # <-
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}
