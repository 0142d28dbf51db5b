# The paper's protocol (Fig. 4 and 5): the three office scenes, 2-6 UGV+MAV pairs deployed
# close together (within 3 m of the scene's first UGV, as from one door), 30 start
# configurations per cell, one seed. Each arm changes one thing against the reference `ip`:
# the greedy incremental allocator, the constraints relaxed, distributed (METIS teams); and
# greedy_relaxed, the incremental allocator with the constraints relaxed (the paper's Fig. 4i
# compares it with `relaxed`).
# 3 scenes x 5 fleet sizes x 30 starts x 5 arms = 2250 runs (docs/results.md: ~50 core-hours).
name: paper
scenes: [../scenes/office_1.yaml, ../scenes/office_2.yaml, ../scenes/office_3.yaml]
max_sim_time: 1800
fleet_sizes: [2, 3, 4, 5, 6]
starts: close
start_configurations: 30
seeds: [1]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  relaxed: {planner.allocator: ip, planner.constraints: relaxed, planner.distributed: false}
  distributed: {planner.allocator: ip, planner.constraints: full, planner.distributed: true}
  greedy_relaxed: {planner.allocator: greedy, planner.constraints: relaxed, planner.distributed: false}
