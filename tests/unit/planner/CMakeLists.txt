# unit tests of the planner room
fleet_unit_test(bezier_test SOURCES bezier_test.cpp LIBS fleet_planner_core)
fleet_unit_test(bernstein_bounds_test SOURCES bernstein_bounds_test.cpp LIBS fleet_planner_core)
fleet_unit_test(min_distance_test SOURCES min_distance_test.cpp LIBS fleet_planner_core)
fleet_unit_test(ph_quintic_test SOURCES ph_quintic_test.cpp LIBS fleet_planner_core)
fleet_unit_test(timing_law_test SOURCES timing_law_test.cpp LIBS fleet_planner_core)
fleet_unit_test(trajectory_test SOURCES trajectory_test.cpp LIBS fleet_planner_core)
