# Project-wide settings for ugvmav's own targets (not for the libraries it uses).

option(UGVMAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Warnings as errors for project code.
function(ugvmav_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  if(UGVMAV_SANITIZE)
    # GCC 12's -Wmaybe-uninitialized gives false positives inside libstdc++ (std::regex, std::function)
    # when sanitizers instrument the code; the release build keeps it as an error.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                                             -fno-omit-frame-pointer -Wno-maybe-uninitialized)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# A unit test beside the code: NAME_test.cpp linked with the layer's library and Catch2.
function(ugvmav_add_unit_test name library)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} ugvmav_test_main)
  target_compile_definitions(${name} PRIVATE UGVMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ugvmav_target_defaults(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}." WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()
