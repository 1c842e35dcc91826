# fleet_sim_core: rigid-body quadrotor, rotors, mixer, autopilot and its failsafe position hold,
# integrator, sensors, obstacles, the world and its clocks. No DDS.
add_library(fleet_sim_core
  core/rigid_body.cpp
  core/mixer.cpp
  core/rate_autopilot.cpp
  core/quadrotor.cpp
  core/sensor_model.cpp
  core/obstacle_field.cpp
  core/command_check.cpp
  core/position_hold.cpp
  core/world.cpp
  core/sim_clock.cpp
)
fleet_include_root(fleet_sim_core PUBLIC simulator/core)
target_link_libraries(fleet_sim_core PUBLIC Eigen3::Eigen fleet_parameters PRIVATE fleet_warnings)

# fleet_analysis: the mission's figures (summary.json) from what the recorder saw. No DDS.
add_library(fleet_analysis analysis/run_summary.cpp analysis/record_filter.cpp)
fleet_include_root(fleet_analysis PUBLIC simulator/analysis)
target_link_libraries(fleet_analysis PUBLIC Eigen3::Eigen fleet_trajectory fleet_mission fleet_vehicle_core
  nlohmann_json::nlohmann_json PRIVATE fleet_warnings)

if(FLEET_BUILD_DDS)
  # The simulator process (simulator/dds: its DDS adapter over the world of fleet_sim_core, whose
  # autopilot has its own failsafe position hold: no vehicle core).
  add_executable(fleet_sim main.cpp dds/sim_node.cpp)
  fleet_include_root(fleet_sim PRIVATE simulator/dds)
  target_link_libraries(fleet_sim PRIVATE fleet_sim_core fleet_transport fleet_mission CLI11::CLI11
    nlohmann_json::nlohmann_json fleet_warnings)

  add_executable(fleet_recorder recorder/main.cpp recorder/recorder_node.cpp)
  fleet_include_root(fleet_recorder PRIVATE simulator/recorder)
  target_link_libraries(fleet_recorder PRIVATE fleet_analysis fleet_transport fleet_mission CLI11::CLI11 fleet_warnings)
endif()
