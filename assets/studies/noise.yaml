# Sensor-noise study on office_1 with its own robots and the IP allocator: each sweep varies one
# noise parameter from off to well above its default (the others stay at their defaults), and
# MAV pose drift is switched off and on. 18 settings x 3 seeds = 54 runs, cut at 600 s of
# simulation (office_1 completes in about 600 s with its defaults).
#   LRF range noise sigma, m (default 0.01)      sonar range noise sigma, m (default 0.02)
#   depth (Kinect) axial noise scale (default 1) marker position noise sigma's constant part, m
#   (default 0.001, plus 0.0026 m/m² times the squared distance; 0.005 was the default until
#   2026-12-25)
name: noise
scenes: [../scenes/office_1.yaml]
max_sim_time: 600
grid:
  planner.allocator: [ip]
sweeps:
  - sensors.lrf.noise.stddev: [0, 0.01, 0.03, 0.1]
  - sensors.sonar.noise.stddev: [0, 0.02, 0.05, 0.15]
  - sensors.depth.noise.scale: [0, 1, 3, 10]
  - sensors.marker.noise.position_stddev: [0, 0.005, 0.02, 0.05]
  - robots.mav.pose_drift: [false, true]
seeds: [1, 2, 3]
