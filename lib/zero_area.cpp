/// \file zero_area.cpp
/// Splitting off the UV triangles a map left with zero area (see zero_area.hpp).

#include "diskify/zero_area.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "detail/regions.hpp"
#include "diskify/dual_graph.hpp"
#include "diskify/overlap.hpp"
#include "diskify/refine.hpp"
#include "diskify/split_charts.hpp"

namespace diskify {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;

double uv_area(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, FaceHandle f) {
  const HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  const Vec2 a = uv[h0], b = uv[h1], c = uv[h2];
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

}  // namespace

std::vector<int> zero_area_faces(Mesh& mesh) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  std::vector<int> out;
  if (mesh.n_faces() == 0) return out;
  const detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
  std::vector<double> a3, auv;
  for (int r = 0; r < groups.regions(); ++r) {
    const int* faces = groups.faces.data() + groups.start[r];
    const int nf = groups.start[r + 1] - groups.start[r];
    a3.resize(static_cast<std::size_t>(nf));
    auv.resize(static_cast<std::size_t>(nf));
    double total3 = 0.0, total_uv = 0.0;
    for (int i = 0; i < nf; ++i) {
      a3[i] = mesh.calc_face_area(FaceHandle(faces[i]));
      auv[i] = std::abs(uv_area(mesh, uv, FaceHandle(faces[i])));
      total3 += a3[i];
      total_uv += auv[i];
    }
    for (int i = 0; i < nf; ++i)
      if (a3[i] > kZeroAreaRel * total3 && !(auv[i] > kZeroAreaRel * total_uv))
        out.push_back(faces[i]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

ZeroAreaResult split_zero_area(Mesh& mesh, const ParameterizeOptions& param, std::uint64_t seed,
                               int max_rounds) {
  ZeroAreaResult result;
  std::vector<int> bad = zero_area_faces(mesh);
  result.found = bad.size();
  if (bad.empty()) return result;
  auto region = face_region(mesh);
  {
    std::vector<int> ids;
    for (int f : bad) ids.push_back(region[FaceHandle(f)]);
    std::sort(ids.begin(), ids.end());
    result.charts = static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
  }
  const DualGraph dual = build_dual_graph(mesh, Metric::geodesic);
  const int n = static_cast<int>(mesh.n_faces());
  std::vector<int> labels(static_cast<std::size_t>(n)), stack;
  std::vector<char> is_bad(static_cast<std::size_t>(n)), touched(static_cast<std::size_t>(n));
  std::vector<int> size_of;
  for (int round = 0; !bad.empty(); ++round) {
    // From round max_rounds on, zero-area triangles become charts of their own: each such round
    // isolates at least one triangle of a larger chart, so the loop ends.
    const bool last = round >= max_rounds;
    std::fill(is_bad.begin(), is_bad.end(), 0);
    std::fill(touched.begin(), touched.end(), 0);
    for (int f : bad) is_bad[f] = 1;
    int next = 0;
    for (FaceHandle f : mesh.faces()) {
      labels[f.idx()] = region[f];
      next = std::max(next, region[f] + 1);
    }
    // The charts that hold zero-area triangles get new pieces; every other chart keeps its faces.
    std::vector<char> bad_chart(static_cast<std::size_t>(next), 0);
    for (int f : bad) bad_chart[region[FaceHandle(f)]] = 1;
    for (FaceHandle f : mesh.faces())
      if (bad_chart[region[f]]) touched[f.idx()] = 1;
    if (last) {
      size_of.assign(static_cast<std::size_t>(next), 0);
      for (FaceHandle f : mesh.faces()) ++size_of[region[f]];
      std::size_t isolated = 0;
      for (int f : bad)
        if (size_of[region[FaceHandle(f)]] > 1) {
          labels[f] = next++;  // a triangle of its own
          ++isolated;
        }
      if (isolated == 0) break;  // only single triangles left: their map failed (no fix here)
      result.isolated += isolated;
    } else {
      // Each edge-connected group of zero-area triangles within a chart becomes one piece.
      std::vector<char> seen(static_cast<std::size_t>(n), 0);
      for (int f0 : bad) {
        if (seen[f0]) continue;
        const int id = next++;
        stack.assign(1, f0);
        seen[f0] = 1;
        while (!stack.empty()) {
          const FaceHandle f(stack.back());
          stack.pop_back();
          labels[f.idx()] = id;
          for (HalfedgeHandle h : mesh.fh_range(f)) {
            const FaceHandle g = mesh.opposite_face_handle(h);
            if (g.is_valid() && is_bad[g.idx()] && !seen[g.idx()] && region[g] == region[f]) {
              seen[g.idx()] = 1;
              stack.push_back(g.idx());
            }
          }
        }
      }
    }
    RefineOptions refine;
    refine.seed = seed ^ (0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(round + 1));
    refine.samples = 2;
    refine_to_disks(mesh, dual, labels, refine);
    std::vector<int> changed;
    for (FaceHandle f : mesh.faces()) {
      region[f] = labels[f.idx()];
      if (touched[f.idx()]) changed.push_back(labels[f.idx()]);
    }
    std::sort(changed.begin(), changed.end());
    changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
    accumulate(result.parameterization, parameterize_regions(mesh, param, changed));
    std::vector<int> overlapping;
    for (const ChartOverlap& o : find_chart_overlaps(mesh, &changed))
      overlapping.push_back(o.region);
    if (!overlapping.empty())
      unwrap_without_overlap(mesh, param, overlapping, result.parameterization);
    ++result.rounds;
    bad = zero_area_faces(mesh);
  }
  result.remaining = bad.size();
  return result;
}

}  // namespace diskify
