# fleet_parameters (header only, the bottom of the graph): how a core declares the parameters a
# mission file sets, with their keys and ranges, so that each is defined once.
add_library(fleet_parameters INTERFACE)
fleet_include_root(fleet_parameters INTERFACE config/parameters)

# fleet_mission: the mission-file loader and the fleet-plan/1 file, shared by every process; it
# fills the cores' own parameter types (the cores never include it). No DDS.
add_library(fleet_mission
  loader/mission.cpp
  loader/plan_file.cpp
  loader/vehicle_params.cpp
)
fleet_include_root(fleet_mission PUBLIC config/loader)
target_link_libraries(fleet_mission PUBLIC fleet_parameters fleet_trajectory fleet_sim_core fleet_vehicle_core Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json fleet_warnings)
