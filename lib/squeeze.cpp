/// \file squeeze.cpp
/// Splitting charts whose fixed-boundary map squeezes part of them (see squeeze.hpp).

#include "diskify/squeeze.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "diskify/dual_graph.hpp"
#include "diskify/error.hpp"
#include "diskify/refine.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {
namespace {

double uv_area(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, OpenMesh::FaceHandle f) {
  const OpenMesh::HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const OpenMesh::HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const OpenMesh::HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  const Vec2 a = uv[h0], b = uv[h1], c = uv[h2];
  return 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/// Regions (ids 0..k-1) whose squeezed triangles hold more than options.fraction of their 3D
/// area, in increasing id order.
std::vector<int> squeezed_regions(Mesh& mesh, const SqueezeOptions& options, int& k) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  k = 0;
  for (OpenMesh::FaceHandle f : mesh.faces()) k = std::max(k, region[f] + 1);
  const std::size_t n = mesh.n_faces();
  std::vector<double> a3(n), auv(n), total3(static_cast<std::size_t>(k), 0.0),
      total_uv(static_cast<std::size_t>(k), 0.0), squeezed(static_cast<std::size_t>(k), 0.0);
  for (OpenMesh::FaceHandle f : mesh.faces()) {
    a3[f.idx()] = mesh.calc_face_area(f);
    auv[f.idx()] = uv_area(mesh, uv, f);
    total3[region[f]] += a3[f.idx()];
    total_uv[region[f]] += auv[f.idx()];
  }
  for (OpenMesh::FaceHandle f : mesh.faces()) {
    const int r = region[f];
    if (!(total3[r] > 0.0) || !(total_uv[r] > 0.0) || !(a3[f.idx()] > 0.0)) continue;
    // share_uv < ratio * share_3d, without dividing by a tiny share.
    if (auv[f.idx()] * total3[r] < options.ratio * a3[f.idx()] * total_uv[r])
      squeezed[r] += a3[f.idx()];
  }
  std::vector<int> out;
  for (int r = 0; r < k; ++r)
    if (total3[r] > 0.0 && total_uv[r] > 0.0 && squeezed[r] > options.fraction * total3[r])
      out.push_back(r);
  return out;
}

}  // namespace

SqueezeResult split_squeezed_charts(Mesh& mesh, const ParameterizeOptions& param,
                                    const SqueezeOptions& options) {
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

  SqueezeResult result;
  int k = 0;
  std::vector<int> flagged = squeezed_regions(mesh, options, k);
  result.squeezed_charts = flagged.size();
  std::unique_ptr<DualGraph> dual;
  std::unique_ptr<FpsVoronoi> voronoi;
  auto region = face_region(mesh);
  std::vector<int> labels, cell_of;
  std::vector<std::vector<int>> faces_of;
  while (!flagged.empty() && static_cast<int>(result.rounds) < options.max_rounds) {
    if (!dual) {
      dual = std::make_unique<DualGraph>(build_dual_graph(mesh, Metric::geodesic));
      voronoi = std::make_unique<FpsVoronoi>(*dual);
    }
    labels.assign(mesh.n_faces(), 0);
    std::vector<int> slot(static_cast<std::size_t>(k), -1);
    for (std::size_t i = 0; i < flagged.size(); ++i) slot[flagged[i]] = static_cast<int>(i);
    faces_of.assign(flagged.size(), {});
    for (OpenMesh::FaceHandle f : mesh.faces()) {
      labels[f.idx()] = region[f];
      if (slot[region[f]] >= 0) faces_of[slot[region[f]]].push_back(f.idx());
    }
    int next = k;
    for (std::size_t i = 0; i < flagged.size(); ++i) {
      const std::uint64_t seed =
          options.seed ^ (0x9E3779B97F4A7C15ull * (result.splits + 1)) ^ result.rounds;
      const VoronoiResult vr = voronoi->partition(faces_of[i], options.samples, seed, cell_of);
      const int base = next;
      next += vr.cells - 1;
      for (std::size_t j = 0; j < faces_of[i].size(); ++j)
        if (cell_of[j] > 0) labels[faces_of[i][j]] = base + cell_of[j] - 1;
      ++result.splits;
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

}  // namespace diskify
