/// \file cone_cuts.cpp
/// Greedy cut branches to the points a disk's map distorts most (see cone_cuts.hpp; Seamster,
/// Sheffer & Hart 2002, and the greedy branch step of OptCuts, Li et al. 2018).

#include "diskify/cone_cuts.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "detail/chart_energy.hpp"
#include "detail/edge_path.hpp"
#include "detail/regions.hpp"
#include "diskify/cut.hpp"
#include "diskify/error.hpp"
#include "diskify/overlap.hpp"

namespace diskify {
namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

void check_options(const ConeCutOptions& o) {
  auto bad = [](const std::string& what) { throw Error(ErrorCode::invalid_option, what); };
  if (!(o.seam_weight >= 0.0))
    bad("seam weight must be >= 0 (got " + std::to_string(o.seam_weight) + ")");
  if (o.max_branches < 0)
    bad("max branches must be >= 0 (got " + std::to_string(o.max_branches) + ")");
  if (!(o.min_vertex_distortion >= 0.0) || !std::isfinite(o.min_vertex_distortion))
    bad("min vertex distortion must be finite and >= 0 (got " +
        std::to_string(o.min_vertex_distortion) + ")");
}

/// A disk's energy (its distortion times its 3D area; +inf when collapsed).
double disk_energy(Mesh& mesh, const std::vector<int>& faces, std::vector<detail::FaceTerms>& terms,
                   detail::ChartEnergy* out = nullptr) {
  auto uv = halfedge_uv(mesh);
  const detail::ChartEnergy e =
      detail::chart_energy(mesh, uv, faces.data(), static_cast<int>(faces.size()), terms);
  if (out) *out = e;
  return e.area3 * e.distortion();
}

/// The interior vertex of the disk whose faces distort most at the chart's best scale
/// (area-weighted mean of their energy excess), and that mean; invalid if none.
std::pair<VertexHandle, double> worst_vertex(Mesh& mesh, const std::vector<int>& faces,
                                             const std::vector<detail::FaceTerms>& terms,
                                             const detail::ChartEnergy& e,
                                             std::vector<double>& weighted,
                                             std::vector<double>& area) {
  weighted.assign(mesh.n_vertices(), 0.0);
  area.assign(mesh.n_vertices(), 0.0);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const detail::FaceTerms& t = terms[i];
    if (!(t.area3 > e.tiny)) continue;
    const double excess = std::min(e.excess(t), 1e30);  // a collapsed face weighs, finitely
    for (VertexHandle v : mesh.fv_range(FaceHandle(faces[i]))) {
      weighted[v.idx()] += t.area3 * excess;
      area[v.idx()] += t.area3;
    }
  }
  VertexHandle best;
  double best_score = -1.0;
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (VertexHandle v : mesh.fv_range(FaceHandle(faces[i]))) {
      if (mesh.is_boundary(v) || !(area[v.idx()] > 0.0)) continue;
      const double score = weighted[v.idx()] / area[v.idx()];
      if (score > best_score || (score == best_score && v.idx() < best.idx())) {
        best_score = score;
        best = v;
      }
    }
  return {best, best_score};
}

}  // namespace

ConeCutResult cut_to_cones(Mesh& mesh, const ParameterizeOptions& param,
                           const ConeCutOptions& options) {
  check_options(options);
  ConeCutResult result;
  auto region = face_region(mesh);
  const detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
  double mesh_area = 0.0;
  for (FaceHandle f : mesh.faces()) mesh_area += mesh.calc_face_area(f);
  if (!(mesh_area > 0.0) || !std::isfinite(mesh_area)) return result;
  const double unit = std::sqrt(mesh_area);

  ParameterizeOptions redo = param;
  redo.warm_start = true;
  redo.slim_guard = true;  // the slit opens without the map overlapping itself
  std::vector<detail::FaceTerms> terms;
  std::vector<double> weighted, area;
  std::vector<int> faces;
  detail::EdgePathSearch search;
  for (int r = 0; r < groups.regions(); ++r) {
    faces.assign(groups.faces.begin() + groups.start[r],
                 groups.faces.begin() + groups.start[r + 1]);
    detail::ChartEnergy e;
    double energy = disk_energy(mesh, faces, terms, &e);
    const std::vector<int> only{r};
    bool overlaps = false;  // whether the disk's current map overlaps (set before the first trial)
    result.energy_before += energy;
    for (int b = 0; b < options.max_branches && std::isfinite(options.seam_weight); ++b) {
      const auto [v, score] = worst_vertex(mesh, faces, terms, e, weighted, area);
      if (!v.is_valid() || !(score > options.min_vertex_distortion)) break;
      double length = 0.0;
      // The shortest edge path to the boundary: every vertex on it but the last is interior, so
      // slitting along it keeps the disk a disk.
      const std::vector<EdgeHandle> path = search.run(
          mesh, v, [&](VertexHandle w) { return mesh.is_boundary(w); }, length);
      if (path.empty()) break;
      if (b == 0) overlaps = !find_chart_overlaps(mesh, &only).empty();
      // The trial on a copy: a slit cannot be undone in place.
      Mesh trial = mesh;
      auto cut = edge_cut(trial);
      for (EdgeHandle edge : path) cut[edge] = true;
      cut_mesh(trial);
      validate_disks(trial);  // a slit from the boundary keeps every component one disk
      accumulate(result.parameterization, parameterize_regions(trial, redo, only));
      ++result.tried;
      detail::ChartEnergy e_trial;
      const double energy_trial = disk_energy(trial, faces, terms, &e_trial);
      const double gain = (energy - energy_trial) / mesh_area;
      // A branch must pay for its length, and must not make an overlap-free map overlap (the
      // disk could then only be unwrapped again without overlap, at a higher distortion).
      const bool trial_overlaps = !find_chart_overlaps(trial, &only).empty();
      if (!(gain > options.seam_weight * length / unit) || (trial_overlaps && !overlaps)) {
        if (trial_overlaps && !overlaps) ++result.rejected_overlaps;
        break;  // mesh is as it was
      }
      overlaps = trial_overlaps;
      mesh = trial;
      energy = energy_trial;
      e = e_trial;
      ++result.branches;
      result.branch_edges += path.size();
      result.branch_length += length / unit;
    }
    result.energy_after += energy;
  }
  result.energy_before /= mesh_area;
  result.energy_after /= mesh_area;
  return result;
}

}  // namespace diskify
