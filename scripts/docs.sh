#!/usr/bin/env bash
# Re-makes every bench file, table and picture of the docs (README.md and docs/*.md) from
# scratch, into docs/: builds mimic, runs each command the pages show that writes a bench file or
# a picture (their ```sh blocks, as `readme_tables.py --commands --into docs` lists them: shown,
# they write into out/, here into docs/), makes the pictures no such block makes, then writes the
# tables from the new docs/*.json. Needs ../shared; about an hour on 2 cores, so not in CI, where
# `readme_tables.py --check` (scripts/test.sh) instead fails when a table differs from its file or
# a file has no command shown.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out docs/img
python3 scripts/readme_tables.py --commands --into docs > out/docs_commands.sh
bash -euo pipefail out/docs_commands.sh

# The pictures that no such block makes: the video's per-frame plot (docs/video.md), and
# mimic view's two screenshots (docs/viewer.md).
rsvg-convert -w 1000 -b white docs/bench_sequences-s01_talk_A-id0_B-id1-noisy.svg -o docs/img/sequence_s01_noisy.png
bash scripts/view_pictures.sh docs/img
python3 scripts/readme_tables.py
