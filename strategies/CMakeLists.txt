# strategies/: RallyContext → ShotIntent, created by name from validated JSON parameters.
# Sits between server and engine (server → strategies → engine); talks to nothing else.
add_library(pingpong_strategies
  strategy.cpp
  registry.cpp
  builtin.cpp
  random.cpp
  corner.cpp
  spin_heavy.cpp
)
add_library(pingpong::strategies ALIAS pingpong_strategies)
target_link_libraries(pingpong_strategies PUBLIC pingpong_options pingpong_engine
                                                 nlohmann_json::nlohmann_json)
