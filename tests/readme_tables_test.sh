#!/usr/bin/env bash
# scripts/readme_tables.py as CI relies on it: README.md's tables are what it writes; a drifted
# figure fails --check with a diff naming it and leaves the file as it was; rewriting mends it;
# the depth video's tables (docs/bench_sequences*.json) are checked the same way; and a bench
# file with no command shown in the README fails.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 scripts/readme_tables.py --check
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A figure of the first generated table changed by hand.
sed '0,/^<!-- \/table -->$/s//| drifted | 9.99 |\n&/' README.md > "$tmp/README.md"
cp "$tmp/README.md" "$tmp/before.md"
if python3 scripts/readme_tables.py --check --readme "$tmp/README.md" > "$tmp/diff" 2> "$tmp/err"; then
  echo "--check passed a drifted README"; exit 1
fi
grep -q '^-| drifted | 9.99 |$' "$tmp/diff" || { echo "the diff does not show the drifted line:"; cat "$tmp/diff"; exit 1; }
grep -q "tables differ from docs/\*.json" "$tmp/err" || { echo "no message on stderr"; exit 1; }
cmp -s "$tmp/README.md" "$tmp/before.md" || { echo "--check changed the file"; exit 1; }
python3 scripts/readme_tables.py --readme "$tmp/README.md"
cmp -s "$tmp/README.md" README.md || { echo "rewriting did not give README.md back"; exit 1; }
# A figure of the depth video's first table (its first row's error) changed by hand.
row=$(grep -m1 '^| s01_talk_A-id0_B-id1 |' README.md) || { echo "the video table's row was not found"; exit 1; }
drifted=$(awk -F' [|] ' -v OFS=' | ' '{ $7 = "9.99"; print }' <<< "$row")
[ "$drifted" != "$row" ] || { echo "the video row's error was not changed"; exit 1; }
python3 -c 'import sys; t = open(sys.argv[1]).read(); open(sys.argv[2], "w").write(t.replace(sys.argv[3], sys.argv[4], 1))' \
  README.md "$tmp/video.md" "$row" "$drifted"
! cmp -s "$tmp/video.md" README.md || { echo "the video table's row was not changed"; exit 1; }
if python3 scripts/readme_tables.py --check --readme "$tmp/video.md" > "$tmp/diff" 2> /dev/null; then
  echo "--check passed a drifted video table"; exit 1
fi
grep -qxF "+$row" "$tmp/diff" || { echo "the diff does not restore the video figure:"; cat "$tmp/diff"; exit 1; }
python3 scripts/readme_tables.py --readme "$tmp/video.md"
cmp -s "$tmp/video.md" README.md || { echo "rewriting did not give the video table back"; exit 1; }
# A table whose bench file no command shown writes: the strategies' command taken out.
python3 -c 'import sys; t = open(sys.argv[1]).read(); open(sys.argv[2], "w").write(t.replace("-o docs/bench_strategies", "", 1))' \
  README.md "$tmp/orphan.md"
if python3 scripts/readme_tables.py --check --readme "$tmp/orphan.md" 2> "$tmp/err"; then
  echo "--check passed a table whose file has no command"; exit 1
fi
grep -q "no command shown writes docs/bench_strategies.json" "$tmp/err" || { echo "the orphan is not named:"; cat "$tmp/err"; exit 1; }
echo "readme_tables: check, drift, rewrite and the video tables behave"
