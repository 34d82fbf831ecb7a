#!/usr/bin/env bash
# Reproduces the scaling plots and the large-mesh tables of BENCHMARKS.md (issue 5): per-stage
# seconds against face count on subdivided shared meshes, the whole folder at level 0, and the
# paper's Table 1/2 layout at subdivision level 2. Writes CSV, SVG and Markdown into OUT.
# Usage: scripts/benchmark-plots.sh [MESH_FOLDER] [OUT]
#   (defaults: ../shared/meshes, docs/benchmarks). Needs a Release build in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
m="${1:-../shared/meshes}"
out="${2:-docs/benchmarks}"
bench=build/tools/diskify-bench
plot=build/tools/diskify-plot
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Scaling: 1-to-4 midpoint subdivision (x4 faces per level), up to 1-2M faces per mesh, the
# whole pipeline including writing the OBJ (--write-dir), medians of 3 runs.
for p in segment cut; do
  $bench "$m/fertility.off" "$m/rocker-arm.obj" --subdivide 0,1,2,3 --runs 3 --pipeline "$p" \
    --write-dir "$tmp" --csv "$tmp/a.csv"
  $bench "$m/kitten.obj" "$m/stanford-bunny.obj" --subdivide 0,1,2 --runs 3 --pipeline "$p" \
    --write-dir "$tmp" --csv "$tmp/b.csv"
  $bench "$m/turbineblade.ply" --subdivide 0,1 --runs 3 --pipeline "$p" --write-dir "$tmp" \
    --csv "$tmp/c.csv"
  { cat "$tmp/a.csv"; tail -n +2 "$tmp/b.csv"; tail -n +2 "$tmp/c.csv"; } >"$out/scaling_$p.csv"
  rm -f "$tmp"/*.obj
  $plot "$out/scaling_$p.csv" -o "$out/scaling_$p.svg" \
    --title "Diskify, $p pipeline: seconds per stage on subdivided meshes (median of 3)"
done

# Every shared mesh at level 0 (a scatter plot: one point per mesh and stage).
for p in segment cut; do
  $bench "$m" --runs 3 --pipeline "$p" --write-dir "$tmp" --csv "$out/folder_$p.csv"
  rm -f "$tmp"/*.obj
  $plot "$out/folder_$p.csv" -o "$out/folder_$p.svg" \
    --title "Diskify, $p pipeline: seconds per stage, shared meshes (median of 3)"
done

# Tables 1 and 2 on large meshes: subdivision level 2 (x16 faces) of nine non-disk meshes.
$bench "$m/eight.off" "$m/knot1.off" "$m/casting.off" "$m/fertility.off" "$m/rocker-arm.obj" \
  "$m/spot.obj" "$m/punctured-torus.obj" "$m/stanford-bunny.obj" "$m/kitten.obj" \
  --subdivide 2 --runs 1 --presets disks-geodesic,cut-geodesic --methods tutte,arap \
  --table "$out/tables_subdivide2.md" --csv "$out/tables_subdivide2.csv"
echo "results in $out/"
