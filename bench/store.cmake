# store_bench: the store on SQLite and PostgreSQL (rally writes/s, the history queries' latency)
# and a point's latency from one server to another's watchers (issue 20). Needs the backend.
get_property(_pingpong_have_postgres GLOBAL PROPERTY PINGPONG_HAVE_POSTGRES)
if(_pingpong_have_postgres)
  add_executable(store_bench store_bench.cpp)
  target_link_libraries(store_bench PRIVATE pingpong_service pingpong_options CLI11::CLI11)
endif()
