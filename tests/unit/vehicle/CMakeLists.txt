# unit tests of the vehicle room
fleet_unit_test(virtual_target_test
  SOURCES virtual_target_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
fleet_unit_test(path_following_controller_test
  SOURCES path_following_controller_test.cpp allocation_counter.cpp LIBS fleet_vehicle_core)
