# tests for strategies/
pingpong_test(strategy_test SOURCES strategy_test.cpp LIBS pingpong_strategies)
