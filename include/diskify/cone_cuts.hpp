#pragma once
/// \file cone_cuts.hpp
/// Cut to the cones: after the first map of a mesh cut to one disk per component, greedily add
/// cut branches from the disk's boundary to the vertex of greatest distortion, each kept only if
/// it lowers the map's energy by more than its weighted length. This is the greedy part of
/// Seamster (A. Sheffer and J. C. Hart, "Seamster: inconspicuous low-distortion texture seam
/// layout", IEEE Visualization 2002: seams grown to the points of high curvature, where a flat
/// map must stretch) and of OptCuts (M. Li, D. M. Kaufman, V. G. Kim, J. Solomon and A.
/// Sheffer, "OptCuts: joint optimization of surface cuts and parameterization", ACM TOG 37(6)
/// 2018: E_distortion + lambda |seams|, topological steps that lengthen a cut kept only when the
/// energy drop pays for them).

#include <cstddef>

#include "diskify/mesh.hpp"
#include "diskify/parameterize.hpp"

namespace diskify {

struct ConeCutOptions {
  /// lambda (>= 0): a branch of length L (divided by sqrt of the mesh's 3D area) is kept only if
  /// it lowers the map's distortion energy (the charts' area-weighted distortion, split_charts.hpp,
  /// per unit area of the whole mesh) by more than lambda x L. +inf turns branching off.
  double seam_weight = 0.5;
  int max_branches = 16;  ///< branches per disk at most (>= 0)
  /// Vertices whose one-ring distortion is below this never start a branch (>= 0): the map is
  /// already near an isometry there.
  double min_vertex_distortion = 0.1;
};

struct ConeCutResult {
  std::size_t tried = 0;              ///< branches unwrapped and measured
  std::size_t branches = 0;           ///< branches kept
  std::size_t rejected_overlaps = 0;  ///< branches refused because the disk's map then overlapped
  std::size_t branch_edges = 0;       ///< edges of the kept branches
  double branch_length = 0.0;         ///< their 3D length, divided by sqrt(mesh area)
  /// The map's distortion energy (per unit area of the mesh) before and after the branches.
  double energy_before = 0.0, energy_after = 0.0;
  ParameterizeResult parameterization;  ///< totals over every trial unwrap
};

/// For a mesh cut to one disk per component (face_region holds the component, every component
/// a disk; cut_to_disk) whose UVs (halfedge_uv, chart-local, not packed) come from `param`:
/// per disk, repeatedly takes the interior vertex whose one-ring (faces around it,
/// area-weighted) distorts most at the chart's best scale, the shortest edge path from it to the
/// disk's boundary, slits the mesh along it (cut_mesh; a path from the boundary keeps the disk a
/// disk) and unwraps that disk again with `param`, from its current map when param.method is
/// slim (warm_start and slim_guard: the slit's two sides start together and open up, and the
/// map cannot overlap itself; overlap.hpp still checks it). The branch is kept if
/// the energy drop exceeds seam_weight x its length and the new map does not overlap itself
/// where the old one did not (overlap.hpp); otherwise the disk is restored and left as it is
/// (the first branch refused ends the disk's branching). Deterministic.
/// Throws Error(invalid_option) for options out of range.
ConeCutResult cut_to_cones(Mesh& mesh, const ParameterizeOptions& param,
                           const ConeCutOptions& options = {});

}  // namespace diskify
