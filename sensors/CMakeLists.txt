# sensors/: LRF, sonar ring, downward depth, marker tracker, noise models; each a const
# function of world geometry (a RayCaster), its pose and its own random stream.
add_library(ugvmav_sensors
  noise.cpp
  lrf.cpp
  sonar.cpp
  depth.cpp
  marker_tracker.cpp
  sensor_config.cpp
  camera_params.cpp
)
target_link_libraries(ugvmav_sensors PUBLIC ugvmav_world PRIVATE yaml-cpp fmt::fmt)
ugvmav_target_defaults(ugvmav_sensors)

# The cameras that render (sensors::Camera through world::Renderer): their own library, so that
# only what renders links EGL and OpenGL; their model and set-up (camera_params) are in
# ugvmav_sensors.
add_library(ugvmav_camera
  camera.cpp
)
target_link_libraries(ugvmav_camera PUBLIC ugvmav_sensors ugvmav_render)
ugvmav_target_defaults(ugvmav_camera)

# The vision marker tracker (OpenCV's ArUco detector and solvePnP on rendered Kinect frames).
add_library(ugvmav_vision
  vision_marker_tracker.cpp
  marker_comparison.cpp
)
target_link_libraries(ugvmav_vision PUBLIC ugvmav_camera PRIVATE ugvmav_opencv_aruco fmt::fmt)
ugvmav_target_defaults(ugvmav_vision)

if(BUILD_TESTING)
  ugvmav_add_unit_test(lrf_test ugvmav_sensors)
  ugvmav_add_unit_test(sonar_test ugvmav_sensors)
  ugvmav_add_unit_test(depth_test ugvmav_sensors)
  ugvmav_add_unit_test(marker_tracker_test ugvmav_sensors)
  ugvmav_add_unit_test(sensor_config_test ugvmav_sensors)
  ugvmav_add_unit_test(camera_test ugvmav_camera)
  ugvmav_add_unit_test(vision_marker_tracker_test ugvmav_vision)
endif()
