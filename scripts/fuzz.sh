#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan into build-fuzz/ and runs each
# for a fixed time: `bash scripts/fuzz.sh [SECONDS] [TARGET...]` (default 60 s, every target;
# CI runs 30,000 inputs each, .ci/run). FUZZ_BUILD=dir builds elsewhere (two people fuzzing in one tree).
# The mutations follow FUZZ_SEED (default 1; 0 draws a new one each run, for exploring).
# FUZZ_RUNS=N runs each target for N inputs instead of a time, from its seeds alone (a fresh
# corpus): the same inputs on every machine, so CI (.ci/run) finds exactly what a run here does.
# Each starts from its seeds in fuzz/corpus/<target>/ (kept) and grows $FUZZ_BUILD/corpus/<target>/
# (not kept). A finding (crash, hang over 10 s, sanitizer report, more than 2 GB allocated)
# stops the script with a non-zero status, its input in $FUZZ_BUILD/findings/<target>/: keep it
# under tests/regress/<target>/ with the fix, where CTest replays it.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(mesh cloud depth camera base_points spec frame_pattern)
build=${FUZZ_BUILD:-build-fuzz}
seed=${FUZZ_SEED:-1}
bash scripts/deps.sh
# -O1 -g1, as the sanitized suite: about half the compile time of -O2 -g, which in CI is most
# of this script's cost, and line numbers are all a report needs.
launcher=(); command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++ -DMIMIC_FUZZ=ON -DBUILD_TESTING=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
budget=(-max_total_time="$seconds")
if [ -n "${FUZZ_RUNS:-}" ]; then
  budget=(-runs="$FUZZ_RUNS")
  rm -rf "$build/corpus"
fi
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t" "$build/findings/$t"
  log="$build/fuzz_$t.log"
  # -malloc_limit_mb: one allocation over 2 GB is a finding, the resource bounds' test.
  if ! "$build/fuzz/fuzz_$t" "${budget[@]}" -seed="$seed" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/findings/$t/" \
      "$build/corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    echo "fuzz_$t: FINDING, input in $build/findings/$t/ (log: $log)" >&2
    exit 1
  fi
  echo "fuzz_$t: $(grep -o 'number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$') executions, no finding"
done
