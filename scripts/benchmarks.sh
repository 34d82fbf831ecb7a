#!/usr/bin/env bash
# Reproduces the measurements in BENCHMARKS.md (CSV files into OUT, default bench-results/).
# Usage: scripts/benchmarks.sh [MESH_FOLDER] [OUT]   (default MESH_FOLDER: ../shared/meshes)
# Needs a Release build in build/ (scripts/test.sh or the README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
meshes="${1:-../shared/meshes}"
out="${2:-bench-results}"
bench=build/tools/diskify-bench
mkdir -p "$out"

# Speed, issue "segmentation": read + repair + segmentation without UVs.
$bench "$meshes/turbineblade.ply" --runs 5 --no-uv --csv "$out/turbineblade_segment.csv"
# Merging with 1000 initial samples.
$bench "$meshes/stanford-bunny.obj" --runs 5 --no-uv --samples 1000 --csv "$out/bunny_1000.csv"
# Scaling: 1-to-4 midpoint subdivision, 6k to 2.3M faces.
$bench "$meshes/spot.obj" "$meshes/fertility.off" --runs 3 --no-uv --subdivide 0,1,2,3,4 \
  --csv "$out/scaling.csv"
# Quality of the default segmentation on every mesh (with Tutte + grid atlas).
$bench "$meshes" --runs 3 --csv "$out/segment_default.csv"
# Parameter study (one run each: counts do not depend on timing).
for t in 0.7624 0.5 0.3 0; do
  $bench "$meshes" --runs 1 --small-chart 0 --threshold "$t" --csv "$out/segment_threshold_$t.csv"
done
for f in 0 0.01 0.02 0.05 0.1; do
  $bench "$meshes" --runs 1 --small-chart "$f" --csv "$out/segment_small_$f.csv"
done
for s in 5 10 20; do
  $bench "$meshes" --runs 1 --samples "$s" --csv "$out/segment_samples_$s.csv"
done
$bench "$meshes" --runs 1 --metric isophotic --csv "$out/segment_isophotic.csv"
# Cut pipeline: geodesic + length, isophotic + sharpness; kitten and turbineblade with writing.
$bench "$meshes" --runs 3 --pipeline cut --csv "$out/cut_geodesic.csv"
$bench "$meshes" --runs 1 --pipeline cut --metric isophotic --weight sharpness \
  --csv "$out/cut_isophotic.csv"
tmp="$(mktemp -d)"
$bench "$meshes/kitten.obj" "$meshes/turbineblade.ply" --runs 5 --pipeline cut --write-dir "$tmp" \
  --csv "$out/cut_timing.csv"
rm -rf "$tmp"
# Parameterization methods (issue 4): quality per method with the default packer.
for m in tutte mvc harmonic lscm arap; do
  $bench "$meshes" --runs 1 --param "$m" --csv "$out/param_$m.csv"
done
# The rounded boundary (default) against the ellipse and the circle (arap: its start).
for m in tutte mvc; do
  $bench "$meshes" --runs 1 --param "$m" --boundary ellipse --csv "$out/param_${m}_ellipse.csv"
done
for m in tutte mvc arap; do
  $bench "$meshes" --runs 1 --param "$m" --boundary circle --csv "$out/param_${m}_circle.csv"
done
$bench "$meshes" --runs 1 --pack grid --csv "$out/pack_grid.csv"
$bench "$meshes" --runs 1 --pack skyline --csv "$out/pack_skyline.csv"
# Tables 1 and 2: every preset with every method.
$bench "$meshes" --runs 1 --presets voronoi,voronoi-iter,disks-geodesic,disks-angle,cut-geodesic,cut-angle \
  --methods tutte,mvc,harmonic,lscm,arap --table "$out/tables.md" --csv "$out/tables.csv"
# Scale (issue 11): slim's isotropic proxy against SLIM's full one, one thread; threads 1 and 2
# on the two large meshes (medians of 3); the midpoint-subdivided kitten up to 1.7M triangles
# (slow: minutes at level 2), with peak memory per triangle in every CSV.
for pl in segment cut; do
  for proxy in isotropic full; do
    $bench "$meshes" --runs 1 --threads 1 --pipeline "$pl" --slim-proxy "$proxy" \
      --csv "$out/scale_${pl}_${proxy}.csv"
  done
  for t in 1 2; do
    $bench "$meshes/turbineblade.ply" "$meshes/kitten.obj" --runs 3 --threads "$t" --pipeline "$pl" \
      --csv "$out/scale_${pl}_threads_$t.csv"
  done
done
$bench "$meshes/kitten.obj" --runs 1 --threads 2 --subdivide 0 1 2 --csv "$out/scale_kitten_subdivided.csv"
# Multigrid against the factorization: slim's solver on every shared mesh (one thread), on the
# two large meshes (medians of 3, two threads) and on the subdivided kitten; then one system per
# size, both ways (scripts/solver-comparison.cpp).
for pl in segment cut; do
  for solver in auto direct; do
    $bench "$meshes" --runs 1 --threads 1 --pipeline "$pl" --slim-solver "$solver" \
      --csv "$out/solver_${pl}_${solver}.csv"
    $bench "$meshes/turbineblade.ply" "$meshes/kitten.obj" --runs 3 --threads 2 --pipeline "$pl" \
      --slim-solver "$solver" --csv "$out/solver_large_${pl}_${solver}.csv"
  done
done
for solver in auto direct; do
  $bench "$meshes/kitten.obj" --runs 1 --threads 2 --subdivide 0 1 2 --slim-solver "$solver" \
    --csv "$out/solver_kitten_subdivided_${solver}.csv"
done
g++ -O2 -DNDEBUG -std=c++17 -Ilib -I/usr/include/eigen3 scripts/solver-comparison.cpp \
  lib/parameterize/amg.cpp -o "$out/solver-comparison"
"$out/solver-comparison" > "$out/solver-comparison.md"
echo "results in $out/"
