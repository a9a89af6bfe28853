# tests for server/store (issue 7). Those written against store_backends.hpp's BackendTest
# (issue 20) run each test twice: on a temporary SQLite file, and in a build with the PostgreSQL
# backend on a fresh database of a throw-away PostgreSQL the test process starts itself
# (tests/support/postgres_server.hpp; postgresql-15, a failure without it). Their raw checks go
# through the store's own database seam, so they need no library beyond pingpong_store; SQLiteCpp
# only where a SQLite-only test or check reads the file directly.
find_package(SQLiteCpp REQUIRED)

# store_test, on both backends: migrations from empty and from every earlier version, a refused
# newer database, round trips of the settings and training sessions, a real short match through
# the match writer. SQLite only: a file that is not a database, one writer at a time, a file's
# name is not a URL, a file's integrity and WAL mode (SQLiteCpp).
pingpong_test(store_test SOURCES store_test.cpp
              LIBS pingpong_store pingpong_export pingpong_strategies SQLiteCpp)

# match_row_test, on both backends: the row a match writer says its writes leave
# (MatchWriter::row_as_written) is the row read once they are written, however the match ended.
pingpong_test(match_row_test SOURCES match_row_test.cpp LIBS pingpong_store)

# store_queries_test, on both backends: the queries over synthetic matches with their filters,
# paging and aggregates, the running ones aborted at reopen; and the query strings' decoding.
pingpong_test(store_queries_test SOURCES store_queries_test.cpp
              LIBS pingpong_store pingpong_export pingpong_strategies)

# store_attribution_test, on both backends: what played each rally
# (schema/NNNN_attribution.sql): two strategies and two sets of objectives in one match, the
# rallies and the statistics, stats from / to, and the upgrade of a database from before it.
pingpong_test(store_attribution_test SOURCES store_attribution_test.cpp
              LIBS pingpong_store pingpong_export)

# store_cli_test: `pingpong match --db` and `pingpong train --db` (child processes), and a writer
# process killed with SIGKILL in the middle of a match.
pingpong_test(store_cli_test SOURCES store_cli_test.cpp
              LIBS pingpong_store pingpong_replay pingpong_export pingpong_strategies SQLiteCpp)
target_compile_definitions(store_cli_test PRIVATE PINGPONG_BIN="$<TARGET_FILE:pingpong>"
                                                  PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(store_cli_test pingpong)

# robot_store_test, on both backends: the robot of matches and training sessions, the strikes'
# racket angles, and the upgrade of a version-1 database (schema/0002_wrist.sql).
pingpong_test(robot_store_test SOURCES robot_store_test.cpp
              LIBS pingpong_store pingpong_export)

# eyes_store_test, on both backends: the sensing and camera of matches and training sessions,
# the strikes' and balls' frames, plans and estimate errors, a match's robot losses and median
# errors, the schema's check of a sensing, and the upgrade of a version-2 database
# (schema/0003_eyes.sql).
pingpong_test(eyes_store_test SOURCES eyes_store_test.cpp
              LIBS pingpong_store pingpong_export)

# events_store_test, on both backends: a match's event stream (issue 18, Replay;
# schema/0004_events.sql): a rally's envelopes committed in its transaction (both or neither), the
# other parts, pages by seq; and the buffer that joins them (no database).
pingpong_test(events_store_test SOURCES events_store_test.cpp LIBS pingpong_store)

# store_writer_test: the writer thread when its connection is lost (writer_thread.hpp), on a fake
# database that breaks where the test says: replayed when nothing was committed, reported (or
# looked up by its key) when the commit is in doubt, waited for within outage_wait, kept when
# deferred. No database server.
pingpong_test(store_writer_test SOURCES store_writer_test.cpp LIBS pingpong_store)

# answer_watchdog_test: the PostgreSQL backend's answer watchdog
# (server/store/database/answer_watchdog.hpp) on a socketpair with a fake check: an answer during
# the check keeps the connection, no answer and "not running" shuts it down, "may run" waits, one
# check per database, a check refused three times in a row taken as unreachable (its warnings
# read: tests/support/log_capture.hpp, spdlog). No database server.
find_package(spdlog REQUIRED)
pingpong_test(answer_watchdog_test SOURCES answer_watchdog_test.cpp
              LIBS pingpong_store spdlog::spdlog)

# postgres_database_test: the PostgreSQL backend of the store's database seam (issue 20) against
# a throw-away server it starts itself (tests/support/postgres_server.hpp; skipped, saying why,
# without postgresql-15). Built with the backend (libpqxx-dev).
get_property(_pingpong_have_postgres GLOBAL PROPERTY PINGPONG_HAVE_POSTGRES)
if(_pingpong_have_postgres)
  pingpong_test(postgres_database_test SOURCES postgres_database_test.cpp LIBS pingpong_store)
  # postgres_schema_test: schema/postgresql/ has schema/'s migrations, they apply on a throw-away
  # server, and the tables come out column for column as SQLite's.
  pingpong_test(postgres_schema_test SOURCES postgres_schema_test.cpp
                LIBS pingpong_store SQLiteCpp)
  # postgres_store_test: the same history written into SQLite and into PostgreSQL answers every
  # query alike; the leases, their sweeps (one never waits for what another session holds; its
  # log lines read: tests/support/log_capture.hpp, spdlog) and the fence.
  pingpong_test(postgres_store_test SOURCES postgres_store_test.cpp
                LIBS pingpong_store pingpong_export pingpong_replay pingpong_strategies
                     spdlog::spdlog)
  # postgres_restart_test: the throw-away server stopped and started again under a store: the
  # writes of the outage fail saying why (or wait for it), the next ones succeed on a new
  # connection, nothing is written twice.
  # spdlog: its log lines are read (tests/support/log_capture.hpp).
  find_package(spdlog REQUIRED)
  pingpong_test(postgres_restart_test SOURCES postgres_restart_test.cpp
                LIBS pingpong_store spdlog::spdlog)
  # postgres_session_check_test: the answer watchdog's check (session_check.hpp) on a throw-away
  # server: running, idle, untracked, reused-pid and gone sessions; a silent path within the
  # budget, a refusal. With a TIMEOUT of 120 s, as postgres_network_test below.
  add_executable(postgres_session_check_test postgres_session_check_test.cpp)
  target_link_libraries(postgres_session_check_test PRIVATE pingpong_options pingpong_store
                                                            GTest::gtest GTest::gmock
                                                            GTest::gtest_main)
  gtest_discover_tests(postgres_session_check_test DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PINGPONG_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                  TIMEOUT 120)
  # postgres_network_test: the store behind a TCP proxy (tests/support/blackhole_proxy.hpp) that
  # goes silent: a read, a rally and a new connection fail as unavailable within the URL's
  # timeouts, never hang (without connect_timeout too), and the next ones succeed once it
  # forwards again; long statements the database runs outlast the answer wait. pingpong_test's
  # steps with a TIMEOUT of 120 s: a hang fails in minutes, not at ctest's default 1500 s.
  add_executable(postgres_network_test postgres_network_test.cpp)
  target_link_libraries(postgres_network_test PRIVATE pingpong_options pingpong_store
                                                      GTest::gtest GTest::gmock GTest::gtest_main)
  gtest_discover_tests(postgres_network_test DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PINGPONG_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                  TIMEOUT 120)
  # postgres_idle_transaction_test: idle_in_transaction_session_timeout on the store's connections
  # (postgres.hpp): a rally replayed after a silent path past the old session's locks, which the
  # timeout releases; the value in effect, one set elsewhere kept (0 warned of, once a URL); a
  # live session it ends is a lost connection. A TIMEOUT of 120 s, as postgres_network_test.
  add_executable(postgres_idle_transaction_test postgres_idle_transaction_test.cpp)
  target_link_libraries(postgres_idle_transaction_test PRIVATE pingpong_options pingpong_store
                                                               spdlog::spdlog GTest::gtest
                                                               GTest::gmock GTest::gtest_main)
  gtest_discover_tests(postgres_idle_transaction_test DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PINGPONG_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                  TIMEOUT 120)
endif()
