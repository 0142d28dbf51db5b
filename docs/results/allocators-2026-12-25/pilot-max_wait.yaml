name: pilot_max_wait
scenes: [/work/main/assets/scenes/office_2.yaml]
max_sim_time: 1800
fleet_sizes: [4]
starts: close
start_configurations: 10
seeds: [1]
arms:
  routes_w15: {planner.allocator: routes, planner.max_wait: 15, planner.constraints: full, planner.distributed: false}
  routes_w45: {planner.allocator: routes, planner.max_wait: 45, planner.constraints: full, planner.distributed: false}
