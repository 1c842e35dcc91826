# mp_ros2: the fleet seen by a ROS 2 tool (ros2_probe: ROS 2's names and default QoS, plain Fast
# DDS), under the ros2 profile set and, as the control, without it; domain 136.
add_executable(ros2_probe ros2_probe.cpp)
target_link_libraries(ros2_probe PRIVATE fastrtps fastcdr fleet_mcap fleet_warnings)
set_target_properties(ros2_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(ros2_probe fleet_msgs)
add_test(NAME mp_ros2
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_case.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} 136)
set_tests_properties(mp_ros2 PROPERTIES TIMEOUT 400 LABELS multiprocess SKIP_RETURN_CODE 77
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")
