# bench/load/: the HTTP load benchmark (docs/server.md). load_bench is a Beast client;
# bench/load/run.sh starts `pingpong serve` and drives it with wrk (plan.lua) and load_bench.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_executable(load_bench load/load_bench.cpp)
target_link_libraries(load_bench PRIVATE pingpong_options Boost::boost Threads::Threads)
target_compile_definitions(load_bench PRIVATE PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
