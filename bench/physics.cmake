# Physics engine latency (bench/physics_bench.cpp, Google Benchmark): the closed-form flight,
# its event finder, contact and the world's RK4 landing. Included from bench/CMakeLists.txt.
# Run: build/bin/physics_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
add_executable(physics_bench ${CMAKE_CURRENT_LIST_DIR}/physics_bench.cpp)
target_link_libraries(physics_bench PRIVATE pingpong_engine pingpong_options
                                            benchmark::benchmark_main)
