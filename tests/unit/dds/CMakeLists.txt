# unit tests of the DDS edge's own logic (profiles), linking fleet_transport
fleet_unit_test(profiles_test SOURCES profiles_test.cpp LIBS fleet_transport)
# the sample validators (hostile and bad input)
fleet_unit_test(validate_test SOURCES validate_test.cpp LIBS fleet_transport)
fleet_unit_test(matched_endpoints_test SOURCES matched_endpoints_test.cpp LIBS fleet_transport)
# the participant id, discovery peers and Discovery Server the launcher hands each process
fleet_unit_test(domain_test SOURCES domain_test.cpp LIBS fleet_transport)
