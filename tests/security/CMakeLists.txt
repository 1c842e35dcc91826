# DDS-Security (docs/security.md): the intruder tool and the tests of label `security`, each on
# its own DDS domain id (170 + position in the list: 170-181), lockstep, fixed seeds; the timeouts
# only catch hangs. A new case goes at the end of the list (the others keep their domains).
add_executable(fleet_intruder intruder_main.cpp)
target_link_libraries(fleet_intruder PRIVATE fleet_transport fleet_mission CLI11::CLI11 nlohmann_json::nlohmann_json
  fleet_warnings)

set(FLEET_SEC_DOMAIN_BASE 170)
set(FLEET_SEC_CASES pki mission road_search fault_tool intruder_none intruder_foreign_ca intruder_no_permission
  intruder_forged_permissions intruder_vehicle intruder_vehicle_dds_radio intruder_control ground_task)
set(index 0)
foreach(case ${FLEET_SEC_CASES})
  math(EXPR domain "${FLEET_SEC_DOMAIN_BASE} + ${index}")
  add_test(NAME sec_${case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/security_case.py ${case}
            --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_BINARY_DIR}/sec_runs --domain ${domain})
  set_tests_properties(sec_${case} PROPERTIES TIMEOUT 600 LABELS security
    ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")
  math(EXPR index "${index} + 1")
endforeach()
