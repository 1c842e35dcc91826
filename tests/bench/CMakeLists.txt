# benchmarks (built, never run by ctest)
add_executable(min_distance_bench min_distance_bench.cpp)
target_link_libraries(min_distance_bench PRIVATE fleet_planner_core benchmark::benchmark fleet_warnings)
set_target_properties(min_distance_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
