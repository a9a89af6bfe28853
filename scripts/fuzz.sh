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
# PINGPONG_FUZZ_BUILD (default build-fuzz) is the build folder: a second campaign on other
# targets can run beside a first in its own folder. In the long mode each target's row is
# appended to build-fuzz/long-results.txt as soon as its run ends (so a campaign cut short keeps
# what it did), under a header line naming the date, the commit and the build folder.
#
# Exit status: non-zero when a target crashed, leaked, hung or failed to build. Findings are in
# <build folder>/artifacts/<target>/.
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
build="${PINGPONG_FUZZ_BUILD:-build-fuzz}"
bash scripts/setup.sh fuzz
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPINGPONG_FUZZ=ON -DPINGPONG_BUILD_TESTS=OFF -DPINGPONG_BUILD_BENCH=OFF >/dev/null
targets=("$@")
if ((${#targets[@]} == 0)); then
  mapfile -t targets < <(sed -n 's/^pingpong_fuzz_target(\([a-z_]*\).*/\1/p' tests/fuzz/CMakeLists.txt)
fi
cmake --build "$build" --target "${targets[@]}" -j "$(nproc)"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# -timeout is wall-clock: on a loaded machine a starved process can pass it without a hang (a
# campaign beside builds once "found" a 14 KB input that runs in 0.18 s). PINGPONG_FUZZ_TIMEOUT
# raises it for such a run.
common=(-timeout="${PINGPONG_FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 -max_len=16384
        -dict=tests/fuzz/json.dict)
status=0
summary=()
header="$(printf '%-26s %-7s %12s %8s %8s %8s' target result executions coverage seconds corpus)"
if ((long == 1)); then
  mkdir -p build-fuzz
  {
    echo "# $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')," \
      "runs ≤ $runs, ≤ $seconds s per target, $(nproc) cores, $build: ${targets[*]}"
    echo "$header"
  } >>build-fuzz/long-results.txt
fi
for t in "${targets[@]}"; do
  bin="$build/bin/$t"
  art="$build/artifacts/$t/"
  mkdir -p "$art"
  if [[ -d "tests/fuzz/regressions/$t" ]] && compgen -G "tests/fuzz/regressions/$t/*" >/dev/null; then
    if ! "$bin" -artifact_prefix="$art" tests/fuzz/regressions/"$t"/* >"$build/$t.regressions.log" 2>&1; then
      echo "fuzz: $t fails on a regression input ($build/$t.regressions.log)" >&2
      status=1
    fi
  fi
  if ((long == 0)); then
    scratch="$build/corpus/$t"
    log="$build/$t.log"
    mkdir -p "$scratch"
    limits=(-max_total_time="$seconds")
  else
    scratch="${PINGPONG_FUZZ_CORPUS:-build-fuzz/long-corpus}/$t"
    log="$build/$t.long.log"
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
        >"$build/$t.merge.log" 2>&1; then
      rm -rf "$scratch"
      mv "$merged" "$scratch"
    else
      echo "fuzz: $t: the merge failed ($build/$t.merge.log); the corpus is kept as it was" >&2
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
  row="$(printf '%-26s %-7s %12s %8s %8s %8s' "$t" "$result" "${executed:-?}" "${cov:-?}" \
    "${elapsed}" "${size:--}")"
  summary+=("$row")
  if ((long == 1)); then echo "$row" >>build-fuzz/long-results.txt; fi
done
printf '%s\n' "$header" "${summary[@]}"
if ((long == 1)); then echo "(appended to build-fuzz/long-results.txt)"; fi
exit $status
