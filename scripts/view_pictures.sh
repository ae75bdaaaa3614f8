#!/usr/bin/env bash
# The two pictures of `mimic view` in docs/viewer.md: its page for a still fit of shared case c01
# and for the shared video, screenshot in headless Chromium. Needs ../shared and a build in build/
# (or MIMIC=path/to/mimic).
#
#   bash scripts/view_pictures.sh            # the pages in out/view/, the pictures in out/img/
#   bash scripts/view_pictures.sh docs/img   # the pictures into docs/img (scripts/docs.sh does)
set -euo pipefail
cd "$(dirname "$0")/.."
MIMIC=${MIMIC:-./build/mimic}
C=../shared/data/faces/c01_jaw_open_A-id0_B-id1
S=../shared/data/sequences/s01_talk_A-id0_B-id1
IMG=${1:-out/img}
mkdir -p out/view "$IMG"
"$MIMIC" -q transfer -r $C/A_neutral.obj -t $C/B_expr_depth.png --camera $C/camera.json \
  --base-ref $C/A_landmarks.txt --base-target $C/B_landmarks.txt -o out/view/c01/R.obj
"$MIMIC" view out/view/c01/R.obj -r $C/A_neutral.obj --truth $C/B_expr_groundtruth.obj \
  --points $C/B_expr_cloud.ply --report out/view/c01/R.report.json --title "c01 jaw open: one fit of A onto B's depth" \
  -o out/view/c01.html
"$MIMIC" -q sequence -r $S/A_neutral.obj --base-ref $S/A_landmarks.txt --camera $S/camera.json \
  --frames "$S/depth/noisy/frame_%04d.png" --base-target "$S/landmarks/noisy/frame_%04d.txt" -o out/view/s01
"$MIMIC" view out/view/s01 --truth "$S/groundtruth/A_expr_%04d.ply" \
  --title "s01 talk: A performing B's video (noisy depth, noisy base points)" -o out/view/s01.html
shot() {  # page, virtual ms, png
  chromium --headless --no-sandbox --disable-gpu --window-size=1400,900 --host-resolver-rules='MAP * ~NOTFOUND' \
    --virtual-time-budget="$2" --screenshot="$3" "file://$PWD/$1" >/dev/null 2>&1
}
shot out/view/c01.html 1500 "$IMG/view_c01.png"
shot "out/view/s01.html#frame=20&pause" 1500 "$IMG/view_s01.png"
echo "wrote $IMG/view_c01.png and $IMG/view_s01.png"
