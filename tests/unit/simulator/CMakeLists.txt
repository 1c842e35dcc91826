# unit tests of the simulator room
fleet_unit_test(sim_rigid_body_test SOURCES rigid_body_test.cpp LIBS fleet_sim_core)
fleet_unit_test(sim_integrator_test SOURCES integrator_test.cpp LIBS fleet_sim_core)
fleet_unit_test(sim_mixer_test SOURCES mixer_test.cpp LIBS fleet_sim_core)
fleet_unit_test(sim_rate_autopilot_test SOURCES rate_autopilot_test.cpp LIBS fleet_sim_core)
fleet_unit_test(sim_quadrotor_test SOURCES quadrotor_test.cpp LIBS fleet_sim_core)
fleet_unit_test(sim_sensor_model_test SOURCES sensor_model_test.cpp LIBS fleet_sim_core)
