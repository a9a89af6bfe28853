# The pagmo2 peer comparison (bench/peer_bench.cpp), included from bench/CMakeLists.txt when
# PINGPONG_BENCH_PEER is on. Needs Debian's libpagmo-dev; without it the target is skipped and the
# rest of the build is unaffected.
find_package(Pagmo QUIET)
if(Pagmo_FOUND)
  add_executable(peer_bench peer_bench.cpp)
  target_link_libraries(peer_bench PRIVATE pingpong_engine pingpong_options Pagmo::pagmo)
  # pagmo's (and Boost's) headers are not ours to keep warning-free under -Werror: make sure they
  # are searched as system headers (imported targets' include directories normally are; this also
  # covers a pagmo installed outside the compiler's implicit directories).
  get_target_property(_pingpong_pagmo_includes Pagmo::pagmo INTERFACE_INCLUDE_DIRECTORIES)
  if(_pingpong_pagmo_includes)
    target_include_directories(peer_bench SYSTEM PRIVATE ${_pingpong_pagmo_includes})
  endif()
  unset(_pingpong_pagmo_includes)
else()
  message(STATUS "pagmo2 not found (install libpagmo-dev): peer_bench will not be built")
endif()
