# server/ws/: the WebSocket sessions (issue 8); they subscribe to the hub (server/hub/).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)

add_library(pingpong_ws ws_session.cpp ws_listener.cpp)
target_link_libraries(pingpong_ws PUBLIC spdlog::spdlog pingpong_hub pingpong_service pingpong_auth
                                         Boost::boost Threads::Threads pingpong_options)
