# service_test: Settings, MatchService and TrainingService over a real temp-file Store (and the
# attribution of a mid-match set_strategy to the rallies it played, issue 18).
pingpong_test(service_test SOURCES service_test.cpp LIBS pingpong_service)
target_compile_definitions(service_test PRIVATE
                           PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# requests_test: the pure decoders of the match, training and set_strategy requests.
pingpong_test(requests_test SOURCES requests_test.cpp LIBS pingpong_service)


# ws_conversation_test: a WebSocket client's frames answered without a socket (the hub real).
pingpong_test(ws_conversation_test SOURCES ws_conversation_test.cpp LIBS pingpong_service)

# peer_feed_test: another server's notices reach this server's hub in seq order, without gap or
# repeat, and an expired server's match is ended (issue 20); a throw-away PostgreSQL. Built with
# the backend.
get_property(_pingpong_have_postgres GLOBAL PROPERTY PINGPONG_HAVE_POSTGRES)
if(_pingpong_have_postgres)
  pingpong_test(peer_feed_test SOURCES peer_feed_test.cpp LIBS pingpong_service)
  # peer_feed_outage_test: the database stopped under a match (its kept match_over is the row
  # stored), a match end whose COMMIT is in doubt ending once for the other server, and a rally
  # whose COMMIT is in doubt past --db-outage-wait taken out once the database is back.
  pingpong_test(peer_feed_outage_test SOURCES peer_feed_outage_test.cpp LIBS pingpong_service)
  # peer_feed_takeout_test: that rally's take-out when its lost COMMIT is still pending as it runs
  # (it waits for it), and when it fails (the later stream parts still store the stream as sent),
  # what a take-out not made logs per cause, and the replays in doubt of a rally, a game, a
  # player's and a sweeper's stream part, a match's start and a training session's finish.
  pingpong_test(peer_feed_takeout_test SOURCES peer_feed_takeout_test.cpp LIBS pingpong_service)
endif()
