# hub_test: the hub's subscriptions and its memory of ended matches, without sockets.
pingpong_test(hub_test SOURCES hub_test.cpp LIBS pingpong_hub)
