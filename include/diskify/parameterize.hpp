#pragma once
/// \file parameterize.hpp
/// Per-chart UV parameterization of disk regions (paper section 4.3).

#include <cstddef>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

struct ParameterizeOptions {
  // (issue "Parameterization and packing" adds methods and boundary shapes here)
};

struct ParameterizeResult {
  std::size_t charts = 0;
  std::size_t flipped_triangles = 0;     ///< UV triangles with negative signed area
  std::size_t degenerate_triangles = 0;  ///< UV triangles with |signed area| <= 1e-14 * chart area
};

/// Tutte's embedding (uniform weights) of every region of face_region(mesh): the region's
/// boundary loop goes onto the unit circle by arc length (zero-length boundary edges get a
/// small floor so boundary points stay distinct), interior vertices solve the uniform
/// Laplace equation (Eigen sparse Cholesky). Writes chart-local UVs (inside the unit disk)
/// into halfedge_uv(mesh) for every corner. Every region must be a disk (one boundary loop);
/// otherwise throws diskify::Error(topology). Never writes NaN.
ParameterizeResult parameterize_tutte(Mesh& mesh, const ParameterizeOptions& options = {});

}  // namespace diskify
