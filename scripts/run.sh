#!/usr/bin/env bash
# The main job: installs only what building and serving need (scripts/setup.sh run), builds the
# server alone, optimised (the `release` preset, build-release/: no tests, no benchmarks), then
# runs it (`pingpong serve`) with the dashboard on loopback and prints its URL (with the coach
# token) once it listens:
#   dashboard: http://127.0.0.1:8080/?token=…
# Defaults: the database data/pingpong.db (data/ is created), the dashboard web/. Arguments are
# passed on to `pingpong serve` (e.g. --port 9000, --coach-token T, --threads 4). Ctrl-C stops
# it cleanly (running matches are marked stopped, the database is closed).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh run >&2
if [[ ! -f build-release/CMakeCache.txt ]]; then
  cmake --preset release -DPINGPONG_BUILD_BENCH=OFF >/dev/null
fi
cmake --build build-release --parallel "$(nproc)" --target pingpong >&2
defaults=()
[[ " $* " == *" --db"* ]] || { mkdir -p data; defaults+=(--db data/pingpong.db); }
[[ " $* " == *" --web"* ]] || defaults+=(--web web/)
exec build-release/bin/pingpong serve "${defaults[@]}" "$@"
