# One cell of paper.yaml on its second map: office_2, 2 UGV+MAV pairs, 30 close starts, the
# 1800 s limit, arms ip / greedy / distributed (the relaxed arm left out for time). Its runs have
# paper.yaml's run ids, so its folder can be merged into a paper.yaml study and skipped there
# with --resume. 30 starts x 3 arms = 90 runs.
name: paper_office_2
scenes: [../scenes/office_2.yaml]
max_sim_time: 1800
fleet_sizes: [2]
starts: close
start_configurations: 30
seeds: [1]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  distributed: {planner.allocator: ip, planner.constraints: full, planner.distributed: true}
