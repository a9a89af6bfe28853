# server/store: the SQLite store (issue 7). The migrations in schema/NNNN_name.sql (and their
# PostgreSQL versions in schema/postgresql/, issue 20) are compiled
# into the library (migrations.cpp, generated at configure time), so the program needs no files
# beside it at run time.
find_package(SQLiteCpp REQUIRED)

# pingpong_migration_entries(OUT GLOB WHERE): the C++ initialisers of the migrations GLOB finds,
# checked to be numbered 0001, 0002, … without gaps.
function(pingpong_migration_entries out pattern where)
  file(GLOB files CONFIGURE_DEPENDS "${pattern}")
  # Editing a migration re-runs the configure step (the SQL is read into migrations.cpp there).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${files})
  list(SORT files)
  set(entries "")
  set(expected 1)
  foreach(file IN LISTS files)
    get_filename_component(name "${file}" NAME)
    string(SUBSTRING "${name}" 0 4 number)
    math(EXPR number "${number}")  # drops the leading zeros
    if(NOT number EQUAL expected)
      message(FATAL_ERROR "${where}: migration ${name} is number ${number}, expected ${expected} "
                          "(migrations are numbered 0001, 0002, … without gaps)")
    endif()
    file(READ "${file}" sql)
    string(FIND "${sql}" ")pingpong_sql\"" clash)
    if(NOT clash EQUAL -1)
      message(FATAL_ERROR "${where}${name} contains the raw-string delimiter )pingpong_sql\"")
    endif()
    string(APPEND entries
           "    {${number}, \"${name}\", R\"pingpong_sql(${sql})pingpong_sql\"},\n")
    math(EXPR expected "${expected} + 1")
  endforeach()
  if(files STREQUAL "")
    message(FATAL_ERROR "${where} holds no migrations")
  endif()
  set(${out} "${entries}" PARENT_SCOPE)
endfunction()
pingpong_migration_entries(PINGPONG_MIGRATION_ENTRIES
                           "${PROJECT_SOURCE_DIR}/schema/[0-9][0-9][0-9][0-9]_*.sql" "schema/")
pingpong_migration_entries(PINGPONG_POSTGRES_MIGRATION_ENTRIES
                           "${PROJECT_SOURCE_DIR}/schema/postgresql/[0-9][0-9][0-9][0-9]_*.sql"
                           "schema/postgresql/")
configure_file(migrations.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp" @ONLY)

# The store knows nothing of the API (issue 18): it links the engine and nlohmann's JSON (for the
# blobs it keeps), not pingpong_api.
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
add_library(pingpong_store
  database/sqlite.cpp
  database/answer_watchdog.cpp  # no libpq: unit-tested without PostgreSQL
  store.cpp
  store_open.cpp
  store_leases.cpp
  store_notices.cpp
  store_copy.cpp
  writer_thread.cpp
  match_writer.cpp
  store_queries.cpp
  store_stats.cpp
  store_training.cpp
  store_settings.cpp
  columns.cpp
  page_tokens.cpp
  store_events.cpp
  match_filter.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp"
)
add_library(pingpong::store ALIAS pingpong_store)
target_link_libraries(pingpong_store PUBLIC pingpong_engine nlohmann_json::nlohmann_json
                                     PRIVATE pingpong_options SQLiteCpp spdlog::spdlog)

# The PostgreSQL backend of the database seam (issue 20), with -DPINGPONG_POSTGRES=ON (Debian's
# libpqxx-dev); PINGPONG_HAVE_POSTGRES tells the code and the tests.
if(PINGPONG_POSTGRES)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
  pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)  # PQconninfoParse: the URL's password
  target_sources(pingpong_store PRIVATE database/postgres.cpp database/session_check.cpp)
  target_link_libraries(pingpong_store PRIVATE PkgConfig::PQXX PkgConfig::PQ)
  target_compile_definitions(pingpong_store PUBLIC PINGPONG_HAVE_POSTGRES=1)
  set_property(GLOBAL PROPERTY PINGPONG_HAVE_POSTGRES ON)
  message(STATUS "libpqxx ${PQXX_VERSION}: the store's PostgreSQL backend is built")
endif()
