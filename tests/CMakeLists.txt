include(GoogleTest)
# The tests' own helpers (tests/...) have a root of their own; the code under test is reached
# through the libraries a test links.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include_roots/tests)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tests ${CMAKE_BINARY_DIR}/include_roots/tests/tests SYMBOLIC)

# fleet_unit_test(NAME SOURCES... LIBS ...): a GoogleTest executable linking only the core it tests.
function(fleet_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main fleet_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_BINARY_DIR}/include_roots/tests)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
endfunction()

add_subdirectory(unit)
if(FLEET_BUILD_DDS)
  add_subdirectory(multiprocess)
  add_subdirectory(security)
  add_subdirectory(ros2)
endif()
add_subdirectory(bench)
# libFuzzer targets, built with clang++ as a project of their own (label fuzz)
include(fuzz/fleet_fuzz.cmake)
