# fleet_vehicle_core: the guidance core (virtual target, path following, coordination law),
# the coordination receiver (fault model, neighbour table), connectivity, collision avoidance
# (obstacle tracker, detection, speed adjustment, detours, the stop guard). No DDS, no mission file.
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
  core/leg_certificate.cpp
  core/task_leg.cpp
  core/motion_clearance.cpp
  core/stop_guard.cpp
  core/avoidance_supervisor.cpp
  core/input_guard.cpp
  core/fault_change.cpp
  core/onboard_stack.cpp
)
fleet_include_root(fleet_vehicle_core PUBLIC vehicle/core)
target_link_libraries(fleet_vehicle_core PUBLIC Eigen3::Eigen fleet_parameters fleet_trajectory PRIVATE fleet_warnings)

if(FLEET_BUILD_DDS)
  # fleet_vehicle_dds: the vehicle's DDS adapter (a library so unit tests drive its tick path).
  add_library(fleet_vehicle_dds dds/vehicle_node.cpp dds/coordination_link.cpp dds/world_radio.cpp
    dds/dds_radio.cpp dds/sender_filter.cpp)
  fleet_include_root(fleet_vehicle_dds PUBLIC vehicle/dds)
  target_link_libraries(fleet_vehicle_dds PUBLIC fleet_vehicle_core fleet_mission fleet_transport PRIVATE fleet_warnings)

  add_executable(fleet_vehicle main.cpp)
  target_link_libraries(fleet_vehicle PRIVATE fleet_vehicle_dds CLI11::CLI11 fleet_warnings)

  add_executable(fleet_fault tools/fault_main.cpp)
  target_link_libraries(fleet_fault PRIVATE fleet_transport fleet_mission CLI11::CLI11 fleet_warnings)
endif()
