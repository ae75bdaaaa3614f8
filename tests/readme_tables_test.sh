#!/usr/bin/env bash
# scripts/readme_tables.py as CI relies on it: README.md's tables are what it writes; a drifted
# figure fails --check with a diff naming it and leaves the file as it was; rewriting mends it;
# and a table marker inside the section it must leave alone (the depth video's) is refused.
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
# The depth video's section is not the script's.
sed 's|^### Measured on the shared video$|&\n<!-- table: means docs/bench_seed.json -->\n<!-- /table -->|' README.md > "$tmp/video.md"
if python3 scripts/readme_tables.py --check --readme "$tmp/video.md" > /dev/null 2> "$tmp/err"; then
  echo "a marker in the video section was accepted"; exit 1
fi
grep -q "A performance: a depth video" "$tmp/err" || { echo "the refusal does not name the section:"; cat "$tmp/err"; exit 1; }
echo "readme_tables: check, drift, rewrite and the video section behave"
