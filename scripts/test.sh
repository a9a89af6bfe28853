#!/usr/bin/env bash
# All the tests (the README's test command, and CI's through .ci/run). Installs what is missing,
# builds everything ONCE, with AddressSanitizer and UndefinedBehaviorSanitizer (the `asan`
# preset: optimised, line tables, warnings are errors) in build-asan/, runs every ctest test there
# (unit and integration tests, the server in process and as a child, the browser end-to-end
# tests, the docker/ checks), then the libFuzzer targets for a bounded time each (scripts/fuzz.sh,
# clang, in build-fuzz/). PINGPONG_FUZZ_SECONDS sets that time (default 20; 0 skips fuzzing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
if [[ ! -f build-asan/CMakeCache.txt ]]; then
  cmake --preset asan -DPINGPONG_REQUIRE_E2E=ON >/dev/null
fi
cmake --build build-asan --parallel "$(nproc)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)" --timeout 900
seconds="${PINGPONG_FUZZ_SECONDS:-20}"
if [[ "$seconds" != "0" ]]; then
  bash scripts/fuzz.sh "$seconds"
fi
