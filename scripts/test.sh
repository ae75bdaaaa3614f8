#!/usr/bin/env bash
# Builds mimic and runs every test (CTest over doctest). Face tests read ../shared/data/faces;
# where it is absent CTest marks them "***Skipped" and lists them under "did not run".
#   --sanitize  builds with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/
#               instead (RelWithDebInfo) and runs the same suite there; any report fails.
set -euo pipefail
cd "$(dirname "$0")/.."
# The README's still-image tables must be what scripts/readme_tables.py writes from docs/*.json:
# a figure that drifts from its bench fails here, with the diff.
bash scripts/deps.sh
python3 scripts/readme_tables.py --check
case "${1:-}" in
  "") bash scripts/build.sh
      cd build && ctest --output-on-failure -j2 ;;
  --sanitize)
      bash scripts/deps.sh
      # -O1 -g1: half the compile time of -O2 -g, and line numbers are all a report needs.
      launcher=(); command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
      cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DMIMIC_SANITIZE=ON "${launcher[@]}" >/dev/null
      cmake --build build-asan -j"$(nproc)"
      # Leaks are reported at exit (detect_leaks); suppressions name third-party false positives
      # only, each with its reason (scripts/lsan.supp).
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0"
      export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
      export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
      # OpenMP threads spinning at a parallel region's end cost the other test's core.
      export OMP_WAIT_POLICY=passive
      cd build-asan && ctest --output-on-failure -j2 ;;
  *) echo "usage: bash scripts/test.sh [--sanitize]" >&2; exit 2 ;;
esac
