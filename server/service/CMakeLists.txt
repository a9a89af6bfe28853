find_package(spdlog REQUIRED)
# server/service/: the server's settings, match and training services (issue 8).
add_library(pingpong_service
  match_setup.cpp
  requests.cpp
  settings.cpp
  etag.cpp
  match_recorder.cpp
  peer_feed.cpp
  ws_conversation.cpp
  match_service.cpp
  training_service.cpp
)
target_link_libraries(pingpong_service PUBLIC spdlog::spdlog pingpong_api pingpong_export pingpong_strategies
                                              pingpong_store
                                              pingpong_hub pingpong_auth pingpong_options)
