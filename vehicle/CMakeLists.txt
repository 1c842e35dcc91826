# fleet_vehicle_core: the guidance core (virtual target, path following, coordination law),
# the coordination receiver (fault model, neighbour table), connectivity, collision avoidance
# (obstacle tracker, detection, speed adjustment, detours). No DDS, no mission file.
add_library(fleet_vehicle_core
  core/virtual_target.cpp
  core/path_following_controller.cpp
  core/coordination_law.cpp
  core/neighbour_table.cpp
  core/network_fault_model.cpp
  core/coordination_receiver.cpp
  core/guidance_core.cpp
  core/connectivity.cpp
  core/shared_pace.cpp
  core/obstacle_tracker.cpp
  core/collision_detector.cpp
  core/speed_adjustment.cpp
  core/detour_planner.cpp
  core/motion_clearance.cpp
  core/stop_guard.cpp
  core/avoidance_supervisor.cpp
  core/input_guard.cpp
  core/fault_change.cpp
)
target_include_directories(fleet_vehicle_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_vehicle_core PUBLIC Eigen3::Eigen fleet_planner_core PRIVATE fleet_warnings)

# fleet_vehicle_config: the cores' parameters from the mission file. No DDS.
add_library(fleet_vehicle_config guidance_config.cpp)
target_link_libraries(fleet_vehicle_config PUBLIC fleet_vehicle_core fleet_mission PRIVATE fleet_warnings)

if(FLEET_BUILD_DDS)
  # fleet_vehicle_edge: the vehicle's DDS edge (a library so unit tests drive its tick path).
  add_library(fleet_vehicle_edge vehicle_node.cpp coordination_link.cpp world_radio.cpp dds_radio.cpp
    sender_filter.cpp)
  target_link_libraries(fleet_vehicle_edge PUBLIC fleet_vehicle_config fleet_dds fleet_mission PRIVATE fleet_warnings)

  add_executable(fleet_vehicle main.cpp)
  target_link_libraries(fleet_vehicle PRIVATE fleet_vehicle_edge CLI11::CLI11 fleet_warnings)

  add_executable(fleet_fault tools/fault_main.cpp)
  target_link_libraries(fleet_fault PRIVATE fleet_dds fleet_mission CLI11::CLI11 fleet_warnings)
endif()
