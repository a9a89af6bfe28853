#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each for a
# bounded time: first the regression inputs (tests/fuzz/regressions/<target>/, each a past
# finding that must stay fixed), then fuzzing from the seed corpus (tests/fuzz/corpus/<target>/).
# New inputs go to a scratch corpus in build-fuzz/, never into the repository.
#   scripts/fuzz.sh [SECONDS_PER_TARGET (default 20)] [TARGET...]
# Exit status: non-zero when a target crashed, leaked, hung or failed to build. Findings are in
# build-fuzz/artifacts/<target>/; the executions per target are printed in a table at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
bash scripts/setup.sh fuzz
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPINGPONG_FUZZ=ON -DPINGPONG_BUILD_TESTS=OFF -DPINGPONG_BUILD_BENCH=OFF >/dev/null
targets=("$@")
if ((${#targets[@]} == 0)); then
  mapfile -t targets < <(sed -n 's/^pingpong_fuzz_target(\([a-z_]*\).*/\1/p' tests/fuzz/CMakeLists.txt)
fi
cmake --build build-fuzz --target "${targets[@]}" -j "$(nproc)"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
summary=()
for t in "${targets[@]}"; do
  bin="build-fuzz/bin/$t"
  art="build-fuzz/artifacts/$t/"
  scratch="build-fuzz/corpus/$t"
  mkdir -p "$art" "$scratch"
  if [[ -d "tests/fuzz/regressions/$t" ]] && compgen -G "tests/fuzz/regressions/$t/*" >/dev/null; then
    if ! "$bin" -artifact_prefix="$art" tests/fuzz/regressions/"$t"/* >"build-fuzz/$t.regressions.log" 2>&1; then
      echo "fuzz: $t fails on a regression input (build-fuzz/$t.regressions.log)" >&2
      status=1
    fi
  fi
  log="build-fuzz/$t.log"
  if "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
      -print_final_stats=1 -dict=tests/fuzz/json.dict -artifact_prefix="$art" "$scratch" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
    echo "fuzz: $t FAILED; last lines of $log:" >&2
    tail -n 30 "$log" >&2
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  summary+=("$(printf '%-26s %-7s %12s %8s' "$t" "$result" "${runs:-?}" "${cov:-?}")")
done
printf '%-26s %-7s %12s %8s\n' target result executions coverage
printf '%s\n' "${summary[@]}"
exit $status
