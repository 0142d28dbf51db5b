# Third-party libraries, all from Debian 12 packages (tools/install-deps installs them).

find_package(PkgConfig REQUIRED)
# Bullet's pkg-config file carries its compile definitions (precision), so use it.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(Threads REQUIRED)

# OpenCV: the core and imgproc modules (drawing, morphology, contours). Debian splits OpenCV into
# small -dev packages; the CMake config file comes only with the full libopencv-dev.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
endforeach()
add_library(ugvmav_opencv INTERFACE)
target_include_directories(ugvmav_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(ugvmav_opencv INTERFACE ${OPENCV_core_LIBRARY} ${OPENCV_imgproc_LIBRARY})
# OpenCV's image codecs (~140 shared libraries through GDAL): only tests that compare the
# project's PNG/Netpbm code with OpenCV's link them; the program uses libpng (world/image_io).
add_library(ugvmav_opencv_codecs INTERFACE)
target_link_libraries(ugvmav_opencv_codecs INTERFACE ugvmav_opencv ${OPENCV_imgcodecs_LIBRARY})
# Videos (cv::VideoWriter's built-in MJPG AVI writer; ~240 shared libraries): linked only into
# the video plugin that `ugvmav` loads when it writes a video (tools/cli/video_writer.cpp).
add_library(ugvmav_opencv_video INTERFACE)
target_link_libraries(ugvmav_opencv_video INTERFACE ugvmav_opencv ${OPENCV_videoio_LIBRARY})

# ArUco markers (OpenCV contrib's aruco module, with calib3d for solvePnP): the markers' bits
# (world/textures.cpp) and the vision marker tracker (sensors/vision_marker_tracker.cpp).
foreach(module aruco calib3d features2d)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
endforeach()
add_library(ugvmav_opencv_aruco INTERFACE)
target_link_libraries(ugvmav_opencv_aruco INTERFACE ugvmav_opencv ${OPENCV_aruco_LIBRARY}
                                                    ${OPENCV_calib3d_LIBRARY})
# Monocular mapping (ORB features, two-view geometry, PnP): planner/monocular_mapping.cpp.
add_library(ugvmav_opencv_vision INTERFACE)
target_link_libraries(ugvmav_opencv_vision INTERFACE ugvmav_opencv ${OPENCV_features2d_LIBRARY}
                                                     ${OPENCV_calib3d_LIBRARY})

# libpng (PNG files) and zlib (its compression settings).
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)

# PCL (aerial point cloud). Its config always loads VTK, whose targets name MPI::MPI_C; Debian's
# libpcl-dev does not pull MPI in, so stand in an empty target when MPI is absent.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters segmentation io)
add_library(ugvmav_pcl INTERFACE)
target_include_directories(ugvmav_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
# Only pcl_common is linked: the templates used (voxel grid, k-d tree search, Euclidean
# clustering, the PCD header) are compiled from PCL's headers (PCL_NO_PRECOMPILE in the file that
# uses them), so that neither pcl_segmentation/pcl_features (~50 ms of start-up relocations) nor
# pcl_io (VTK: ~70 shared libraries) is loaded.
# FLANN (PCL's k-d tree) is header-only but for its index serialization, which needs lz4.
find_library(LZ4_LIBRARY lz4 REQUIRED)
target_link_libraries(ugvmav_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${LZ4_LIBRARY})
target_compile_definitions(ugvmav_pcl INTERFACE ${PCL_DEFINITIONS} PCL_NO_PRECOMPILE)

# GLPK (the allocation's integer program): no CMake config in Debian.
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
add_library(ugvmav_glpk INTERFACE)
target_include_directories(ugvmav_glpk SYSTEM INTERFACE ${GLPK_INCLUDE_DIR})
target_link_libraries(ugvmav_glpk INTERFACE ${GLPK_LIBRARY})

# METIS 5 (graph partitioning into teams): no CMake config in Debian; 32-bit idx_t there.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
add_library(ugvmav_metis INTERFACE)
target_include_directories(ugvmav_metis SYSTEM INTERFACE ${METIS_INCLUDE_DIR})
target_link_libraries(ugvmav_metis INTERFACE ${METIS_LIBRARY})

# Ceres Solver (the monocular mapper's local bundle adjustment).
find_package(Ceres 2 REQUIRED)
add_library(ugvmav_ceres INTERFACE)
target_link_libraries(ugvmav_ceres INTERFACE Ceres::ceres)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
endif()

# ROS 1 (Debian 12's own roscpp and message packages, through pkg-config: no catkin): optional.
# Found, the ROS bridge `ugvmav_ros` (tools/ros/, the only place with ROS types) is built and
# tested; not found, the rest builds as before.
pkg_check_modules(ROS1 QUIET IMPORTED_TARGET roscpp std_msgs rosgraph_msgs sensor_msgs nav_msgs
                  geometry_msgs visualization_msgs tf2_msgs diagnostic_msgs)
if(ROS1_FOUND)
  set(UGVMAV_HAVE_ROS ON)
  message(STATUS "ROS 1 found (roscpp ${ROS1_roscpp_VERSION}): building the ROS bridge ugvmav_ros")
else()
  set(UGVMAV_HAVE_ROS OFF)
  message(STATUS "ROS 1 not found (roscpp and its message packages): the ROS bridge is not built")
endif()
