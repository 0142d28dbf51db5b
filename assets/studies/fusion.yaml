# Issue 23's study: camera-based aerial mapping in a run (planner.aerial_source: camera, the
# paper's Section V: monocular mapping of each active MAV's down camera, Eq. 15's scale from the
# marker-fixed estimates, Eq. 13's placement) against the depth sensors, on office_1 with its own
# 3 pairs and the IP allocator, the 1800 s limit. One-at-a-time sweeps of the marker tracker's
# position noise (its d² term, m/m²; default 0.0026) and the down camera's pixel noise (8-bit
# levels; default 2); the depth arm is the paired control (the camera's noise does not touch
# it). 5 cells x 2 arms x 2 seeds = 20 runs; a camera run renders every active MAV's frames
# (about 5x real time on a 2-core VM against 30x for depth).
name: fusion
scenes: [../scenes/office_1.yaml]
max_sim_time: 1800
sweeps:
  - sensors.marker.noise.position_stddev_per_m2: [0, 0.0026, 0.01]
  - sensors.camera_down.noise.pixel_stddev: [0, 2, 6]
arms:
  depth: {planner.aerial_source: depth}
  camera: {planner.aerial_source: camera}
seeds: [1, 2]
