# unit tests of the DDS edge's own logic (profiles), linking fleet_dds
fleet_unit_test(profiles_test SOURCES profiles_test.cpp LIBS fleet_dds)
