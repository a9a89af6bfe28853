# server/auth/: the coach token's bearer check, below both server/http and server/ws.
add_library(pingpong_auth bearer.cpp)
target_link_libraries(pingpong_auth PUBLIC pingpong_options)
