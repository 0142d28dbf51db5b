# Issue 19's judge: do robots that keep clear of everything, runs that finish and a right
# elevated map hold over the shipped offices, the Explore-Bench map and a generated many-room
# office (office_rooms12: 12 rooms off a corridor, 24 desks, 8 of them tables on legs; made by
# tools/make-office-scene)? 2 and 4 UGV+MAV pairs deployed close together (within 3 m of the
# scene's first UGV), 6 start configurations per cell, one seed, the 1800 s limit, the IP
# against the greedy allocator. Goals (docs/results.md): no UGV contact with static geometry,
# contacts of any kind <= 1 per run on average and none in >= 90 % of runs, >= 95 % of runs
# `completed` (explored: coverage of F >= 0.99; stop_reason `exhausted` when a team runs out of
# candidates below it) with coverage of A >= 0.95, median elevated_precision >= 0.98 and
# elevated_recall >= 0.95. 5 scenes x 2 fleet sizes x 6 starts x 2 arms = 120 runs.
name: fidelity
scenes:
  - ../scenes/office_1.yaml
  - ../scenes/office_2.yaml
  - ../scenes/office_3.yaml
  - ../scenes/eb_room_with_corner.yaml
  - ../scenes/office_rooms12.yaml
max_sim_time: 1800
fleet_sizes: [2, 4]
starts: close
start_configurations: 6
seeds: [1]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
