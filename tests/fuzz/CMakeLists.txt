# libFuzzer targets (issue 10), built only by the fuzz configuration (-DPINGPONG_FUZZ=ON, clang):
# scripts/fuzz.sh builds them in build-fuzz/ and runs each for a bounded time on its seed
# corpus (corpus/<target>/), then replays the regression inputs (regressions/<target>/).
function(pingpong_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pingpong_options ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

pingpong_fuzz_target(fuzz_plan_request LIBS pingpong_api pingpong_strategies)
pingpong_fuzz_target(fuzz_simulate_request LIBS pingpong_api pingpong_strategies)
pingpong_fuzz_target(fuzz_drill LIBS pingpong_api pingpong_strategies)
pingpong_fuzz_target(fuzz_opponent LIBS pingpong_api pingpong_strategies)
pingpong_fuzz_target(fuzz_strategy_params LIBS pingpong_api pingpong_strategies)
pingpong_fuzz_target(fuzz_objectives LIBS pingpong_service)
pingpong_fuzz_target(fuzz_static_path LIBS pingpong_http)
pingpong_fuzz_target(fuzz_http_router LIBS pingpong_http)
pingpong_fuzz_target(fuzz_match_request LIBS pingpong_service)
pingpong_fuzz_target(fuzz_training_request LIBS pingpong_service)
pingpong_fuzz_target(fuzz_ws_message LIBS pingpong_api pingpong_service)
