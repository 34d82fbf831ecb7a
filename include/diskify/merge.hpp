#pragma once
/// \file merge.hpp
/// Algorithm 2 (paper section 4.2.2): greedy merging of adjacent disks whose union is a disk.

#include <cstddef>
#include <string>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

enum class MergeScore {
  perimeter_area,  ///< eq. (8): shared length / sqrt(max(A_i, A_j)); default threshold eps_5
  sharpness        ///< reciprocal of eq. (10) (see vertex_sharpness); default threshold 1e-2
};

/// Eq. (9): the perimeter/area score of a regular N-gon, 2 / sqrt(N cot(pi / N)).
double regular_polygon_score(int sides);

struct MergeOptions {
  MergeScore score = MergeScore::perimeter_area;
  double threshold = -1.0;  ///< merge while the best score >= threshold; < 0 means the score's
                            ///< default (eps_5 ~ 0.7624 for perimeter_area, 1e-2 for sharpness)
  /// After Algorithm 2, a chart with less than this fraction of its connected component's area
  /// is merged into the neighbour it shares the longest single-segment boundary with (largest
  /// shared length / sqrt(smaller area) first), as long as the union is a disk. Eq. (8) divides
  /// by the larger area, so a sliver beside a big chart never reaches eps on its own; this pass
  /// removes such fragments. 0 disables it (the paper's Algorithm 2 alone).
  double small_chart = 0.05;
  /// A merge is refused if the union's perimeter P would drop below min_roundness * sqrt(A)
  /// (a flat disk has 2 sqrt(pi) = 3.54, a hemisphere sqrt(2 pi) = 2.51). Charts that close
  /// up around a surface, like a sphere with a small hole, have P << sqrt(A), and a Tutte or
  /// harmonic map squeezes most of their triangles towards zero area. 0 disables the check.
  double min_roundness = 1.5;
};

struct MergeResult {
  std::size_t regions_in = 0;
  std::size_t regions = 0;
  std::size_t merges = 0;        ///< merges by Algorithm 2
  std::size_t small_merges = 0;  ///< merges of small charts afterwards
  std::size_t evaluations = 0;   ///< region boundary walks (cost measure)
  double threshold = 0.0;        ///< the threshold used
};

/// Merges regions of `labels` (disks, ids 0..k-1) while some adjacent pair (i, j) has a shared
/// boundary that is a single segment, i.e. chi(S_i n S_j) = 1 counting shared vertices and
/// edges (so the union is a disk by eq. 3), and score >= threshold; best score first (ties: lower
/// region ids). Incremental: a lazy priority queue holds pair scores, and a merge re-evaluates
/// only the merged region's boundary. On return labels are 0..regions-1 in order of lowest face.
/// Throws Error(topology) if a region is not a disk on entry or after merging (a bug).
MergeResult merge_regions(const Mesh& mesh, std::vector<int>& labels, const MergeOptions& options);

/// Per-vertex angle defect K_v in radians: 2 pi minus the sum of the angles of the vertex's
/// triangle corners (pi minus the sum on the mesh boundary); 0 for a flat interior vertex.
std::vector<double> angle_defects(const Mesh& mesh);

/// Per-vertex sharpness |K_v| + |H_v| of eq. (7)/(10), made independent of the mesh's scale:
/// K_v is the angle defect (2 pi - sum of angles; pi - sum on the mesh boundary), in radians;
/// H_v = 1/4 sum over edges at v of |dihedral angle| * length / Lbar, with Lbar the mesh's mean
/// edge length, i.e. the integrated mean curvature measured in mean edge lengths.
std::vector<double> vertex_sharpness(const Mesh& mesh);

}  // namespace diskify
