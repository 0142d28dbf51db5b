# planner/: mapping (the occupancy grid and UGV frontiers so far), frontiers, allocation, teams, exploration loop
# (issues 5-8 fill it).
add_library(ugvmav_planner
  occupancy_grid.cpp
  frontiers.cpp
  elevated_map.cpp
)
target_link_libraries(ugvmav_planner PUBLIC ugvmav_robots ugvmav_sensors ugvmav_world PRIVATE fmt::fmt)
ugvmav_target_defaults(ugvmav_planner)

if(BUILD_TESTING)
  ugvmav_add_unit_test(occupancy_grid_test ugvmav_planner)
  ugvmav_add_unit_test(frontiers_test ugvmav_planner)
  ugvmav_add_unit_test(elevated_map_test ugvmav_planner)
endif()
