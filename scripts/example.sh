#!/usr/bin/env bash
# Builds mimic and runs the bundled example: the slides' circle fitted to a heart line.
# Writes out/heart/R.obj, its companions, one SVG per iteration and a PNG of the last.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/mimic transfer \
  --reference assets/heart/circle.obj --target assets/heart/heart.ply \
  --base-ref assets/heart/base_circle.txt --base-target assets/heart/base_heart.txt \
  --pipeline seed --radius 0.25 --svg out/heart --out out/heart/R.obj
echo "pictures: out/heart/iteration_0[1-6].svg and out/heart/iteration_06.png"
