#!/usr/bin/env bash
# Builds mimic and runs every test (CTest over doctest). Face tests read ../shared/data/faces;
# where it is absent CTest marks them "***Skipped" and lists them under "did not run".
set -euo pipefail
cd "$(dirname "$0")/.."
# The README's still-image tables must be what scripts/readme_tables.py writes from docs/*.json:
# a figure that drifts from its bench fails here, with the diff.
bash scripts/deps.sh
python3 scripts/readme_tables.py --check
bash scripts/build.sh
cd build && ctest --output-on-failure -j2
