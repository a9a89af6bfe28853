# tests for engine/physics: flight, events, contact, simulator, the world flight, the landing.
pingpong_test(physics_flight_test SOURCES flight_test.cpp LIBS pingpong_engine)
pingpong_test(physics_contact_test SOURCES contact_test.cpp LIBS pingpong_engine)
pingpong_test(physics_simulator_test SOURCES simulator_test.cpp LIBS pingpong_engine)
pingpong_test(physics_world_flight_test SOURCES world_flight_test.cpp LIBS pingpong_engine)
pingpong_test(physics_taylor_test SOURCES taylor_test.cpp LIBS pingpong_engine)
pingpong_test(physics_landing_test SOURCES landing_test.cpp LIBS pingpong_engine)
