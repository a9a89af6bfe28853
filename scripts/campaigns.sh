#!/usr/bin/env bash
# The long campaigns of issue 19, not part of CI or the test command (each takes from ten minutes
# to hours of a machine that should be doing nothing else):
#
#   scripts/campaigns.sh soak  [BUILD_DIR]   1,000 WebSocket watchers, 4 plan connections and a
#                                            stalled reader against `pingpong serve` for 10 min,
#                                            the server's RSS sampled every second (pingpong_soak)
#   scripts/campaigns.sh crash [BUILD_DIR]   100 × SIGKILL of `pingpong serve` during two realtime
#                                            matches and a restart, each checked (serve_test's
#                                            crash test, repeated)
#   scripts/campaigns.sh fuzz                scripts/fuzz.sh --long (≥ 10 million executions or an
#                                            hour per target)
#
# BUILD_DIR defaults to build-asan (the test build, sanitizers on) when it exists, else build.
# Overrides: PINGPONG_SOAK_SECONDS (600), PINGPONG_SOAK_WATCHERS (1000), PINGPONG_CRASH_ROUNDS
# (100). Each campaign writes its log to campaigns/<date>-<commit>-<name>.log (out of git) and
# ends with the lines to copy into docs/operations.md ("Long campaigns").
set -euo pipefail
cd "$(dirname "$0")/.."
name="${1:?usage: scripts/campaigns.sh soak|crash|fuzz [BUILD_DIR]}"
build="${2:-}"
if [[ -z "$build" ]]; then
  if [[ -d build-asan ]]; then build=build-asan; else build=build; fi
fi
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
mkdir -p campaigns
log="campaigns/$(date -u +%Y%m%dT%H%MZ)-$commit-$name.log"
echo "campaign $name: commit $commit, $build, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); log $log"

case "$name" in
  soak)
    seconds="${PINGPONG_SOAK_SECONDS:-600}"
    watchers="${PINGPONG_SOAK_WATCHERS:-1000}"
    # 1,000 watchers hold 1,000 sockets in this process and 1,000 in the server.
    ulimit -n "$(ulimit -Hn)" 2>/dev/null || true
    cmake --build "$build" --target pingpong pingpong_soak
    "$build/bin/pingpong_soak" --pingpong "$build/bin/pingpong" --seconds "$seconds" \
      --watchers "$watchers" --plan-connections 4 --stalled-readers 1 2>&1 | tee "$log"
    status=${PIPESTATUS[0]}
    echo "--- for docs/operations.md ($(date -u +%F), commit $commit, $build):"
    grep -E '^(soak:|plans:|watchers:|memory:|stalled readers:|PASS|FAIL)' "$log" || true
    exit "$status"
    ;;
  crash)
    rounds="${PINGPONG_CRASH_ROUNDS:-100}"
    cmake --build "$build" --target pingpong serve_test
    # Every round: a fresh database, two realtime matches, SIGKILL after three announced points
    # each, the file checked (integrity, every announced rally with its strikes), a restart that
    # marks both aborted and serves their rallies.
    set +e
    "$build/bin/serve_test" \
      --gtest_filter=ServeTest.KilledDuringRealtimeMatchesKeepsEveryRallyAWatcherSawEnd \
      --gtest_repeat="$rounds" 2>&1 | tee "$log"
    status=${PIPESTATUS[0]}
    set -e
    passed=$(grep -c '^\[       OK \] ServeTest.Killed' "$log" || true)
    failed=$(grep -c '^\[  FAILED  \] ServeTest.Killed.*ms)' "$log" || true)
    echo "--- for docs/operations.md ($(date -u +%F), commit $commit, $build):"
    echo "crash campaign: $rounds rounds of SIGKILL during two realtime matches and a restart: $passed passed, $failed failed"
    exit "$status"
    ;;
  fuzz)
    bash scripts/fuzz.sh --long 2>&1 | tee "$log"
    exit "${PIPESTATUS[0]}"
    ;;
  *)
    echo "campaigns: unknown campaign \"$name\" (soak, crash or fuzz)" >&2
    exit 2
    ;;
esac
