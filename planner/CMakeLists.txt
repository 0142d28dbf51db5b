# planner/: mapping, frontiers, allocation, teams, exploration loop (issues 5-8 fill it).
# Until then the layer is an interface target that passes the layers below on.
add_library(ugvmav_planner INTERFACE)
target_link_libraries(ugvmav_planner INTERFACE ugvmav_robots)
