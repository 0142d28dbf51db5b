# world/: scene model (parse + validate), map_server import, static geometry, ground truth,
# Bullet physics world.
add_library(ugvmav_world
  scene.cpp
  map_image.cpp
  geometry.cpp
  ground_truth.cpp
  world.cpp
  atomic_file.cpp
)
target_include_directories(ugvmav_world PUBLIC ${PROJECT_SOURCE_DIR})
# Bullet is part of the world's interface for the layers above (robots add bodies to it).
target_link_libraries(ugvmav_world
  PUBLIC Eigen3::Eigen PkgConfig::BULLET
  PRIVATE yaml-cpp fmt::fmt ugvmav_opencv_images)
ugvmav_target_defaults(ugvmav_world)

if(BUILD_TESTING)
  ugvmav_add_unit_test(scene_test ugvmav_world)
  ugvmav_add_unit_test(map_image_test ugvmav_world)
  ugvmav_add_unit_test(ground_truth_test ugvmav_world)
  ugvmav_add_unit_test(world_test ugvmav_world)
endif()
