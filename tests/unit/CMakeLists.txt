add_subdirectory(planner)
add_subdirectory(mission)
add_subdirectory(simulator)
add_subdirectory(vehicle)
add_subdirectory(scripts)
if(FLEET_BUILD_DDS)
  add_subdirectory(dds)
endif()

# The browser view's model and a run directory's replay (simulator/viewer; no DDS).
fleet_unit_test(view_model_test SOURCES view_model_test.cpp LIBS fleet_view_model fleet_mission nlohmann_json::nlohmann_json)
