# ws_bench: WebSocket event latency (publish → receive) with many watchers of one match.
add_executable(ws_bench ws_bench.cpp)
target_link_libraries(ws_bench PRIVATE pingpong_ws pingpong_service pingpong_options CLI11::CLI11)
