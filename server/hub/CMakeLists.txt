# server/hub/: who watches which match (issue 8). The match service publishes to it and the
# WebSocket sessions subscribe, so neither includes the other; it depends on nothing of server/.
find_package(Threads REQUIRED)
add_library(pingpong_hub hub.cpp)
target_link_libraries(pingpong_hub PUBLIC pingpong_options Threads::Threads)
