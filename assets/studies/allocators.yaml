# Issue 22's judge: does the routes allocator (the paper's program over 1-3-target routes,
# docs/formulation.md) explore faster than the greedy incremental baseline without more distance
# per agent, and without a worse map? The shipped offices, the Explore-Bench room and the
# generated many-room office (office_rooms12), 2, 4 and 6 UGV+MAV pairs from close starts, 12
# start configurations per cell, one seed, the 1800 s limit. Arms: greedy (the reference), the
# paper's IP, routes, routes with commitment (a route continuing the previous one is worth 25 %
# more), and greedy without the minimum-distance rule (the paper's incremental method may have
# had none). allocators_30.yaml adds starts 12-29 where the issue asks for 30
# (office_1 and office_rooms12 at 4 and 6 pairs); its first 12 starts are these runs (same ids).
# Tuning: the routes' defaults were chosen on office_2 at 4 pairs, starts 0-9 (the pilot in
# docs/results.md), so that cell is not a test of them. 5 scenes x 3 fleet sizes x 12 starts x
# 5 arms = 900 runs.
name: allocators
scenes:
  - ../scenes/office_1.yaml
  - ../scenes/office_2.yaml
  - ../scenes/office_3.yaml
  - ../scenes/eb_room_with_corner.yaml
  - ../scenes/office_rooms12.yaml
max_sim_time: 1800
fleet_sizes: [2, 4, 6]
starts: close
start_configurations: 12
seeds: [1]
arms:
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  routes: {planner.allocator: routes, planner.constraints: full, planner.distributed: false}
  routes_committed: {planner.allocator: routes, planner.routes.commitment: 0.25, planner.constraints: full, planner.distributed: false}
  greedy_unspaced: {planner.allocator: greedy, planner.greedy_spacing: false, planner.constraints: full, planner.distributed: false}
