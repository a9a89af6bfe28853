# tests for engine/planner
pingpong_test(pso_test SOURCES pso_test.cpp LIBS pingpong_engine)
# Own executable: it replaces the global operator new/delete to count allocations.
pingpong_test(pso_alloc_test SOURCES pso_alloc_test.cpp LIBS pingpong_engine)
pingpong_test(planner_strike_test SOURCES strike_test.cpp LIBS pingpong_engine)
pingpong_test(planner_robot_test SOURCES robot_plan_test.cpp LIBS pingpong_engine)
pingpong_test(planner_sensitivity_test SOURCES sensitivity_test.cpp LIBS pingpong_engine)
pingpong_test(planner_serve_test SOURCES serve_test.cpp LIBS pingpong_engine)
pingpong_test(planner_paper_golden_test SOURCES paper_golden_test.cpp LIBS pingpong_engine)
pingpong_test(planner_wrist_test SOURCES wrist_plan_test.cpp LIBS pingpong_engine)
pingpong_test(planner_evaluation_bound_test SOURCES evaluation_bound_test.cpp LIBS pingpong_engine)
pingpong_test(planner_linearized_test SOURCES linearized_test.cpp LIBS pingpong_engine)
