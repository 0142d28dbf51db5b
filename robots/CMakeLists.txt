# robots/: UGV and MAV bodies and their controllers in the Bullet world, MAV roles, pose drift,
# traffic, the fleet, and the reader of the scene's robot settings.
add_library(ugvmav_robots
  cylinder_body.cpp
  ugv.cpp
  path_follower.cpp
  drive.cpp
  mav.cpp
  fleet.cpp
  safety.cpp
  pose_estimate.cpp
  robot_config.cpp
)
target_link_libraries(ugvmav_robots PUBLIC ugvmav_sensors ugvmav_world PRIVATE ugvmav_vision fmt::fmt)
ugvmav_target_defaults(ugvmav_robots)

if(BUILD_TESTING)
  ugvmav_add_unit_test(ugv_test ugvmav_robots)
  ugvmav_add_unit_test(mav_test ugvmav_robots)
  ugvmav_add_unit_test(fleet_test ugvmav_robots)
  ugvmav_add_unit_test(safety_test ugvmav_robots)
  ugvmav_add_unit_test(encounter_test ugvmav_robots)
  ugvmav_add_unit_test(pose_estimate_test ugvmav_robots)
  ugvmav_add_unit_test(robot_config_test ugvmav_robots)
endif()
