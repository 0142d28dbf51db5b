# tools/: the `ugvmav` command line (bootstrap scripts live beside it).
add_executable(ugvmav
  cli/main.cpp
  cli/scene_summary.cpp
  cli/topdown.cpp
)
target_link_libraries(ugvmav PRIVATE ugvmav_planner ugvmav_world CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                                     ugvmav_opencv_images)
ugvmav_target_defaults(ugvmav)
