# sensors/: LRF, sonar, downward depth, marker tracker, camera; noise models (issue 3 fills it).
# Until then the layer is an interface target that passes the world layer on.
add_library(ugvmav_sensors INTERFACE)
target_link_libraries(ugvmav_sensors INTERFACE ugvmav_world)
