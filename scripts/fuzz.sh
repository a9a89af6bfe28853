#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each: first the
# regression inputs (tests/fuzz/regressions/<target>/, each a past finding that must stay fixed),
# then fuzzing from the seed corpus (tests/fuzz/corpus/<target>/).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET (default 20)] [TARGET...]     the short run (CI)
#   scripts/fuzz.sh --long [TARGET...]                                 a campaign (not CI)
#
# Short run: SECONDS per target; new inputs go to a scratch corpus in build-fuzz/corpus/, never
# into the repository.
# Long run: per target until PINGPONG_FUZZ_RUNS executions (default 10,000,000) or
# PINGPONG_FUZZ_SECONDS (default 3600) have passed, whichever comes first; the corpus lives in
# PINGPONG_FUZZ_CORPUS (default build-fuzz/long-corpus/<target>/, out of git) and grows from one
# campaign to the next: after each run it is minimised with -merge=1 (what keeps the coverage).
# Every finding (crash-, leak-, timeout-, oom- input) is copied into
# tests/fuzz/regressions/<target>/ so that, once fixed, the short run replays it for ever (commit
# it with the fix). The table at the end (also build-fuzz/long-results.txt, with the date and the
# commit) is what docs/operations.md records.
#
# Exit status: non-zero when a target crashed, leaked, hung or failed to build. Findings are in
# build-fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
long=0
if [[ "${1:-}" == "--long" ]]; then
  long=1
  shift
fi
seconds=20
if ((long == 0)) && [[ "${1:-}" =~ ^[0-9]+$ ]]; then
  seconds="$1"
  shift
fi
runs="${PINGPONG_FUZZ_RUNS:-10000000}"
if ((long == 1)); then seconds="${PINGPONG_FUZZ_SECONDS:-3600}"; fi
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
common=(-timeout=10 -rss_limit_mb=2048 -max_len=16384 -dict=tests/fuzz/json.dict)
status=0
summary=()
for t in "${targets[@]}"; do
  bin="build-fuzz/bin/$t"
  art="build-fuzz/artifacts/$t/"
  mkdir -p "$art"
  if [[ -d "tests/fuzz/regressions/$t" ]] && compgen -G "tests/fuzz/regressions/$t/*" >/dev/null; then
    if ! "$bin" -artifact_prefix="$art" tests/fuzz/regressions/"$t"/* >"build-fuzz/$t.regressions.log" 2>&1; then
      echo "fuzz: $t fails on a regression input (build-fuzz/$t.regressions.log)" >&2
      status=1
    fi
  fi
  if ((long == 0)); then
    scratch="build-fuzz/corpus/$t"
    log="build-fuzz/$t.log"
    mkdir -p "$scratch"
    limits=(-max_total_time="$seconds")
  else
    scratch="${PINGPONG_FUZZ_CORPUS:-build-fuzz/long-corpus}/$t"
    log="build-fuzz/$t.long.log"
    mkdir -p "$scratch"
    limits=(-runs="$runs" -max_total_time="$seconds")
  fi
  started=$(date +%s)
  if "$bin" "${limits[@]}" "${common[@]}" -print_final_stats=1 -artifact_prefix="$art" \
      "$scratch" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
    echo "fuzz: $t FAILED; last lines of $log:" >&2
    tail -n 30 "$log" >&2
  fi
  elapsed=$(($(date +%s) - started))
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  size=""
  if ((long == 1)); then
    # Minimise: merge the grown corpus (and the seeds) into a fresh folder, keep that.
    merged="$scratch.merged"
    rm -rf "$merged"
    mkdir -p "$merged"
    if "$bin" -merge=1 "${common[@]}" "$merged" "$scratch" "tests/fuzz/corpus/$t" \
        >"build-fuzz/$t.merge.log" 2>&1; then
      rm -rf "$scratch"
      mv "$merged" "$scratch"
    else
      echo "fuzz: $t: the merge failed (build-fuzz/$t.merge.log); the corpus is kept as it was" >&2
      rm -rf "$merged"
    fi
    size=$(find "$scratch" -type f | wc -l)
    # Findings become regression inputs (to be committed with their fix).
    for f in "$art"crash-* "$art"leak-* "$art"timeout-* "$art"oom-*; do
      [[ -e "$f" ]] || continue
      mkdir -p "tests/fuzz/regressions/$t"
      cp -n "$f" "tests/fuzz/regressions/$t/$(basename "$f")"
      echo "fuzz: $t: finding $(basename "$f") copied to tests/fuzz/regressions/$t/" >&2
    done
  fi
  summary+=("$(printf '%-26s %-7s %12s %8s %8s %8s' "$t" "$result" "${executed:-?}" "${cov:-?}" \
    "${elapsed}" "${size:--}")")
done
header="$(printf '%-26s %-7s %12s %8s %8s %8s' target result executions coverage seconds corpus)"
printf '%s\n' "$header" "${summary[@]}"
if ((long == 1)); then
  {
    echo "# $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')," \
      "runs ≤ $runs, ≤ $seconds s per target, $(nproc) cores"
    printf '%s\n' "$header" "${summary[@]}"
  } >>build-fuzz/long-results.txt
  echo "(appended to build-fuzz/long-results.txt)"
fi
exit $status
