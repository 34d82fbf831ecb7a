#pragma once
/// \file refine.hpp
/// Algorithm 1 (paper section 4.2.1): split every region that is not a topological disk by a
/// farthest-point Voronoi partition of its own faces, until every region is a disk.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "diskify/dual_graph.hpp"
#include "diskify/mesh.hpp"

namespace diskify {

struct RefineOptions {
  int samples = 5;         ///< k: samples per split of a non-disk region (>= 2)
  std::uint64_t seed = 0;  ///< seeds each split (mixed with the split's ordinal)
};

struct RefineResult {
  std::size_t regions_in = 0;  ///< regions before refinement
  std::size_t regions = 0;     ///< disks after refinement
  std::size_t splits = 0;      ///< non-disk regions that were split
  std::size_t max_depth = 0;   ///< deepest recursion level reached
};

/// `labels` holds a region id per face (any non-negative ids); on return it holds disk ids
/// 0..regions-1, numbered in order of each region's lowest face index. Terminates on every input
/// (Proposition 1): a split of a region with n >= 2 faces gives at least two non-empty cells, each
/// smaller than the region, and a single face is a disk. Throws Error(invalid_option) if
/// samples < 2.
RefineResult refine_to_disks(const Mesh& mesh, const DualGraph& dual, std::vector<int>& labels,
                             const RefineOptions& options = {});

/// Renumbers labels to 0..k-1 in order of first appearance by face index; returns k.
int compact_labels(std::vector<int>& labels);

/// Faces grouped by label (labels must be 0..k-1): faces of region r are
/// order[offsets[r] .. offsets[r+1]), ascending. O(|F| + k).
void group_by_label(const std::vector<int>& labels, int k, std::vector<int>& offsets,
                    std::vector<int>& order);

}  // namespace diskify
