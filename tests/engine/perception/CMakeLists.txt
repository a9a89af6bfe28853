# tests for engine/perception
pingpong_test(ball_filter_test SOURCES ball_filter_test.cpp LIBS pingpong_engine)
pingpong_test(sigma_points_test SOURCES sigma_points_test.cpp LIBS pingpong_engine)
