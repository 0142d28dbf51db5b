cmake_minimum_required(VERSION 3.25)
project(ugvmav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Compiler cache (tools/install-deps installs ccache): rebuilds of unchanged files in another
# clone or build folder of this machine are cache hits.
find_program(UGVMAV_CCACHE ccache)
if(UGVMAV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${UGVMAV_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(UgvmavTarget)
include(UgvmavDependencies)

enable_testing()
include(CTest)

# Layers, each linking only the layers below it:
#   world <- sensors <- robots <- planner <- tools
add_subdirectory(world)
add_subdirectory(sensors)
add_subdirectory(robots)
add_subdirectory(planner)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
