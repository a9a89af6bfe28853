include(GoogleTest)

# pingpong_test(NAME SOURCES... [LIBS libs...]): one gtest executable, its tests discovered by ctest.
function(pingpong_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pingpong_options ${ARG_LIBS} GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PINGPONG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(engine/physics)
add_subdirectory(engine/planner)
add_subdirectory(engine/robot)
add_subdirectory(engine/match)
add_subdirectory(engine/world)
add_subdirectory(engine/perception)
add_subdirectory(strategies)
add_subdirectory(server)
add_subdirectory(soak)
add_subdirectory(docker)
add_subdirectory(e2e)

# include_layers: every include in engine/, strategies/ and server/ points down (issue 18).
add_test(NAME include_layers
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/house/include_layers.cmake)
