# bench/: latency and accuracy programs (not run by the tests). Each .cmake adds its targets.
include(physics.cmake OPTIONAL)
include(planner.cmake OPTIONAL)
include(paper.cmake OPTIONAL)
include(robot.cmake OPTIONAL)
include(world.cmake OPTIONAL)
if(PINGPONG_BENCH_PEER)
  include(peer.cmake OPTIONAL)
endif()
