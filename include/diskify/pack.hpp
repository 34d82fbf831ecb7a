#pragma once
/// \file pack.hpp
/// Placing the charts of a segmented mesh into the unit square.

#include <cstddef>

#include "diskify/mesh.hpp"

namespace diskify {

struct PackOptions {
  double margin = 0.02;  ///< empty border inside each grid cell, as a fraction of the cell side
  int rotations = 90;    ///< rotations tried per chart, evenly in [0, 90) degrees
};

struct PackResult {
  std::size_t charts = 0;
  int grid_side = 0;         ///< p = ceil(sqrt(charts))
  double utilization = 0.0;  ///< total UV chart area / area of [0,1]^2
};

/// The paper's grid packing (section 4.3): charts, in region-id order, go row by row into a
/// p x p grid, p = ceil(sqrt(k)); each chart is rotated by the tried angle that lets it be
/// scaled largest into its cell, then scaled uniformly and centered. Rewrites
/// halfedge_uv(mesh) in place; every UV ends in [0,1]^2.
PackResult pack_grid(Mesh& mesh, const PackOptions& options = {});

}  // namespace diskify
