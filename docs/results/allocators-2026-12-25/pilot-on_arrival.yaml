name: pilot_on_arrival
scenes: [/work/main/assets/scenes/office_2.yaml]
max_sim_time: 1800
fleet_sizes: [4]
starts: close
start_configurations: 10
seeds: [1]
arms:
  greedy_oa: {planner.allocator: greedy, planner.replan: on_arrival, planner.constraints: full, planner.distributed: false}
  routes_oa: {planner.allocator: routes, planner.replan: on_arrival, planner.constraints: full, planner.distributed: false}
  routes_oa_c: {planner.allocator: routes, planner.replan: on_arrival, planner.routes.commitment: 0.25, planner.constraints: full, planner.distributed: false}
