# tools/ros/: the ROS 1 bridge, ugvmav_ros (built only where ROS 1 is found; the only place in the
# project with ROS types).
add_executable(ugvmav_ros main.cpp bridge.cpp)
target_link_libraries(ugvmav_ros PRIVATE ugvmav_cli PkgConfig::ROS1)
ugvmav_target_defaults(ugvmav_ros)
# Beside `ugvmav`, where `ugvmav ros` starts it.
set_target_properties(ugvmav_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)

if(BUILD_TESTING)
  # Its own roscore on a free loopback port, the bridge on office_1 for a few simulated seconds.
  add_test(NAME ros_bridge_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros_bridge_test.py
                   $<TARGET_FILE:ugvmav_ros> ${PROJECT_SOURCE_DIR}/assets/scenes/office_1.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_bridge_test)
  set_tests_properties(ros_bridge_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # Hardware in the loop (the test plays a real UGV in a hall of baffled bays; bad messages,
  # lost and back) and a restart of the master mid-run.
  add_test(NAME ros_hil_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros_hil_test.py
                   $<TARGET_FILE:ugvmav_ros> ${PROJECT_SOURCE_DIR}/tests/scenes/hil_room.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_hil_test)
  set_tests_properties(ros_hil_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # A real MAV with a real UGV (the test plays both: drifting odometry fixed by the UGV's marker
  # detections, sonar and depth frames mapped, bad messages counted).
  add_test(NAME ros_hil_mav_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros_hil_mav_test.py
                   $<TARGET_FILE:ugvmav_ros> ${PROJECT_SOURCE_DIR}/tests/scenes/hil_room.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_hil_mav_test)
  set_tests_properties(ros_hil_mav_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # `ugvmav ros` hands its arguments to the bridge.
  add_test(NAME ros_command_test COMMAND ugvmav ros --help)
  set_tests_properties(ros_command_test PROPERTIES PASS_REGULAR_EXPRESSION "publishing the clock")
  # `ugvmav bench ros` on a short run: its own roscore, the bridge against `ugvmav run`; fails
  # when their trajectories differ.
  add_test(NAME bench_ros_test COMMAND ugvmav bench ros ${PROJECT_SOURCE_DIR}/assets/scenes/office_1.yaml
                                       --max-sim-time 10)
  set_tests_properties(bench_ros_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                       PASS_REGULAR_EXPRESSION "trajectories identical")
endif()
