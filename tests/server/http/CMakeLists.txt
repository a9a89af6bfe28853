# tests for server/http: the server in process on an ephemeral port, real Beast clients; and
# `pingpong serve` as a child process.
find_package(SQLiteCpp REQUIRED)

pingpong_test(http_test SOURCES http_test.cpp LIBS pingpong_http)
target_compile_definitions(http_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                             PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                             PINGPONG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(http_test pingpong)

pingpong_test(serve_test SOURCES serve_test.cpp LIBS pingpong_http SQLiteCpp)
target_compile_definitions(serve_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
add_dependencies(serve_test pingpong)

# strangers_test: the anonymous budget, the rate limit (a fake clock), Retry-After on 503, CORS
# and HEAD (issue 19); the router called directly, and through connections where the session
# has a part.
pingpong_test(strangers_test SOURCES strangers_test.cpp LIBS pingpong_http)
target_compile_definitions(strangers_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                                  PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# eyes_http_test: "sensing" and "camera" on match and training requests (problem+json naming
# the field), what the stored Match, strikes and balls and the match events report (issue 16).
pingpong_test(eyes_http_test SOURCES eyes_http_test.cpp LIBS pingpong_http)
target_compile_definitions(eyes_http_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")

# export_http_test: the exports (issue 18): strikes paged as JSON and whole as CSV (read back by
# the tests' own RFC 4180 reader), the matches list and a training session's balls as CSV, 404,
# 406 and 400 naming the parameter.
pingpong_test(export_http_test SOURCES export_http_test.cpp LIBS pingpong_http)
target_compile_definitions(export_http_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
# etag_http_test: ETag, If-Match (412) and If-None-Match (304) on the settings (issue 18), and
# the bearer check as the router applies it; the router called directly.
pingpong_test(etag_http_test SOURCES etag_http_test.cpp LIBS pingpong_http)
# replay_http_test: the replay (issue 18): GET /api/matches/{id}/events is, envelope for envelope
# with seq, what a watcher attached to the hub got (a finished match; a steered one stopped
# mid-match), paged and by rally; 404 and 400 naming the parameter.
pingpong_test(replay_http_test SOURCES replay_http_test.cpp LIBS pingpong_http)
target_compile_definitions(replay_http_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
# contract_test: the OpenAPI and AsyncAPI documents cannot drift (issue 18): every route an
# operation, every component schema complete, request bodies closed, enums from the code's tables.
pingpong_test(contract_test SOURCES contract_test.cpp LIBS pingpong_http)
# docs_agree_test: docs/api.md, the two documents and the dashboard's scripts agree (issue 18).
pingpong_test(docs_agree_test SOURCES docs_agree_test.cpp LIBS pingpong_http)
target_compile_definitions(docs_agree_test PRIVATE PINGPONG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# attribution_http_test: a mid-match set_strategy seen in the rallies and /api/stats, and stats'
# from / to (issue 18).
pingpong_test(attribution_http_test SOURCES attribution_http_test.cpp LIBS pingpong_http)
target_compile_definitions(attribution_http_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")

# two_servers_test: two `pingpong serve` children on one throw-away PostgreSQL (issue 20): the
# same stream and history on both, a coach's command across them, a strategy configuration
# shared, and the lease that aborts a killed server's match. Built with the backend.
get_property(_pingpong_have_postgres GLOBAL PROPERTY PINGPONG_HAVE_POSTGRES)
if(_pingpong_have_postgres)
  pingpong_test(two_servers_test SOURCES two_servers_test.cpp LIBS pingpong_http)
  target_compile_definitions(two_servers_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>")
  add_dependencies(two_servers_test pingpong)
endif()
