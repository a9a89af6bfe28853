# bench/: Google Benchmark suites (not run by the tests). Each file adds its own target.
include(physics.cmake OPTIONAL)
include(planner.cmake OPTIONAL)
