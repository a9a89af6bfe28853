# The ball filter's latency (bench/perception_bench.cpp, Google Benchmark): time per frame update,
# unscented and extended, and per estimate_at. Included from bench/CMakeLists.txt.
# Run: build/bin/perception_bench
add_executable(perception_bench ${CMAKE_CURRENT_LIST_DIR}/perception_bench.cpp)
target_link_libraries(perception_bench PRIVATE pingpong_engine pingpong_options
                                               benchmark::benchmark_main)
