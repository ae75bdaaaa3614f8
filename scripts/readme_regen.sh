#!/usr/bin/env bash
# Re-makes every table and picture of README.md from scratch: builds mimic, runs each README
# command that writes into docs/ (its ```sh blocks, as `readme_tables.py --commands` lists them),
# makes the pictures, then writes the tables from the new docs/*.json. Needs ../shared; about an
# hour on 2 cores, so not in CI, where `readme_tables.py --check` (scripts/test.sh) instead fails
# when a table differs from its file or a file has no command shown.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p build
python3 scripts/readme_tables.py --commands > build/readme_commands.sh
bash -euo pipefail build/readme_commands.sh

# The pictures: one fit against two on c01 ("Why two fits beat one"), the video's per-frame plots
# ("Measured on the shared video"), and mimic view's two screenshots ("Seeing it").
C=../shared/data/faces/c01_jaw_open_A-id0_B-id1
./build/mimic -q transfer -r $C/A_neutral.obj -t $C/B_expr_depth.png --camera $C/camera.json \
  --base-ref $C/A_landmarks.txt --base-target $C/B_landmarks.txt -o out/c01/R.obj
./build/mimic -q transfer -r $C/A_neutral.obj -t $C/B_expr_depth.png --camera $C/camera.json \
  --base-ref $C/A_landmarks.txt --base-target $C/B_landmarks.txt \
  --target-neutral $C/B_neutral_depth.png --base-target-neutral $C/B_landmarks_neutral.txt -o out/c01n/R.obj
./build/mimic -q picture --truth $C/A_expr_groundtruth.obj --reference $C/A_neutral.obj \
  out/c01/R.obj out/c01n/R.obj --title "one fit" --title "two fits" -o docs/img/two_fits_c01.png
for b in noisy; do
  rsvg-convert -w 1000 -b white docs/bench_sequences-s01_talk_A-id0_B-id1-$b.svg -o docs/img/sequence_s01_$b.png
done
bash scripts/view_pictures.sh
python3 scripts/readme_tables.py
