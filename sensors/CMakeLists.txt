# sensors/: LRF, sonar ring, downward depth, marker tracker, noise models; each a const
# function of world geometry (a RayCaster), its pose and its own random stream.
add_library(ugvmav_sensors
  noise.cpp
  lrf.cpp
  sonar.cpp
  depth.cpp
  marker_tracker.cpp
  sensor_config.cpp
  camera.cpp
)
target_link_libraries(ugvmav_sensors PUBLIC ugvmav_world ugvmav_render PRIVATE yaml-cpp fmt::fmt)
ugvmav_target_defaults(ugvmav_sensors)

if(BUILD_TESTING)
  ugvmav_add_unit_test(lrf_test ugvmav_sensors)
  ugvmav_add_unit_test(sonar_test ugvmav_sensors)
  ugvmav_add_unit_test(depth_test ugvmav_sensors)
  ugvmav_add_unit_test(marker_tracker_test ugvmav_sensors)
  ugvmav_add_unit_test(sensor_config_test ugvmav_sensors)
  ugvmav_add_unit_test(camera_test ugvmav_sensors)
endif()
