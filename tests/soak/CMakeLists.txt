# pingpong_soak: the load-and-soak test of issue 10 (docs/server.md, "Soak"). A Beast client in
# one process against `pingpong serve` as a child: 100 WebSocket watchers of two realtime
# matches, 4 keep-alive POST /api/plan connections, the server's memory sampled every second,
# for 60 s. Run alone (RUN_SERIAL): its plan rate and latencies are part of what it reports, and
# it would slow the tests beside it.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_executable(pingpong_soak soak.cpp)
target_link_libraries(pingpong_soak PRIVATE pingpong_options Boost::boost Threads::Threads
                                            nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(pingpong_soak PRIVATE
                           PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(pingpong_soak pingpong)
add_test(NAME server_soak COMMAND pingpong_soak --pingpong $<TARGET_FILE:pingpong> --seconds 60
                                                --watchers 100 --plan-connections 4)
set_tests_properties(server_soak PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 LABELS soak)
