# Strikes executed in the world (bench/world_bench.cpp): landing error with and without
# model-error compensation, nominal and varied worlds, with and without noise. Included from
# bench/CMakeLists.txt.
add_executable(world_bench world_bench.cpp)
target_link_libraries(world_bench PRIVATE pingpong_engine pingpong_options)
