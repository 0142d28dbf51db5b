# planner/: mapping (occupancy grid, elevated marks, aerial cloud), frontiers; allocation (IP, greedy),
# paths, the exploration loop (iteration, dispatch, team manager, run recorder) and its teams (METIS
# partitioning, distributed mode).
add_library(ugvmav_planner
  occupancy_grid.cpp
  frontiers.cpp
  elevated_map.cpp
  aerial_map.cpp
  mapping.cpp
  allocation.cpp
  allocation_ip.cpp
  distance_field.cpp
  clear_path.cpp
  planning.cpp
  planner_config.cpp
  iteration.cpp
  dispatch.cpp
  team_manager.cpp
  run_recorder.cpp
  exploration.cpp
  exploration_params.cpp
  camera_aerial_source.cpp
  teams.cpp
)
target_link_libraries(ugvmav_planner PUBLIC ugvmav_robots ugvmav_sensors ugvmav_world PRIVATE ugvmav_visual_mapping ugvmav_camera fmt::fmt yaml-cpp ugvmav_pcl ugvmav_opencv ugvmav_glpk ugvmav_metis)
ugvmav_target_defaults(ugvmav_planner)

# The paper's Section V: monocular aerial mapping on rendered camera frames (OpenCV).
add_library(ugvmav_visual_mapping
  monocular_mapping.cpp
  map_fusion.cpp
  camera_mapping.cpp
  online_camera_mapping.cpp
)
target_link_libraries(ugvmav_visual_mapping PUBLIC ugvmav_world PRIVATE ugvmav_opencv_vision ugvmav_ceres fmt::fmt)
ugvmav_target_defaults(ugvmav_visual_mapping)

# Scripted flights over a scene's desks through the camera-based mapping (`ugvmav fuse-desks`).
add_library(ugvmav_desk_fusion desk_fusion.cpp)
target_link_libraries(ugvmav_desk_fusion PUBLIC ugvmav_visual_mapping ugvmav_robots ugvmav_camera PRIVATE fmt::fmt)
ugvmav_target_defaults(ugvmav_desk_fusion)

if(BUILD_TESTING)
  ugvmav_add_unit_test(occupancy_grid_test ugvmav_planner)
  ugvmav_add_unit_test(monocular_mapping_test ugvmav_visual_mapping)
  ugvmav_add_unit_test(map_fusion_test ugvmav_visual_mapping)
  ugvmav_add_unit_test(desk_fusion_test ugvmav_desk_fusion)
  target_link_libraries(monocular_mapping_test PRIVATE ugvmav_render ugvmav_sensors)
  ugvmav_add_unit_test(frontiers_test ugvmav_planner)
  ugvmav_add_unit_test(elevated_map_test ugvmav_planner)
  ugvmav_add_unit_test(mapping_test ugvmav_planner)
  ugvmav_add_unit_test(allocation_test ugvmav_planner)
  ugvmav_add_unit_test(planning_test ugvmav_planner)
  ugvmav_add_unit_test(clear_path_test ugvmav_planner)
  ugvmav_add_unit_test(planner_config_test ugvmav_planner)
  ugvmav_add_unit_test(exploration_test ugvmav_planner)
  ugvmav_add_unit_test(teams_test ugvmav_planner)
  ugvmav_add_unit_test(run_recorder_test ugvmav_planner)
  ugvmav_add_unit_test(team_manager_test ugvmav_planner)
  ugvmav_add_unit_test(dispatch_test ugvmav_planner)
  ugvmav_add_unit_test(iteration_test ugvmav_planner)
  target_compile_definitions(exploration_test PRIVATE UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_definitions(elevated_map_test PRIVATE UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
