# unit tests of the mission room
fleet_unit_test(mission_test SOURCES mission_test.cpp LIBS fleet_mission)
# nlohmann_json (header only) lets the test edit a written plan independently of ParsePlan.
fleet_unit_test(plan_file_test SOURCES plan_file_test.cpp LIBS fleet_mission nlohmann_json::nlohmann_json)
fleet_unit_test(vehicle_params_test SOURCES vehicle_params_test.cpp LIBS fleet_mission)
