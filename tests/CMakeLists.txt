# Integration tests (the CLI end to end) and the shared Catch2 main of all unit tests.
# Label `long`: whole explorations and studies (run_test, study_test, golden_test) and the
# hundreds of processes of mutation_test. tools/test runs them in the Release build only; the
# sanitizer build runs every other test (unit tests and the short end-to-end cases).
add_library(ugvmav_test_main STATIC test_main.cpp)
target_link_libraries(ugvmav_test_main PUBLIC Catch2::Catch2)
ugvmav_target_defaults(ugvmav_test_main)

add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE ugvmav_test_main ugvmav_world nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE UGVMAV_BINARY="$<TARGET_FILE:ugvmav>"
                                           UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test ugvmav)
ugvmav_target_defaults(cli_test)
catch_discover_tests(cli_test TEST_PREFIX "cli_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

add_executable(run_test run_test.cpp)
target_link_libraries(run_test PRIVATE ugvmav_test_main nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(run_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(run_test PRIVATE UGVMAV_BINARY="$<TARGET_FILE:ugvmav>"
                                           UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(run_test ugvmav)
ugvmav_target_defaults(run_test)
catch_discover_tests(run_test TEST_PREFIX "run_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 3000 LABELS long)

add_executable(render_test render_test.cpp)
target_link_libraries(render_test PRIVATE ugvmav_test_main nlohmann_json::nlohmann_json
                                          ugvmav_opencv_codecs)
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(render_test PRIVATE UGVMAV_BINARY="$<TARGET_FILE:ugvmav>"
                                              UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(render_test ugvmav)
ugvmav_target_defaults(render_test)
catch_discover_tests(render_test TEST_PREFIX "render_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 1200)

add_executable(study_test study_test.cpp)
target_link_libraries(study_test PRIVATE ugvmav_test_main nlohmann_json::nlohmann_json)
target_include_directories(study_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(study_test PRIVATE UGVMAV_BINARY="$<TARGET_FILE:ugvmav>"
                                             UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_test ugvmav)
ugvmav_target_defaults(study_test)
catch_discover_tests(study_test TEST_PREFIX "study_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 1200 LABELS long)

# tools/plot_study.py on a synthetic study folder (Debian's python3 with matplotlib and yaml).
add_test(NAME plot_study_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/plot_study_test.py)
set_tests_properties(plot_study_test PROPERTIES ENVIRONMENT "MPLBACKEND=Agg")

# Seeded random mutations of an instance file, a scene and a study plan: exit 0 or 2, never worse.
add_executable(mutation_test mutation_test.cpp)
target_link_libraries(mutation_test PRIVATE ugvmav_test_main nlohmann_json::nlohmann_json)
target_include_directories(mutation_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mutation_test PRIVATE UGVMAV_BINARY="$<TARGET_FILE:ugvmav>"
                                                UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(mutation_test ugvmav)
ugvmav_target_defaults(mutation_test)
catch_discover_tests(mutation_test TEST_PREFIX "mutation_test." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 1200 LABELS long)

# The golden outputs (tools/golden): six short explorations byte-identical to tests/golden/.
# Whole explorations: Release only (label long).
add_test(NAME golden_test COMMAND ${PROJECT_SOURCE_DIR}/tools/golden check --binary $<TARGET_FILE:ugvmav>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(golden_test PROPERTIES TIMEOUT 1800 LABELS long)

# catch_discover_tests cuts a test name at ';' into two ctest tests that each match no test case
# and pass without running anything: no TEST_CASE name may contain one.
add_test(NAME test_names_test
         COMMAND bash -c "! grep -rn --include='*_test.cpp' 'TEST_CASE(\"[^\"]*;' world sensors robots planner tools tests"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
