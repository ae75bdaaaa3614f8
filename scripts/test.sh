#!/usr/bin/env bash
# Builds mimic and runs every test (CTest over doctest). Face tests read ../shared/data/faces;
# where it is absent CTest marks them "***Skipped" and lists them under "did not run".
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build && ctest --output-on-failure -j2
