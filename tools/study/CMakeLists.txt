# tools/study/: studies of many runs: plans (parsing, checks, expansion into runs with stable ids),
# start configurations, the runs' command lines, the local process pool, results.csv, report.md
# and the statistics of paired comparisons.
add_library(ugvmav_study statistics.cpp plan.cpp text.cpp starts.cpp study_runs.cpp results.cpp
                         report.cpp pool.cpp)
target_link_libraries(ugvmav_study PUBLIC ugvmav_world nlohmann_json::nlohmann_json
                                   PRIVATE yaml-cpp fmt::fmt)
ugvmav_target_defaults(ugvmav_study)

if(BUILD_TESTING)
  ugvmav_add_unit_test(statistics_test ugvmav_study)
  ugvmav_add_unit_test(plan_test ugvmav_study)
  ugvmav_add_unit_test(text_test ugvmav_study)
  ugvmav_add_unit_test(starts_test ugvmav_study)
  ugvmav_add_unit_test(study_runs_test ugvmav_study)
  ugvmav_add_unit_test(results_test ugvmav_study)
  ugvmav_add_unit_test(report_test ugvmav_study)
endif()
