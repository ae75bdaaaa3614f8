#!/usr/bin/env bash
# Time and peak memory of one fit against the mesh size. The shared cases are subdivided by
# OpenMesh's Loop subdivider (scripts/subdivide.cpp), 0, 1 and 2 steps: 9.4k, 37k and 149k
# vertices. A_neutral and both ground truths are subdivided the same way, so the truths stay
# exact, and the base points keep their vertex ids. T, the depth image, is the same at every
# size. Prints one row per case and vertex count: wall time and peak memory of the whole
# process (/usr/bin/time), the report's phases, and the fit and transfer errors.
#
#   bash scripts/bench_scaling.sh [CASE_DIR ...]      # default: every case in ../shared/data/faces
#   env: BUILD (build folder, default build), OUT (default out/scaling), STEPS (default "0 1 2"),
#        REPEAT (runs of each fit, default 1; the row has the median wall and every run's),
#        MIMIC_ARGS (extra transfer options, e.g. a --pipeline), JSON (also write the rows to this
#        file, e.g. out/bench_scaling.json; docs/bench_scaling.json, which scripts/docs.sh writes, makes
#        the table of docs/speed.md through scripts/readme_tables.py)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
OUT=${OUT:-out/scaling}
STEPS=${STEPS:-0 1 2}
MIMIC=$BUILD/mimic
mkdir -p "$OUT"
g++ -O2 -std=c++17 scripts/subdivide.cpp -lOpenMeshCore -o "$OUT/subdivide"
cases=("$@")
rows=()
[ ${#cases[@]} -gt 0 ] || cases=(../shared/data/faces/c*/)

echo "| case | vertices | wall (s) | peak (MB) | load | align | search | filter | deform | guard | measure | fit shape face (mm) | fit all (mm) | transfer moving (mm) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  c=${c%/}
  name=$(basename "$c" | cut -d_ -f1-3)
  for s in $STEPS; do
    d=$OUT/$name/s$s
    mkdir -p "$d"
    if [ "$s" = 0 ]; then
      for f in A_neutral A_expr_groundtruth B_expr_groundtruth; do cp "$c/$f.obj" "$d/$f.obj"; done
    else
      "$OUT/subdivide" "$s" "$c/A_neutral.obj" "$d/A_neutral.obj" "$c/A_expr_groundtruth.obj" "$d/A_expr_groundtruth.obj" \
        "$c/B_expr_groundtruth.obj" "$d/B_expr_groundtruth.obj" > /dev/null 2> >(grep -v '^\[OBJWriter\] : write file' >&2)
    fi
    # REPEAT runs, one time.txt line each: the row takes the median wall (the first touch of
    # memory on this virtual machine moves a 148k fit by a second from run to run).
    rm -f "$d/time.txt"
    for _ in $(seq "${REPEAT:-1}"); do
      # shellcheck disable=SC2086
      /usr/bin/time -a -f "%e %M" -o "$d/time.txt" "$MIMIC" -q transfer -r "$d/A_neutral.obj" -t "$c/B_expr_depth.png" \
        --camera "$c/camera.json" --base-ref "$c/A_landmarks.txt" --base-target "$c/B_landmarks.txt" \
        ${MIMIC_ARGS:-} -o "$d/R.obj"
    done
    # The shape measure's face: the ICT narrow face, ids 0..6705, which a subdivision keeps.
    "$MIMIC" eval --result "$d/R.obj" --truth "$d/B_expr_groundtruth.obj" --reference "$d/A_neutral.obj" --json "$d/fit.json" \
      --face-vertices 6706 >/dev/null
    "$MIMIC" eval --result "$d/R.obj" --truth "$d/A_expr_groundtruth.obj" --reference "$d/A_neutral.obj" --json "$d/transfer.json" >/dev/null
    python3 - "$d" "$name" <<'PY'
import json, sys
d, name = sys.argv[1], sys.argv[2]
runs = sorted((float(w), int(k)) for w, k in (line.split() for line in open(d + "/time.txt") if line.strip()))
wall, kb = runs[len(runs) // 2]  # the median wall (the upper one of an even count) and its peak
walls = [w for w, _ in runs]
r = json.load(open(d + "/R.report.json"))
ms = r["totals"]["ms"]
fit, tr = json.load(open(d + "/fit.json")), json.load(open(d + "/transfer.json"))
json.dump({"case": name, "vertices": r["inputs"]["vertices"], "wall_s": wall, "walls_s": walls, "peak_mb": kb / 1024,
           "ms": ms, "fit_all_mm": fit["mean_mm"], "fit_shape_face_mm": fit["shape"]["face_mean_mm"],
           "transfer_moving_mm": tr["moving_mean_mm"]},
          open(d + "/row.json", "w"))
cols = [name, str(r["inputs"]["vertices"]), "%.2f" % wall, "%.0f" % (kb / 1024)]
cols += ["%.0f" % ms[k] for k in ("load", "align", "search", "filter", "deform", "guard", "measure")]
cols += ["%.2f" % fit["shape"]["face_mean_mm"], "%.2f" % fit["mean_mm"], "%.2f" % tr["moving_mean_mm"]]
print("| " + " | ".join(cols) + " |")
PY
    rows+=("$d/row.json")
  done
done
if [ -n "${JSON:-}" ]; then
  python3 -c 'import json, sys; json.dump({"rows": [json.load(open(f)) for f in sys.argv[2:]]}, open(sys.argv[1], "w"), indent=1)' \
    "$JSON" "${rows[@]}"
fi
