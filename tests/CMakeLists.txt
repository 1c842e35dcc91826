include(GoogleTest)

# fleet_unit_test(NAME SOURCES... LIBS ...): a GoogleTest executable linking only the core it tests.
function(fleet_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main fleet_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
endfunction()

add_subdirectory(unit)
if(FLEET_BUILD_DDS)
  add_subdirectory(multiprocess)
  add_subdirectory(security)
endif()
add_subdirectory(bench)
# libFuzzer targets, built with clang++ as a project of their own (label fuzz)
include(fuzz/fleet_fuzz.cmake)
