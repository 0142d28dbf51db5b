# world/: scene model (parse + validate), map_server import, static geometry, ground truth,
# Bullet physics world.
add_library(ugvmav_world
  scene.cpp
  scene_parser.cpp
  scene_sections.cpp
  settings.cpp
  map_image.cpp
  image_io.cpp
  geometry.cpp
  ground_truth.cpp
  world.cpp
  atomic_file.cpp
  triangle_mesh.cpp
  ray_caster.cpp
  bullet_ray_caster.cpp
  random.cpp
  numeric.cpp
  camera_intrinsics.cpp
  thread_pool.cpp
)
# Embree 3 is the fast ray-casting backend where it is installed (x86-64 Debian: libembree-dev).
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_sources(ugvmav_world PRIVATE embree_ray_caster.cpp)
  target_compile_definitions(ugvmav_world PRIVATE UGVMAV_HAVE_EMBREE)
  target_link_libraries(ugvmav_world PRIVATE embree)
  message(STATUS "ugvmav: Embree ${embree_VERSION} ray casting enabled")
else()
  message(STATUS "ugvmav: Embree 3 not found: ray casting uses the Bullet backend only")
endif()
target_include_directories(ugvmav_world PUBLIC ${PROJECT_SOURCE_DIR})
# Bullet is part of the world's interface for the layers above (robots add bodies to it).
target_link_libraries(ugvmav_world
  PUBLIC Eigen3::Eigen PkgConfig::BULLET
  PRIVATE yaml-cpp fmt::fmt PNG::PNG ZLIB::ZLIB)
ugvmav_target_defaults(ugvmav_world)

# The offscreen renderer: EGL + OpenGL 3.3 core (glvnd's libEGL and libOpenGL, whose entry points
# cover every core function, so no loader is needed). Its own library, so that only what renders
# links GL.
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
add_library(ugvmav_render
  renderer.cpp
  egl_context.cpp
  render_scene.cpp
  textures.cpp
)
target_link_libraries(ugvmav_render
  PUBLIC ugvmav_world
  PRIVATE OpenGL::EGL OpenGL::OpenGL fmt::fmt ugvmav_opencv_aruco)
ugvmav_target_defaults(ugvmav_render)

if(BUILD_TESTING)
  ugvmav_add_unit_test(scene_test ugvmav_world)
  ugvmav_add_unit_test(settings_test ugvmav_world)
  ugvmav_add_unit_test(map_image_test ugvmav_world)
  ugvmav_add_unit_test(image_io_test ugvmav_world)
  target_link_libraries(image_io_test PRIVATE ugvmav_opencv_codecs)
  ugvmav_add_unit_test(ground_truth_test ugvmav_world)
  ugvmav_add_unit_test(world_test ugvmav_world)
  ugvmav_add_unit_test(ray_caster_test ugvmav_world)
  ugvmav_add_unit_test(random_test ugvmav_world)
  ugvmav_add_unit_test(thread_pool_test ugvmav_world)
  ugvmav_add_unit_test(atomic_file_test ugvmav_world)
  ugvmav_add_unit_test(geometry_test ugvmav_world)
  ugvmav_add_unit_test(textures_test ugvmav_render)
  ugvmav_add_unit_test(renderer_test ugvmav_render)
endif()
