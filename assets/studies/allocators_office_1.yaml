# IP against the greedy incremental allocator where paper_quick saw their largest difference
# (office_1, 4 UGV+MAV pairs: greedy 0.89x IP's distance per agent by 99% of F over 12 starts,
# p = 0.08, "pairs needed" 31): 36 close start configurations, runs cut at 600 s of
# simulation. Its runs have the same ids as paper_quick's for starts 0-11 (same scene,
# overrides, fleet size, start, seed and time limit), so those can be copied in and skipped
# with --resume. 36 starts x 2 arms = 72 runs.
name: allocators_office_1
scenes: [../scenes/office_1.yaml]
max_sim_time: 600
fleet_sizes: [4]
starts: close
start_configurations: 36
seeds: [1]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
