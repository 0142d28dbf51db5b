# A subset of paper.yaml that finishes in under 20 minutes on a 2-core machine (docs/results.md):
# office_1, 2 and 4 UGV+MAV pairs from close starts, 12 start configurations per cell, runs cut
# at 600 s of simulation; IP against the greedy allocator and against relaxed constraints.
# 2 fleet sizes x 12 starts x 3 arms = 72 runs. Too few starts to settle a few-percent effect:
# report.md says how many pairs a difference of the observed size would need.
name: paper_quick
scenes: [../scenes/office_1.yaml]
max_sim_time: 600
fleet_sizes: [2, 4]
starts: close
start_configurations: 12
seeds: [1]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  relaxed: {planner.allocator: ip, planner.constraints: relaxed, planner.distributed: false}
