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

# OpenCV: only the core, imgproc and imgcodecs modules are needed (Debian splits them into
# small -dev packages; the CMake config file comes only with the full libopencv-dev).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND OPENCV_IMAGE_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()
add_library(ugvmav_opencv_images INTERFACE)
target_include_directories(ugvmav_opencv_images SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(ugvmav_opencv_images INTERFACE ${OPENCV_IMAGE_LIBRARIES})
# Videos of a run's snapshots (cv::VideoWriter; its built-in MJPG AVI writer needs no codec).
find_library(OPENCV_videoio_LIBRARY opencv_videoio REQUIRED)
add_library(ugvmav_opencv_video INTERFACE)
target_link_libraries(ugvmav_opencv_video INTERFACE ugvmav_opencv_images ${OPENCV_videoio_LIBRARY})

# PCL (aerial point cloud). Its config always loads VTK, whose targets name MPI::MPI_C; Debian's
# libpcl-dev does not pull MPI in, so stand in an empty target when MPI is absent.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters segmentation io)
add_library(ugvmav_pcl INTERFACE)
target_include_directories(ugvmav_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
# Only the components used (PCL_LIBRARIES would link all of VTK too).
target_link_libraries(ugvmav_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES}
  ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${PCL_IO_LIBRARIES})
target_compile_definitions(ugvmav_pcl INTERFACE ${PCL_DEFINITIONS})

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

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
endif()
