/// \file squeeze.cpp
/// Splitting charts whose fixed-boundary map squeezes part of them (see squeeze.hpp).

#include "diskify/squeeze.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "detail/chart_split.hpp"
#include "detail/edge_path.hpp"
#include "diskify/cut.hpp"
#include "diskify/dual_graph.hpp"
#include "diskify/error.hpp"
#include "diskify/refine.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {
namespace {

using detail::ChartDijkstra;
using detail::split_along_boundary;

double uv_area(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, OpenMesh::FaceHandle f) {
  const OpenMesh::HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const OpenMesh::HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const OpenMesh::HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  const Vec2 a = uv[h0], b = uv[h1], c = uv[h2];
  return 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

struct Squeezed {
  int region = 0;
  int worst_face = 0;  ///< the face with the smallest UV share / 3D share
};

/// Regions (ids 0..k-1) whose squeezed triangles hold more than options.fraction of their 3D
/// area, in increasing id order, each with its most squeezed face.
std::vector<Squeezed> squeezed_regions(Mesh& mesh, const SqueezeOptions& options, int& k,
                                       std::vector<double>* face_ratio = nullptr,
                                       std::vector<char>* face_squeezed = nullptr) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  k = 0;
  for (OpenMesh::FaceHandle f : mesh.faces()) k = std::max(k, region[f] + 1);
  const std::size_t n = mesh.n_faces(), nk = static_cast<std::size_t>(k);
  std::vector<double> a3(n), auv(n), total3(nk, 0.0), total_uv(nk, 0.0), squeezed(nk, 0.0),
      worst_ratio(nk, std::numeric_limits<double>::infinity());
  std::vector<int> worst(nk, -1);
  if (face_ratio) face_ratio->assign(n, std::numeric_limits<double>::infinity());
  if (face_squeezed) face_squeezed->assign(n, 0);
  for (OpenMesh::FaceHandle f : mesh.faces()) {
    a3[f.idx()] = mesh.calc_face_area(f);
    auv[f.idx()] = uv_area(mesh, uv, f);
    total3[region[f]] += a3[f.idx()];
    total_uv[region[f]] += auv[f.idx()];
  }
  for (OpenMesh::FaceHandle f : mesh.faces()) {
    const int r = region[f];
    if (!(total3[r] > 0.0) || !(total_uv[r] > 0.0) || !(a3[f.idx()] > 0.0)) continue;
    // The ratio of shares, (auv / total_uv) / (a3 / total3), without dividing by a tiny share.
    const double lhs = auv[f.idx()] * total3[r], rhs = a3[f.idx()] * total_uv[r];
    const bool tight = lhs < options.ratio * rhs;
    if (tight) squeezed[r] += a3[f.idx()];
    const double ratio = lhs / rhs;
    if (face_ratio) (*face_ratio)[f.idx()] = ratio;
    if (face_squeezed) (*face_squeezed)[f.idx()] = tight;
    if (ratio < worst_ratio[r]) {
      worst_ratio[r] = ratio;
      worst[r] = f.idx();
    }
  }
  std::vector<Squeezed> out;
  for (int r = 0; r < k; ++r)
    if (total3[r] > 0.0 && total_uv[r] > 0.0 && squeezed[r] > options.fraction * total3[r])
      out.push_back({r, worst[r]});
  return out;
}

void check_options(const SqueezeOptions& options) {
  if (!(options.ratio >= 0.0 && options.ratio < 1.0))
    throw Error(ErrorCode::invalid_option,
                "squeeze ratio must be in [0, 1), got " + std::to_string(options.ratio));
  if (!(options.fraction >= 0.0 && options.fraction < 1.0))
    throw Error(ErrorCode::invalid_option,
                "squeeze fraction must be in [0, 1), got " + std::to_string(options.fraction));
  if (options.max_rounds < 0)
    throw Error(ErrorCode::invalid_option,
                "squeeze max_rounds must be >= 0, got " + std::to_string(options.max_rounds));
  if (options.samples < 2)
    throw Error(ErrorCode::invalid_option,
                "squeeze samples must be >= 2, got " + std::to_string(options.samples));
}

}  // namespace

SqueezeResult split_squeezed_charts(Mesh& mesh, const ParameterizeOptions& param,
                                    const SqueezeOptions& options) {
  check_options(options);
  SqueezeResult result;
  int k = 0;
  std::vector<Squeezed> flagged = squeezed_regions(mesh, options, k);
  result.squeezed_charts = flagged.size();
  std::unique_ptr<DualGraph> dual;
  std::unique_ptr<FpsVoronoi> voronoi;
  std::unique_ptr<ChartDijkstra> dijkstra;
  auto region = face_region(mesh);
  std::vector<int> labels, cell_of, slot;
  std::vector<std::vector<int>> faces_of;
  while (!flagged.empty() && static_cast<int>(result.rounds) < options.max_rounds) {
    if (!dual) {
      dual = std::make_unique<DualGraph>(build_dual_graph(mesh, Metric::geodesic));
      voronoi = std::make_unique<FpsVoronoi>(*dual);
      dijkstra = std::make_unique<ChartDijkstra>(*dual);
    }
    // One pass groups the faces of the flagged charts (in increasing face order).
    labels.assign(mesh.n_faces(), 0);
    slot.assign(static_cast<std::size_t>(k), -1);
    for (std::size_t i = 0; i < flagged.size(); ++i) slot[flagged[i].region] = static_cast<int>(i);
    faces_of.assign(flagged.size(), {});
    for (OpenMesh::FaceHandle f : mesh.faces()) {
      labels[f.idx()] = region[f];
      if (slot[region[f]] >= 0) faces_of[slot[region[f]]].push_back(f.idx());
    }
    int next = k;
    for (std::size_t i = 0; i < flagged.size(); ++i) {
      const Squeezed& sq = flagged[i];
      const std::vector<int>& faces = faces_of[i];
      ++result.splits;
      if (split_along_boundary(mesh, region, sq.region, faces, sq.worst_face, next, *dijkstra,
                               labels)) {
        ++next;
        continue;
      }
      // Fallback: a farthest-point Voronoi partition of the chart's faces.
      const std::uint64_t seed =
          options.seed ^ (0x9E3779B97F4A7C15ull * result.splits) ^ result.rounds;
      const VoronoiResult vr = voronoi->partition(faces, options.samples, seed, cell_of);
      for (std::size_t j = 0; j < faces.size(); ++j)
        if (cell_of[j] > 0) labels[faces[j]] = next + cell_of[j] - 1;
      next += vr.cells - 1;
    }
    RefineOptions refine;
    refine.seed = options.seed;
    refine_to_disks(mesh, *dual, labels, refine);  // pieces that are not disks get split
    for (OpenMesh::FaceHandle f : mesh.faces()) region[f] = labels[f.idx()];
    result.parameterization = parameterize(mesh, param);
    ++result.rounds;
    flagged = squeezed_regions(mesh, options, k);
  }
  result.remaining = flagged.size();
  result.charts = static_cast<std::size_t>(k);
  return result;
}

SqueezeResult slit_squeezed_disks(Mesh& mesh, const ParameterizeOptions& param,
                                  const SqueezeOptions& options) {
  check_options(options);
  using OpenMesh::EdgeHandle;
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  using OpenMesh::VertexHandle;
  SqueezeResult result;
  int k = 0;
  std::vector<double> ratio;
  std::vector<char> tight;
  std::vector<Squeezed> flagged = squeezed_regions(mesh, options, k, &ratio, &tight);
  result.squeezed_charts = flagged.size();
  auto region = face_region(mesh);
  std::vector<char> flagged_region, seen, on_slit;
  std::vector<int> stack;
  detail::EdgePathSearch search;
  while (!flagged.empty() && static_cast<int>(result.rounds) < options.max_rounds) {
    flagged_region.assign(static_cast<std::size_t>(k), 0);
    for (const Squeezed& sq : flagged) flagged_region[sq.region] = 1;
    // The cut's own edges stay marked (edge_cut lists the whole cut; cut_mesh skips them, they
    // are boundary edges now); the slits are added.
    auto cut = edge_cut(mesh);
    std::size_t slits = 0;
    // One slit per edge-connected group of squeezed faces, at its most squeezed face. A slit ends
    // at the boundary or at a slit of this round, so that the slits of a disk form a tree that
    // meets its boundary once (two slits that each reached the boundary could cut a piece off:
    // fuzz_pipeline, where two slits through one vertex cut a triangle off its disk).
    on_slit.assign(mesh.n_vertices(), 0);
    seen.assign(mesh.n_faces(), 0);
    for (FaceHandle f0 : mesh.faces()) {
      if (!tight[f0.idx()] || seen[f0.idx()] || !flagged_region[region[f0]]) continue;
      int worst = f0.idx();
      stack.assign(1, f0.idx());
      seen[f0.idx()] = 1;
      while (!stack.empty()) {
        const FaceHandle f(stack.back());
        stack.pop_back();
        if (ratio[f.idx()] < ratio[worst]) worst = f.idx();
        for (HalfedgeHandle h : mesh.fh_range(f)) {
          const FaceHandle g = mesh.opposite_face_handle(h);
          if (g.is_valid() && tight[g.idx()] && !seen[g.idx()]) {
            seen[g.idx()] = 1;
            stack.push_back(g.idx());
          }
        }
      }
      // From an interior corner of that face, the shortest edge path to the boundary.
      VertexHandle start;
      for (VertexHandle v : mesh.fv_range(FaceHandle(worst)))
        if (!mesh.is_boundary(v) && !on_slit[v.idx()]) {
          start = v;
          break;
        }
      if (!start.is_valid()) continue;  // already on the boundary
      double length = 0.0;
      const std::vector<EdgeHandle> path = search.run(
          mesh, start, [&](VertexHandle v) { return mesh.is_boundary(v) || on_slit[v.idx()]; },
          length);
      if (path.empty()) continue;
      for (EdgeHandle e : path) {
        cut[e] = true;
        ++result.slit_edges;
        on_slit[mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx()] = 1;
        on_slit[mesh.to_vertex_handle(mesh.halfedge_handle(e, 0)).idx()] = 1;
      }
      ++slits;
    }
    if (slits == 0) break;
    result.splits += slits;
    cut_mesh(mesh);
    validate_disks(mesh);  // a slit from the boundary keeps every component one disk
    result.parameterization = parameterize(mesh, param);
    ++result.rounds;
    flagged = squeezed_regions(mesh, options, k, &ratio, &tight);
  }
  result.remaining = flagged.size();
  result.charts = static_cast<std::size_t>(k);
  return result;
}

}  // namespace diskify
