#!/usr/bin/env bash
# Installs every Debian package pingpong needs, only when missing.
# Safe to run again; used by the README's commands, .ci/run and docker/.
set -euo pipefail

# PINGPONG_SETUP=runtime: only what the built server needs to run (docker/Dockerfile's last
# stage); tests/docker checks this list against the libraries the binary links.
RUNTIME_PACKAGES=(libsqlite3-0 libspdlog1.10 libfmt9 sqlite3 curl ca-certificates)
if [[ "${PINGPONG_SETUP:-build}" == "runtime" ]]; then
  PACKAGES=("${RUNTIME_PACKAGES[@]}")
  PINGPONG_E2E_DEPS=0
  PINGPONG_BENCH_DEPS=0
else
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libboost-dev libboost-system-dev
  libsqlite3-dev sqlite3 libsqlitecpp-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
fi
# The dashboard's browser tests (tests/e2e): Debian's Chromium, driven by playwright-core.
if [[ "${PINGPONG_E2E_DEPS:-1}" == "1" ]]; then
  PACKAGES+=(chromium)
  # Node.js and npm only when the machine has none (a Node.js of its own counts).
  if ! command -v npm >/dev/null 2>&1; then PACKAGES+=(nodejs npm); fi
fi
# Load benchmarks (bench/load): wrk.
if [[ "${PINGPONG_BENCH_DEPS:-1}" == "1" ]]; then
  PACKAGES+=(wrk)
fi
# Benchmark-only peer optimiser (bench/peer): pagmo2.
if [[ "${PINGPONG_BENCH_DEPS:-1}" == "1" ]]; then
  PACKAGES+=(libpagmo-dev)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The e2e tool chain (tests/e2e: playwright-core, pinned by its package-lock.json), only when
# missing. Without it the e2e test is skipped at configure time, with a message saying why.
if [[ "${PINGPONG_E2E_DEPS:-1}" == "1" ]]; then
  E2E_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/e2e"
  if [[ -f "$E2E_DIR/package-lock.json" && ! -d "$E2E_DIR/node_modules/playwright-core" ]] &&
     command -v npm >/dev/null 2>&1; then
    echo "setup: installing the e2e tool chain (npm ci in tests/e2e)" >&2
    if ! (cd "$E2E_DIR" && npm ci --no-audit --no-fund --loglevel=error >/dev/null); then
      echo "setup: warning: npm ci in tests/e2e failed; the e2e test will be skipped" >&2
    fi
  fi
fi
