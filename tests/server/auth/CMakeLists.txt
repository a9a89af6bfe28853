# bearer_test: the coach token's bearer check alone (server/auth/bearer.hpp).
pingpong_test(bearer_test SOURCES bearer_test.cpp LIBS pingpong_auth)
