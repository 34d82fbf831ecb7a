#!/bin/bash
# Seam straightening on every mesh of a folder (issue 10 item 4): runs diskify-segment and
# diskify-cut with and without --no-smooth-seams, scores the segment outputs with diskify-eval,
# and prints one tab-separated row per mesh. Usage:
#   scripts/smooth-seams-table.sh ../shared/meshes build/tools OUT_DIR > table.tsv
set -euo pipefail
meshes=${1:?mesh folder with MANIFEST.tsv}
tools=${2:-build/tools}
out=${3:-smooth-seams-out}
mkdir -p "$out"
printf "mesh\tsegments\tstraightened\tfaces_moved\tseam_before\tseam_after\tcharts_off\tcharts_on"
printf "\teval_cut_off\teval_cut_on\tcut_off\tcut_on\tsmooth_seconds\n"
tail -n +2 "$meshes/MANIFEST.tsv" | cut -f2 | while read -r f; do
  n=$(basename "$f")
  "$tools/diskify-segment" "$meshes/$f" -o "$out/$n.off.obj" --no-smooth-seams -q
  "$tools/diskify-segment" "$meshes/$f" -o "$out/$n.on.obj" -q
  "$tools/diskify-eval" "$meshes/$f" "$out/$n.off.obj" --json "$out/$n.off.eval.json" > /dev/null
  "$tools/diskify-eval" "$meshes/$f" "$out/$n.on.obj" --json "$out/$n.on.eval.json" > /dev/null
  "$tools/diskify-cut" "$meshes/$f" -o "$out/$n.cutoff.obj" --no-smooth-seams -q
  "$tools/diskify-cut" "$meshes/$f" -o "$out/$n.cuton.obj" -q
  python3 - "$out" "$n" <<'PY'
import json, sys
out, n = sys.argv[1:]
load = lambda suffix: json.load(open(f"{out}/{n}.{suffix}"))
on, off = load("on.json"), load("off.json")
s = on["smooth"]
row = [n, s["segments"], s["straightened"], s["faces_moved"], s["length_before"], s["length_after"],
       off["parameterization"]["charts"], on["parameterization"]["charts"],
       load("off.eval.json")["metrics"]["cut_length"], load("on.eval.json")["metrics"]["cut_length"],
       load("cutoff.json")["cut"]["cut_length_normalized"],
       load("cuton.json")["cut"]["cut_length_normalized"], on["seconds"]["smooth"]]
print("\t".join(str(x) for x in row))
PY
done
