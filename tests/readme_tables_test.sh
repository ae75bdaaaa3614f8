#!/usr/bin/env bash
# scripts/readme_tables.py as CI relies on it: the docs' tables (README.md and docs/*.md) are
# what it writes; a drifted figure fails --check with a diff naming it and leaves the page as it
# was; rewriting mends it; the depth video's tables (docs/bench_sequences*.json) are checked the
# same way; a bench file with no command shown fails, and so does a command shown that writes
# into docs/ instead of out/.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 scripts/readme_tables.py --check
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A copy of the pages, in which one page is changed at a time; the bench JSON stays the repository's.
pages() {  # folder
  rm -rf "$1"; mkdir -p "$1/docs"
  cp README.md "$1/"
  for f in docs/*.md; do case $(basename "$f") in bench_*) ;; *) cp "$f" "$1/docs/" ;; esac; done
}
replace() {  # file old new: the first occurrence of old, as a literal string
  python3 -c 'import sys; t = open(sys.argv[1]).read(); assert sys.argv[2] in t, sys.argv[2]; open(sys.argv[1], "w").write(t.replace(sys.argv[2], sys.argv[3], 1))' "$@"
}
grep -q '^<!-- table: ' docs/results.md || { echo "docs/results.md has no table"; exit 1; }
# A figure of docs/results.md's first generated table changed by hand.
pages "$tmp/p"
sed -i '0,/^<!-- \/table -->$/s//| drifted | 9.99 |\n&/' "$tmp/p/docs/results.md"
cp "$tmp/p/docs/results.md" "$tmp/before.md"
if python3 scripts/readme_tables.py --check --pages "$tmp/p" > "$tmp/diff" 2> "$tmp/err"; then
  echo "--check passed a drifted page"; exit 1
fi
grep -q '^-| drifted | 9.99 |$' "$tmp/diff" || { echo "the diff does not show the drifted line:"; cat "$tmp/diff"; exit 1; }
grep -q '^--- docs/results.md' "$tmp/diff" || { echo "the diff does not name the page:"; cat "$tmp/diff"; exit 1; }
grep -q "docs/results.md: tables differ from docs/\*.json" "$tmp/err" || { echo "no message on stderr:"; cat "$tmp/err"; exit 1; }
cmp -s "$tmp/p/docs/results.md" "$tmp/before.md" || { echo "--check changed the page"; exit 1; }
python3 scripts/readme_tables.py --pages "$tmp/p"
cmp -s "$tmp/p/docs/results.md" docs/results.md || { echo "rewriting did not give docs/results.md back"; exit 1; }
# A figure of the depth video's first table (its first row's error) changed by hand.
pages "$tmp/p"
row=$(grep -m1 '^| s01_talk_A-id0_B-id1 |' docs/video.md) || { echo "the video table's row was not found"; exit 1; }
drifted=$(awk -F' [|] ' -v OFS=' | ' '{ $7 = "9.99"; print }' <<< "$row")
[ "$drifted" != "$row" ] || { echo "the video row's error was not changed"; exit 1; }
replace "$tmp/p/docs/video.md" "$row" "$drifted"
if python3 scripts/readme_tables.py --check --pages "$tmp/p" > "$tmp/diff" 2> /dev/null; then
  echo "--check passed a drifted video table"; exit 1
fi
grep -qxF "+$row" "$tmp/diff" || { echo "the diff does not restore the video figure:"; cat "$tmp/diff"; exit 1; }
python3 scripts/readme_tables.py --pages "$tmp/p"
cmp -s "$tmp/p/docs/video.md" docs/video.md || { echo "rewriting did not give the video table back"; exit 1; }
# A table whose bench file no command shown writes: the strategies' command taken out.
pages "$tmp/p"
replace "$tmp/p/docs/strategies.md" "-o out/bench_strategies" ""
if python3 scripts/readme_tables.py --check --pages "$tmp/p" 2> "$tmp/err"; then
  echo "--check passed a table whose file has no command"; exit 1
fi
grep -q "no command shown writes docs/bench_strategies.json" "$tmp/err" || { echo "the orphan is not named:"; cat "$tmp/err"; exit 1; }
# A command shown that writes into a tracked folder, docs/, not out/.
pages "$tmp/p"
replace "$tmp/p/docs/strategies.md" "-o out/bench_strategies" "-o docs/bench_strategies"
if python3 scripts/readme_tables.py --check --pages "$tmp/p" 2> "$tmp/err"; then
  echo "--check passed a command writing into docs/"; exit 1
fi
grep -q "a command shown writes into docs/ (-o docs/bench_strategies)" "$tmp/err" || { echo "not named:"; cat "$tmp/err"; exit 1; }
# --commands: as shown (into out/), and --into docs for scripts/docs.sh.
python3 scripts/readme_tables.py --commands > "$tmp/shown.sh"
python3 scripts/readme_tables.py --commands --into docs > "$tmp/docs.sh"
grep -q -- '-o out/bench_strategies' "$tmp/shown.sh" || { echo "--commands lost a bench"; exit 1; }
grep -q -- '-o docs/bench_strategies' "$tmp/docs.sh" || { echo "--into docs did not move it"; exit 1; }
! grep -q -- '-o out/bench_\|-o out/img/\|JSON=out/' "$tmp/docs.sh" || { echo "--into docs left an output in out/"; exit 1; }
echo "readme_tables: check, drift, rewrite, the video tables and the commands behave"
