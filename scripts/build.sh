#!/usr/bin/env bash
# Installs what is missing (scripts/setup.sh dev), then configures and builds build/ (the `dev` preset).
# Usage: scripts/build.sh [cmake --build arguments, e.g. --target pingpong]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh dev
if [[ ! -f build/CMakeCache.txt ]]; then
  cmake --preset dev >/dev/null
fi
cmake --build build --parallel "$(nproc)" "$@"
