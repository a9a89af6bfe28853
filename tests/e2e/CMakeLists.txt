# Browser end-to-end tests of the dashboard (web/): the real `pingpong serve` driven through
# Debian's Chromium by playwright-core (tests/e2e/run.mjs, with wrist.mjs, eyes.mjs,
# export.mjs, replay.mjs and contract.mjs: every answer and WebSocket message validated by ajv against the
# server's OpenAPI and AsyncAPI documents). They need node, /usr/bin/chromium and
# tests/e2e/node_modules with playwright-core, ajv and ajv-formats (`npm ci` here;
# scripts/setup.sh).
# PINGPONG_REQUIRE_E2E=ON (scripts/test.sh sets it) turns a skip into a configure error, so
# that the test command cannot pass without having run the browser tests.
option(PINGPONG_REQUIRE_E2E "Fail the configure when the browser tests cannot run" OFF)
if(PINGPONG_REQUIRE_E2E)
  set(_e2e_skip FATAL_ERROR)
else()
  set(_e2e_skip STATUS)
endif()
find_program(PINGPONG_NODE node)
set(PINGPONG_CHROMIUM /usr/bin/chromium)
set(_e2e_dir ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT PINGPONG_NODE)
  message(${_e2e_skip} "e2e_dashboard skipped: node not found (scripts/setup.sh installs it)")
elseif(NOT EXISTS ${PINGPONG_CHROMIUM})
  message(${_e2e_skip} "e2e_dashboard skipped: ${PINGPONG_CHROMIUM} not found (scripts/setup.sh installs chromium)")
elseif(NOT EXISTS ${_e2e_dir}/node_modules/playwright-core OR NOT EXISTS ${_e2e_dir}/node_modules/ajv
       OR NOT EXISTS ${_e2e_dir}/node_modules/ajv-formats)
  message(${_e2e_skip} "e2e_dashboard skipped: ${_e2e_dir}/node_modules is missing or incomplete (run `npm ci` in tests/e2e)")
else()
  add_test(NAME e2e_dashboard
           COMMAND ${PINGPONG_NODE} run.mjs --bin $<TARGET_FILE:pingpong>
                   --web ${CMAKE_SOURCE_DIR}/web --artifacts ${CMAKE_BINARY_DIR}/e2e-artifacts
           WORKING_DIRECTORY ${_e2e_dir})
  set_tests_properties(e2e_dashboard PROPERTIES TIMEOUT 600 LABELS e2e)
endif()
