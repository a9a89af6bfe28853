# tests for engine/world
pingpong_test(world_test SOURCES world_test.cpp LIBS pingpong_engine)
