# tests for engine/match
pingpong_test(opponent_test SOURCES opponent_test.cpp LIBS pingpong_engine)
pingpong_test(referee_test SOURCES referee_test.cpp LIBS pingpong_engine)
pingpong_test(match_test SOURCES match_test.cpp LIBS pingpong_strategies)
pingpong_test(drill_test SOURCES drill_test.cpp LIBS pingpong_engine)
pingpong_test(wrist_match_test SOURCES wrist_match_test.cpp LIBS pingpong_strategies)
pingpong_test(robot_turn_test SOURCES robot_turn_test.cpp LIBS pingpong_engine)
pingpong_test(eyes_match_test SOURCES eyes_match_test.cpp LIBS pingpong_strategies)
pingpong_test(serve_book_test SOURCES serve_book_test.cpp LIBS pingpong_strategies)
