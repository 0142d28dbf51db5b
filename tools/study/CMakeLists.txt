# tools/study/: studies of many runs (the statistics of paired comparisons, for now).
add_library(ugvmav_study statistics.cpp)
target_link_libraries(ugvmav_study PUBLIC ugvmav_world)
ugvmav_target_defaults(ugvmav_study)

if(BUILD_TESTING)
  ugvmav_add_unit_test(statistics_test ugvmav_study)
endif()
