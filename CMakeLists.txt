cmake_minimum_required(VERSION 3.25)
project(pingpong VERSION 0.1.0 DESCRIPTION "Strike planner and match server for a 3-DOF ping-pong robot"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PINGPONG_WERROR "Treat compiler warnings as errors" OFF)
option(PINGPONG_BUILD_TESTS "Build the unit tests" ON)
option(PINGPONG_BUILD_BENCH "Build the benchmarks" ON)
option(PINGPONG_BENCH_PEER "Build the pagmo2 peer comparison (needs libpagmo-dev)" ON)
# The store's PostgreSQL backend (issue 20; Debian's libpqxx-dev, and postgresql-15 for its tests:
# scripts/setup.sh installs both). OFF builds a server that refuses a postgresql:// --db.
option(PINGPONG_POSTGRES "Build the store's PostgreSQL backend (needs libpqxx-dev)" ON)
option(PINGPONG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PINGPONG_FUZZ "Build the libFuzzer targets (clang; everything instrumented, with ASan and UBSan)" OFF)
# The sanitizer and fuzz builds link the whole server into each of about a hundred test programs;
# with full debug info build-asan/ took 16 GB and a CI machine ran out of disk. Line tables only,
# compressed (-g1 -gz), still give the sanitizers' reports their function, file and line, and take
# about a third of it. OFF keeps the build type's full debug info (for a debugger).
option(PINGPONG_COMPACT_DEBUG_INFO "Line tables only, compressed, in the sanitizer and fuzz builds" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

# Warnings and options every target of the project links to.
add_library(pingpong_options INTERFACE)
target_compile_options(pingpong_options INTERFACE -Wall -Wextra -Wshadow -Wconversion -Wpedantic
                                                  -Wnon-virtual-dtor -Wold-style-cast)
if(PINGPONG_WERROR)
  target_compile_options(pingpong_options INTERFACE -Werror)
endif()
if(PINGPONG_SANITIZE)
  # g++'s -Wmaybe-uninitialized is unreliable under the sanitizers' instrumentation (false
  # positives inside Boost.Beast's parser, boost::optional); the dev build keeps it.
  target_compile_options(pingpong_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=undefined
                                                    -Wno-maybe-uninitialized)
  target_link_options(pingpong_options INTERFACE -fsanitize=address,undefined)
endif()
if(PINGPONG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PINGPONG_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  target_compile_options(pingpong_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                    -fno-sanitize-recover=undefined
                                                    -fno-omit-frame-pointer)
  target_link_options(pingpong_options INTERFACE -fsanitize=address,undefined)
endif()
if((PINGPONG_SANITIZE OR PINGPONG_FUZZ) AND PINGPONG_COMPACT_DEBUG_INFO)
  # After the build type's -g on the command line, so -g1 wins.
  target_compile_options(pingpong_options INTERFACE -g1 -gz)
  target_link_options(pingpong_options INTERFACE -gz)
endif()
target_include_directories(pingpong_options INTERFACE "${PROJECT_SOURCE_DIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(engine)
add_subdirectory(strategies)
add_subdirectory(server)

if(PINGPONG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PINGPONG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PINGPONG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
