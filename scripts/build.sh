#!/usr/bin/env bash
# Installs what is missing, then configures and builds build/ (the `dev` preset).
# Usage: scripts/build.sh [cmake --build arguments, e.g. --target pingpong]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [[ ! -f build/CMakeCache.txt ]]; then
  cmake --preset dev >/dev/null
fi
cmake --build build --parallel "$(nproc)" "$@"
