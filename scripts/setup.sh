#!/usr/bin/env bash
# Installs the Debian packages (and the npm tool chain) pingpong needs for one job, only when
# missing. Safe to run again; used by the README's two commands, .ci/run and docker/.
#
#   scripts/setup.sh [MODE]        (or PINGPONG_SETUP=MODE; default: run)
#
#   runtime  only what the built server needs to run (docker/Dockerfile's last stage);
#            tests/docker checks this list against the libraries the binary links
#   run      what building and serving need (scripts/run.sh): compiler, CMake, the libraries
#            (libpqxx-dev: the store's PostgreSQL backend, used only with --db postgresql://…)
#   dev      run + GoogleTest, Google Benchmark and PostgreSQL 15 (scripts/build.sh: the whole
#            dev build and its tests)
#   fuzz     run + clang and its libFuzzer/sanitizer runtime (scripts/fuzz.sh)
#   test     dev + fuzz + the browser tests' tool chain: Debian's Chromium, a Node.js and npm
#            (the machine's own when it has one, else Debian's), playwright-core by `npm ci`
#            (scripts/test.sh, CI)
#   bench    test + wrk (bench/load) and pagmo2 (bench/peer)
set -euo pipefail
mode="${1:-${PINGPONG_SETUP:-run}}"

RUNTIME_PACKAGES=(libsqlite3-0 libspdlog1.10 libfmt9 libpqxx-6.4 sqlite3 curl ca-certificates)
RUN_PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libboost-dev libboost-system-dev
  libsqlite3-dev sqlite3 libsqlitecpp-dev libspdlog-dev
  libpqxx-dev
)
# postgresql-15: the server the PostgreSQL store tests start for themselves (initdb in a temporary
# folder); none is configured or started for the machine.
DEV_PACKAGES=(libgtest-dev libgmock-dev libbenchmark-dev postgresql-15)
# clang 14 is Debian 12's; libclang-rt-14-dev holds libFuzzer and clang's ASan/UBSan runtimes.
FUZZ_PACKAGES=(clang libclang-rt-14-dev)
E2E_PACKAGES=(chromium)
BENCH_PACKAGES=(wrk libpagmo-dev)

e2e=0
case "$mode" in
  runtime) PACKAGES=("${RUNTIME_PACKAGES[@]}") ;;
  run) PACKAGES=("${RUN_PACKAGES[@]}") ;;
  dev) PACKAGES=("${RUN_PACKAGES[@]}" "${DEV_PACKAGES[@]}") ;;
  fuzz) PACKAGES=("${RUN_PACKAGES[@]}" "${FUZZ_PACKAGES[@]}") ;;
  test | bench)
    PACKAGES=("${RUN_PACKAGES[@]}" "${DEV_PACKAGES[@]}" "${FUZZ_PACKAGES[@]}" "${E2E_PACKAGES[@]}")
    e2e=1
    # Node.js and npm only when the machine has none (a Node.js of its own counts).
    if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
      PACKAGES+=(nodejs npm)
    fi
    if [[ "$mode" == "bench" ]]; then PACKAGES+=("${BENCH_PACKAGES[@]}"); fi
    ;;
  *)
    echo "setup: unknown mode '$mode' (runtime, run, dev, fuzz, test or bench)" >&2
    exit 2
    ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "setup ($mode): installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The browser tests' tool chain (tests/e2e: playwright-core, pinned by its package-lock.json to
# a release that supports Debian 12's Node.js 18; ajv and ajv-formats, the JSON Schema validator
# of the contract checks), when any is missing or not the locked version.
if ((e2e)); then
  E2E_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/e2e"
  stale=""
  for pkg in playwright-core ajv ajv-formats; do
    want=$(sed -n "/\"node_modules\/$pkg\"/,/}/s/.*\"version\": \"\([^\"]*\)\".*/\1/p" \
           "$E2E_DIR/package-lock.json" | head -1)
    have=""
    if [[ -f "$E2E_DIR/node_modules/$pkg/package.json" ]]; then
      have=$(sed -n 's/^ *"version": "\([^"]*\)".*/\1/p' \
             "$E2E_DIR/node_modules/$pkg/package.json" | head -1)
    fi
    if [[ "$have" != "$want" ]]; then stale+=" $pkg $want"; fi
  done
  if [[ -n "$stale" ]]; then
    echo "setup: installing the e2e tool chain (npm ci in tests/e2e:$stale)" >&2
    (cd "$E2E_DIR" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
fi
