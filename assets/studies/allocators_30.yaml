# allocators.yaml's cells where issue 22 asks for at least 30 start configurations: office_1
# and office_rooms12 at 4 and 6 pairs. Starts 0-11 are allocators.yaml's runs (the same ids:
# copy them into this study's runs/ and run with --resume). 2 scenes x 2 fleet sizes x 30
# starts x 3 arms = 360 runs, 144 of them shared.
name: allocators_30
scenes:
  - ../scenes/office_1.yaml
  - ../scenes/office_rooms12.yaml
max_sim_time: 1800
fleet_sizes: [4, 6]
starts: close
start_configurations: 30
seeds: [1]
arms:
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  routes: {planner.allocator: routes, planner.constraints: full, planner.distributed: false}
