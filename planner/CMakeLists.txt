# fleet_trajectory: Bézier / PH mathematics and the trajectory model every process uses. No DDS.
add_library(fleet_trajectory
  trajectory/trajectory.cpp
  trajectory/bernstein_bounds.cpp
  trajectory/min_distance.cpp
  trajectory/ph_quintic.cpp
  trajectory/timing_law.cpp
  trajectory/trajectory_curves.cpp
  trajectory/trajectory_limits.cpp
  trajectory/inspection_leg.cpp
)
fleet_include_root(fleet_trajectory PUBLIC planner/trajectory)
target_link_libraries(fleet_trajectory PUBLIC Eigen3::Eigen PRIVATE fleet_warnings)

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
fleet_include_root(fleet_planner_solver PUBLIC planner/solver)
target_link_libraries(fleet_planner_solver PUBLIC fleet_trajectory fleet_mission Eigen3::Eigen
  PRIVATE PkgConfig::IPOPT OpenMP::OpenMP_CXX fleet_warnings)

if(FLEET_BUILD_DDS)
  # The planner process: solve, then publish the plans (planner/dds, its DDS adapter).
  add_executable(fleet_planner main.cpp dds/plan_publisher.cpp)
  fleet_include_root(fleet_planner PRIVATE planner/dds)
  target_link_libraries(fleet_planner PRIVATE fleet_planner_solver fleet_transport CLI11::CLI11 fleet_warnings)
endif()

if(FLEET_BUILD_DDS)
  # The ground station's tasking tool (scripts/task.sh): a task to a vehicle in flight.
  add_executable(fleet_task ground/task_main.cpp)
  target_link_libraries(fleet_task PRIVATE fleet_transport fleet_mission CLI11::CLI11 fleet_warnings)
endif()
