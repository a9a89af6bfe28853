# tests for engine/perception
pingpong_test(ball_filter_test SOURCES ball_filter_test.cpp LIBS pingpong_engine)
