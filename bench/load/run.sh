#!/usr/bin/env bash
# The HTTP load benchmark (docs/server.md): starts `pingpong serve` on a free loopback port with
# a scratch database, drives POST /api/plan (paper preset, examples/case1_plan.json) with wrk
# and with load_bench at a few concurrencies, then stops the server with SIGTERM.
# Usage: bench/load/run.sh BUILD_DIR [seconds per run, default 10] [extra `serve` arguments…]
set -euo pipefail
build="${1:?usage: bench/load/run.sh BUILD_DIR [seconds] [serve args…]}"
seconds="${2:-10}"
shift $(( $# >= 2 ? 2 : 1 ))
here="$(cd "$(dirname "$0")" && pwd)"
scratch="$(mktemp -d)"
trap 'kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; rm -rf "$scratch"' EXIT
# --rate-limit 0: one client asking as fast as it can is the point here (docs/operations.md).
"$build/bin/pingpong" serve --port 0 --db "$scratch/load.db" --web "" --rate-limit 0 "$@" \
  >"$scratch/out" 2>"$scratch/err" &
server=$!
for _ in $(seq 100); do grep -q dashboard "$scratch/out" 2>/dev/null && break; sleep 0.1; done
url="$(sed -n 's/^dashboard: \(http:\/\/[^/]*\)\/.*/\1/p' "$scratch/out")"
[[ -n "$url" ]] || { cat "$scratch/err"; exit 1; }
echo "server: $url ($(head -1 "$scratch/err" | sed 's/.*serving on //'))"
echo "machine: $(nproc) cores; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
# The server's CPU time (user + system, in clock ticks) from /proc: with other work on the
# machine, CPU per request says what the server costs whatever its share of the cores.
ticks() { awk '{print $14 + $15}' "/proc/$server/stat"; }
hz="$(getconf CLK_TCK)"
for c in 1 4 8 16; do
  echo "--- wrk, 1 thread, $c connections, ${seconds}s"
  before="$(ticks)"
  TIMEFORMAT="wrk CPU: %U s user + %S s system"
  { time wrk -t1 -c"$c" -d"${seconds}s" -s "$here/plan.lua" "$url/api/plan" >"$scratch/wrk"; } 2>&1
  after="$(ticks)"
  grep -E 'Non-2xx|errors:|^p|requests/s' "$scratch/wrk"
  requests="$(sed -n 's/^requests\/s: //p' "$scratch/wrk")"
  awk -v t="$((after - before))" -v hz="$hz" -v r="$requests" -v s="$seconds" \
    'BEGIN { printf "server CPU: %.1f s, %.0f us per request\n", t / hz, 1e6 * t / hz / (r * s) }'
done
if [[ -x "$build/bin/load_bench" ]]; then
  port="${url##*:}"
  for c in 4 8; do
    echo "--- load_bench, $c connections, ${seconds}s"
    "$build/bin/load_bench" --port "$port" --connections "$c" --seconds "$seconds"
  done
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
