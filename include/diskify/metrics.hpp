#pragma once
/// \file metrics.hpp
/// Benchmark metrics (Shay et al., see shared/reference/metrics.md) on any mesh with UVs, ours
/// or another program's, given as a UvMesh. Issue "Evaluation" extends this module.

#include <cstddef>

#include "diskify/io.hpp"

namespace diskify {

/// The benchmark's cut length: 1/2 * sum of the 3D lengths of the UV boundary edges (UV edges
/// with one triangle) that are not boundary edges of the 3D mesh (3D edges with one triangle),
/// with the 3D mesh scaled to unit total area. 0 for a mesh without area.
double benchmark_cut_length(const UvMesh& mesh);

/// Number of charts: connected components of triangles sharing a UV edge (both UV corners).
/// Triangles with a repeated UV index (repair's skipped faces) are not counted.
std::size_t count_charts(const UvMesh& mesh);

}  // namespace diskify
