# Robot motion latency (bench/robot_bench.cpp, Google Benchmark): ns per check_strike (the PSO's
# inner-loop feasibility check), per plan_motion and per sample_motion. Included from
# bench/CMakeLists.txt.
add_executable(robot_bench robot_bench.cpp)
target_link_libraries(robot_bench PRIVATE pingpong_engine pingpong_options benchmark::benchmark)
