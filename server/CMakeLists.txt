# server/: JSON codecs (api/), and the command-line program build/bin/pingpong.
add_library(pingpong_api
  api/json_util.cpp
  api/simulate_api.cpp
  api/plan_api.cpp
  api/budget.cpp
  api/opponent_api.cpp
  api/drill_api.cpp
  api/match_api.cpp
  api/event_api.cpp
  api/robot_api.cpp
  api/sensing_api.cpp
  api/csv.cpp
  api/ws_messages.cpp
)
add_library(pingpong::api ALIAS pingpong_api)
target_link_libraries(pingpong_api PUBLIC pingpong_engine nlohmann_json::nlohmann_json)

add_subdirectory(auth)
add_subdirectory(hub)
add_subdirectory(service)
add_subdirectory(ws)
add_subdirectory(http)

add_subdirectory(store)

# The history (issue 18): the store's typed rows as docs/api.md's JSON and as CSV, the query
# strings decoded into the store's filters.
add_library(pingpong_export api/history_api.cpp api/history_query.cpp api/export_csv.cpp)
target_link_libraries(pingpong_export PUBLIC pingpong_api pingpong_store PRIVATE pingpong_options)
# The replay (issue 18): pages of a match's stored events as JSON.
add_library(pingpong_replay api/replay_api.cpp)
target_link_libraries(pingpong_replay PUBLIC pingpong_api pingpong_store PRIVATE pingpong_options)
add_subdirectory(cli)

find_package(spdlog REQUIRED)
add_executable(pingpong main.cpp)
target_link_libraries(pingpong PRIVATE pingpong_api pingpong_strategies CLI11::CLI11 spdlog::spdlog)
target_link_libraries(pingpong PRIVATE pingpong_store)  # --db of match and train
target_link_libraries(pingpong PRIVATE pingpong_serve)  # serve (server/http/CMakeLists.txt)
target_link_libraries(pingpong PRIVATE pingpong_service)  # match/train configs shared with serve
target_link_libraries(pingpong PRIVATE pingpong_cli)  # inputs shared by the sub-commands, evaluate
