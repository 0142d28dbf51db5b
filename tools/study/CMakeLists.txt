# tools/study/: studies of many runs: plans (parsing, checks, expansion into runs with stable ids)
# and the statistics of paired comparisons.
add_library(ugvmav_study statistics.cpp plan.cpp)
target_link_libraries(ugvmav_study PUBLIC ugvmav_world PRIVATE yaml-cpp)
ugvmav_target_defaults(ugvmav_study)

if(BUILD_TESTING)
  ugvmav_add_unit_test(statistics_test ugvmav_study)
  ugvmav_add_unit_test(plan_test ugvmav_study)
endif()
