add_subdirectory(planner)
add_subdirectory(mission)
add_subdirectory(simulator)
add_subdirectory(vehicle)
