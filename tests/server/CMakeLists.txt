# tests for server
# api_test: the JSON decoders, printer and answers of server/api/.
pingpong_test(api_test SOURCES api_test.cpp LIBS pingpong_api)

# cli_test: runs the built program build/bin/pingpong as a child process.
pingpong_test(cli_test SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                            PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(cli_test pingpong)

# robot_api_test: the plan API's "racket", "motion" and "robot_limit" members, and the CLI on
# examples/case1_plan_racket.json (runs build/bin/pingpong as a child process).
pingpong_test(robot_api_test SOURCES robot_api_test.cpp LIBS pingpong_api)
target_compile_definitions(robot_api_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                                  PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(robot_api_test pingpong)

# robot_description_test: robot descriptions from JSON (named robots, overrides, every bad field).
pingpong_test(robot_description_test SOURCES robot_description_test.cpp LIBS pingpong_api)

# wrist_plan_api_test: the plan API's "robot" (paper by default, the wrist's angles, normal,
# motion and limits) and `pingpong plan` with the wrist (runs build/bin/pingpong as a child).
pingpong_test(wrist_plan_api_test SOURCES wrist_plan_api_test.cpp LIBS pingpong_api)
target_compile_definitions(wrist_plan_api_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
add_dependencies(wrist_plan_api_test pingpong)

# opponent_api_test: custom opponent profiles from JSON.
pingpong_test(opponent_api_test SOURCES opponent_api_test.cpp LIBS pingpong_api)

# drill_api_test: training drills from JSON.
pingpong_test(drill_api_test SOURCES drill_api_test.cpp LIBS pingpong_api)
target_compile_definitions(drill_api_test PRIVATE
                           PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# match_cli_test: `pingpong match` (runs build/bin/pingpong as a child process).
pingpong_test(match_cli_test SOURCES match_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(match_cli_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                                  PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(match_cli_test pingpong)

# http/: the HTTP server (server/http) in process, and `pingpong serve` as a child.
add_subdirectory(auth)
add_subdirectory(hub)
add_subdirectory(http)
add_subdirectory(store)
add_subdirectory(ws)
add_subdirectory(service)

# eyes_cli_test: `pingpong match` and `train` with --sensing and the camera's flags (issue 16;
# child processes).
pingpong_test(eyes_cli_test SOURCES eyes_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(eyes_cli_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                                 PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(eyes_cli_test pingpong)

# evaluate_report_test: evaluate's report on synthetic outcomes (the Wilson interval, the
# aggregation, the cells' order and seeds, the spec's checks).
pingpong_test(evaluate_report_test SOURCES evaluate_report_test.cpp LIBS pingpong_cli)

# evaluate_cli_test: `pingpong evaluate` (issue 17; child processes): the JSON report and the
# table, replay by `pingpong match`, the same report whatever --threads, --db, bad arguments.
pingpong_test(evaluate_cli_test SOURCES evaluate_cli_test.cpp
              LIBS nlohmann_json::nlohmann_json pingpong_store pingpong_export)
target_compile_definitions(evaluate_cli_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
add_dependencies(evaluate_cli_test pingpong)

# csv_test: the exports' RFC 4180 writer (issue 18), read back by the tests' own reader.
pingpong_test(csv_test SOURCES csv_test.cpp LIBS pingpong_api)
