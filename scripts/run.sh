#!/usr/bin/env bash
# The main job: builds what is needed, then simulates the paper's case-1 ball
# (examples/case1_ball.json) and prints the answer. Arguments replace the request file.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh --target pingpong >&2
exec build/bin/pingpong simulate "${1:-examples/case1_ball.json}"
