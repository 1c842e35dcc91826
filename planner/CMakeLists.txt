# fleet_planner_core: Bézier / PH mathematics and the trajectory model. No DDS.
add_library(fleet_planner_core
  core/trajectory.cpp
  core/bernstein_bounds.cpp
  core/min_distance.cpp
  core/ph_quintic.cpp
  core/timing_law.cpp
  core/trajectory_curves.cpp
  core/trajectory_limits.cpp
)
target_include_directories(fleet_planner_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_planner_core PUBLIC Eigen3::Eigen PRIVATE fleet_warnings)

# fleet_mission: the mission-file loader and the fleet-plan/1 file, shared by every process. No DDS.
add_library(fleet_mission
  mission/mission.cpp
  mission/plan_file.cpp
)
target_include_directories(fleet_mission PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_mission PUBLIC fleet_planner_core Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json fleet_warnings)

# fleet_planner_solver: cooperative trajectory generation (Eq. 6) with Ipopt, the route legs and
# the exact re-check of a plan. No DDS.
add_library(fleet_planner_solver
  solver/transition_problem.cpp
  solver/ipopt_status.cpp
  solver/ipopt_transition_nlp.cpp
  solver/route_planner.cpp
  solver/road_planner.cpp
  solver/inspection_planner.cpp
  solver/plan_check.cpp
  solver/mission_solver.cpp
)
target_include_directories(fleet_planner_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_planner_solver PUBLIC fleet_planner_core fleet_mission Eigen3::Eigen
  PRIVATE PkgConfig::IPOPT OpenMP::OpenMP_CXX fleet_warnings)

if(FLEET_BUILD_DDS)
  add_executable(fleet_planner main.cpp plan_publisher.cpp)
  target_link_libraries(fleet_planner PRIVATE fleet_planner_solver fleet_planner_core fleet_mission fleet_dds CLI11::CLI11
    fleet_warnings)
endif()
