# tools/: the `ugvmav` command line (bootstrap scripts live beside it).
add_subdirectory(study)
# The commands, a library of their own so that the ROS bridge (ros/) builds its front end on them.
add_library(ugvmav_cli STATIC
  cli/check_command.cpp
  cli/cli_common.cpp
  cli/scene_summary.cpp
  cli/topdown.cpp
  cli/sense_command.cpp
  cli/markers_command.cpp
  cli/fuse_command.cpp
  cli/fuse_desks_command.cpp
  cli/bench_command.cpp
  cli/drive_command.cpp
  cli/map_command.cpp
  cli/bench_mapping.cpp
  cli/bench_workloads.cpp
  cli/bench_allocate.cpp
  cli/instance_json.cpp
  cli/allocate_command.cpp
  cli/run_command.cpp
  cli/run_outputs.cpp
  cli/bench_run.cpp
  cli/camera_output.cpp
  cli/render_command.cpp
  cli/bench_render.cpp
  cli/study_command.cpp
  cli/stop_signal.cpp
  cli/bench_study.cpp
  cli/bench_startup.cpp
  cli/keys_command.cpp
  cli/video_writer.cpp
  cli/ros_command.cpp
)
target_link_libraries(ugvmav_cli PUBLIC ugvmav_study ugvmav_planner ugvmav_robots ugvmav_vision ugvmav_visual_mapping ugvmav_desk_fusion ugvmav_camera ugvmav_sensors ugvmav_world CLI11::CLI11 fmt::fmt
                                        nlohmann_json::nlohmann_json ugvmav_opencv Threads::Threads
                                        ${CMAKE_DL_LIBS})
target_compile_definitions(ugvmav_cli PRIVATE
  UGVMAV_DEFAULT_BENCH_SCENE="${PROJECT_SOURCE_DIR}/assets/scenes/office_3.yaml"
  UGVMAV_SCENE_DIR="${PROJECT_SOURCE_DIR}/assets/scenes"
  UGVMAV_VIDEO_PLUGIN="$<TARGET_FILE:ugvmav_video>"
  UGVMAV_ROS_BENCH_SCRIPT="${PROJECT_SOURCE_DIR}/tools/ros/bench_ros.py"
  UGVMAV_ROS_BRIDGE="$<$<BOOL:${UGVMAV_HAVE_ROS}>:$<TARGET_FILE_DIR:ugvmav>/ugvmav_ros>")
ugvmav_target_defaults(ugvmav_cli)
add_executable(ugvmav cli/main.cpp)
target_link_libraries(ugvmav PRIVATE ugvmav_cli)
ugvmav_target_defaults(ugvmav)
# The video plugin (OpenCV's video I/O), loaded by `ugvmav` only when it writes a video; built
# beside the executable, where it is looked for first.
add_library(ugvmav_video MODULE cli/video_plugin.cpp)
target_link_libraries(ugvmav_video PRIVATE ugvmav_opencv_video)
set_target_properties(ugvmav_video PROPERTIES CXX_VISIBILITY_PRESET hidden)
ugvmav_target_defaults(ugvmav_video)
add_dependencies(ugvmav ugvmav_video)

if(UGVMAV_HAVE_ROS)
  add_subdirectory(ros)
  add_dependencies(ugvmav ugvmav_ros)  # `ugvmav ros` starts it
endif()

if(BUILD_TESTING)
  # Unit test of the commands' shared pieces (scene loading with --set overrides, ...).
  add_executable(cli_common_test cli/cli_common_test.cpp cli/cli_common.cpp)
  target_link_libraries(cli_common_test PRIVATE ugvmav_planner ugvmav_robots ugvmav_sensors
                                                ugvmav_world fmt::fmt ugvmav_test_main)
  target_compile_definitions(cli_common_test PRIVATE UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ugvmav_target_defaults(cli_common_test)
  catch_discover_tests(cli_common_test TEST_PREFIX "cli_common_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

  # Unit test of the stop request shared by `ugvmav run` and `ugvmav study`.
  add_executable(stop_signal_test cli/stop_signal_test.cpp cli/stop_signal.cpp)
  target_link_libraries(stop_signal_test PRIVATE ugvmav_test_main)
  target_include_directories(stop_signal_test PRIVATE ${PROJECT_SOURCE_DIR})
  ugvmav_target_defaults(stop_signal_test)
  catch_discover_tests(stop_signal_test TEST_PREFIX "stop_signal_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
