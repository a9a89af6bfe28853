# tests for engine/robot
pingpong_test(robot_motion_test SOURCES motion_test.cpp LIBS pingpong_engine)
pingpong_test(robot_actuator_test SOURCES actuator_test.cpp LIBS pingpong_engine)
# Own executable: it replaces the global operator new/delete to count allocations.
pingpong_test(robot_alloc_test SOURCES alloc_test.cpp LIBS pingpong_engine)
pingpong_test(robot_wrist_test SOURCES wrist_test.cpp LIBS pingpong_engine)
