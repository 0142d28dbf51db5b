# robots/: UGV and MAV bodies and controllers, agents (issue 4 fills it).
# Until then the layer is an interface target that passes the layers below on.
add_library(ugvmav_robots INTERFACE)
target_link_libraries(ugvmav_robots INTERFACE ugvmav_sensors)
