#!/usr/bin/env bash
# Builds mimic and runs every test (CTest over doctest). Face tests read ../shared/data/faces
# and say they were skipped where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build && ctest --output-on-failure -j2
