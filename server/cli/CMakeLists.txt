# server/cli/: what the command line's sub-commands share (inputs.cpp) and `pingpong evaluate`
# (issue 17: the runner on a pool of threads, and its report), `pingpong migrate-db` (issue 20).
find_package(Threads REQUIRED)
add_library(pingpong_cli
  inputs.cpp
  evaluate.cpp
  evaluate_report.cpp
  migrate_db.cpp
)
target_link_libraries(pingpong_cli PUBLIC pingpong_api pingpong_strategies pingpong_store
                                          pingpong_service Threads::Threads pingpong_options)
