# fleet_sim_core: rigid-body quadrotor, rotors, mixer, autopilot, integrator, sensors, obstacles. No DDS.
add_library(fleet_sim_core
  core/rigid_body.cpp
  core/mixer.cpp
  core/rate_autopilot.cpp
  core/quadrotor.cpp
  core/sensor_model.cpp
  core/obstacle_field.cpp
  core/command_check.cpp
)
target_include_directories(fleet_sim_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_sim_core PUBLIC Eigen3::Eigen PRIVATE fleet_warnings)

# fleet_recorder_core: the mission's figures (summary.json). No DDS.
add_library(fleet_recorder_core recorder/run_summary.cpp recorder/record_filter.cpp)
target_include_directories(fleet_recorder_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_recorder_core PUBLIC Eigen3::Eigen fleet_planner_core fleet_mission
  nlohmann_json::nlohmann_json PRIVATE fleet_vehicle_core fleet_warnings)

if(FLEET_BUILD_DDS)
  add_executable(fleet_sim main.cpp sim_node.cpp)
  # fleet_vehicle_core: the autopilot's failsafe position hold reuses the path follower.
  target_link_libraries(fleet_sim PRIVATE fleet_sim_core fleet_vehicle_core fleet_dds fleet_mission CLI11::CLI11
    nlohmann_json::nlohmann_json fleet_warnings)

  add_executable(fleet_recorder recorder/main.cpp recorder/recorder_node.cpp)
  target_link_libraries(fleet_recorder PRIVATE fleet_recorder_core fleet_dds fleet_mission CLI11::CLI11 fleet_warnings)
endif()
