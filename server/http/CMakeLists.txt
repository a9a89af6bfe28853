# server/http/: the HTTP server on Boost.Beast (issue 8): listener, sessions, the router and the
# REST handlers, problem+json, static files.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)

add_library(pingpong_http
  problem.cpp
  static_files.cpp
  rate_limit.cpp
  cors.cpp
  preconditions.cpp
  router.cpp
  routes.cpp
  negotiate.cpp
  openapi.cpp
  asyncapi.cpp
  schemas/schemas.cpp
  schemas/common.cpp
  schemas/robot.cpp
  schemas/compute.cpp
  schemas/match.cpp
  schemas/training.cpp
  schemas/events.cpp
  http_session.cpp
  listener.cpp
)
target_link_libraries(pingpong_http PUBLIC pingpong_api pingpong_export pingpong_replay pingpong_auth pingpong_strategies pingpong_store
                                           pingpong_service pingpong_ws Boost::boost
                                           Threads::Threads spdlog::spdlog pingpong_options)

# `pingpong serve`: builds the store, services, hub and context and runs the server.
add_library(pingpong_serve ../serve.cpp ../serve_options.cpp)
target_link_libraries(pingpong_serve PUBLIC pingpong_http PRIVATE CLI11::CLI11)
