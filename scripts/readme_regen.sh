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

# The pictures that no such block makes: the video's per-frame plot ("Measured on the shared
# video"), and mimic view's two screenshots ("Seeing it").
rsvg-convert -w 1000 -b white docs/bench_sequences-s01_talk_A-id0_B-id1-noisy.svg -o docs/img/sequence_s01_noisy.png
bash scripts/view_pictures.sh
python3 scripts/readme_tables.py
