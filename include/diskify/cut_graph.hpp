#pragma once
/// \file cut_graph.hpp
/// Algorithm 3 (paper section 4.2.3, Theorem 1): the dual multigraph of a disk segmentation
/// (one node per region, one edge per connected boundary component between two regions), a
/// minimum spanning tree (Boost.Graph's Kruskal), and the cut: the boundary components that are
/// not in the tree.

#include <cstddef>
#include <string>
#include <vector>

#include "diskify/mesh.hpp"
#include "diskify/topology.hpp"

namespace diskify {

enum class BoundaryWeight {
  length,    ///< w(B) = L* - L_B: the tree keeps the longest boundaries, so the cut is short
  sharpness  ///< w(B) = eq. (7), sum of |K| + |H| over B's vertices: cuts follow sharp features
};
const char* to_string(BoundaryWeight weight);
/// Parses "length" or "sharpness"; throws Error(invalid_option) otherwise.
BoundaryWeight parse_boundary_weight(const std::string& name);

/// One edge of the multigraph: a connected component of S_a n S_b made of mesh edges.
struct BoundarySegment {
  int region_a = -1, region_b = -1;  ///< region_a < region_b
  std::vector<int> edges;            ///< mesh edge indices, ascending
  double length = 0.0;               ///< L_B, sum of 3D edge lengths
  double weight = 0.0;               ///< w(B) as chosen
  bool in_tree = false;
};

struct CutGraphOptions {
  BoundaryWeight weight = BoundaryWeight::length;
  /// Remove dangling branches of the cut (cut vertices of degree 1 inside the mesh) as long as
  /// the rest still opens every component; zipping two consecutive boundary edges of a disk
  /// gives a disk, so the result stays one disk per component and the cut gets shorter. Closed
  /// genus-0 components are not pruned (a two-edge slit would leave Tutte nothing to work with).
  bool prune = true;
  /// A component whose boundary length P is below min_roundness * sqrt(area) (a closed surface
  /// with a small hole, e.g. from splitting a non-manifold edge) is opened by the whole tree
  /// cut, unpruned, even if it is already a disk: Tutte would otherwise squeeze it to nothing.
  /// 0 disables.
  double min_roundness = 1.5;
};

/// Per connected component: is its boundary shorter than min_roundness * sqrt(area)? True for
/// closed components (with min_roundness > 0).
std::vector<char> short_boundary_components(const Mesh& mesh, const std::vector<int>& component,
                                            std::size_t components, double min_roundness);

struct CutGraphResult {
  std::size_t regions = 0;
  std::vector<BoundarySegment> segments;  ///< the multigraph's edges
  std::vector<int> cut_edges;             ///< mesh edges to cut, ascending
  std::size_t tree_segments = 0;
  std::size_t cut_segments = 0;  ///< segments not in the tree (before pruning)
  std::size_t pruned_edges = 0;
  double cut_length = 0.0;  ///< sum of 3D lengths of cut_edges
};

/// Builds the multigraph in one pass over the mesh's edges (sorting the region-boundary edges by
/// region pair, then joining edges of one pair that share a vertex), O(|E| log |E|), and
/// computes the cut. `labels` must be a disk segmentation (ids 0..k-1) where every component
/// that is not itself one disk has at least 3 regions (Theorem 1); cut_to_disk ensures this.
/// `components`, if given, must be component_topology(mesh) (saves recomputing it).
CutGraphResult compute_cut_graph(const Mesh& mesh, const std::vector<int>& labels,
                                 const CutGraphOptions& options = {},
                                 const ComponentTopology* components = nullptr);

}  // namespace diskify
