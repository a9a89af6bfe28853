# tests for engine/physics: three executables (flight and events, contact, simulator).
pingpong_test(physics_flight_test SOURCES flight_test.cpp LIBS pingpong_engine)
pingpong_test(physics_contact_test SOURCES contact_test.cpp LIBS pingpong_engine)
pingpong_test(physics_simulator_test SOURCES simulator_test.cpp LIBS pingpong_engine)
