# ws_test: the WebSocket sessions with real Beast clients over loopback, against a test acceptor.
pingpong_test(ws_test SOURCES ws_test.cpp LIBS pingpong_ws pingpong_service)

# ws_messages_test: the client messages' decoder alone.
pingpong_test(ws_messages_test SOURCES ws_messages_test.cpp LIBS pingpong_api)

