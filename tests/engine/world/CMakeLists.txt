# tests for engine/world
pingpong_test(world_test SOURCES world_test.cpp LIBS pingpong_engine)
pingpong_test(camera_test SOURCES camera_test.cpp LIBS pingpong_engine)
