#!/usr/bin/env bash
# All the tests: installs what is missing, builds everything in build/ (warnings are errors),
# and runs every test through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 600
