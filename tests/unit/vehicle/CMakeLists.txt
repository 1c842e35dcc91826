# unit tests of the vehicle room
fleet_unit_test(virtual_target_test
  SOURCES virtual_target_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(path_following_controller_test
  SOURCES path_following_controller_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(coordination_law_test
  SOURCES coordination_law_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(neighbour_table_test
  SOURCES neighbour_table_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(network_fault_model_test
  SOURCES network_fault_model_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(connectivity_test
  SOURCES connectivity_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(time_coordination_test
  SOURCES time_coordination_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(guidance_core_test
  SOURCES guidance_core_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(shared_pace_test
  SOURCES shared_pace_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(coordination_receiver_test
  SOURCES coordination_receiver_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
if(FLEET_BUILD_DDS)
  # The vehicle's real tick path, DDS edge included (it creates a participant: domain 137).
  fleet_unit_test(vehicle_tick_test
    SOURCES vehicle_tick_test.cpp allocation_counter.cpp LIBS fleet_vehicle_dds)
  target_compile_definitions(vehicle_tick_test PRIVATE FLEET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The coordination radio's content filter on the sender (no participant).
  fleet_unit_test(sender_filter_test SOURCES sender_filter_test.cpp LIBS fleet_vehicle_dds)
  # Where the DDS radio lives (the profiles decide; no participant).
  fleet_unit_test(dds_radio_test SOURCES dds_radio_test.cpp LIBS fleet_vehicle_dds)
endif()
# collision avoidance (issue 9)
fleet_unit_test(obstacle_tracker_test
  SOURCES obstacle_tracker_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(collision_detector_test
  SOURCES collision_detector_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(speed_adjustment_test
  SOURCES speed_adjustment_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(detour_planner_test
  SOURCES detour_planner_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(avoidance_supervisor_test
  SOURCES avoidance_supervisor_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
# input samples against the mission (issue "Reliability and security": hostile and bad input)
fleet_unit_test(input_guard_test
  SOURCES input_guard_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(fault_change_test SOURCES fault_change_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(stop_guard_test
  SOURCES stop_guard_test.cpp LIBS fleet_vehicle_core)
fleet_unit_test(onboard_stack_test SOURCES onboard_stack_test.cpp LIBS fleet_vehicle_core)
# tasks given in flight (issue 24): the onboard planning of a task's leg
fleet_unit_test(task_leg_test SOURCES task_leg_test.cpp LIBS fleet_vehicle_core)
