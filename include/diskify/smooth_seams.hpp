#pragma once
/// \file smooth_seams.hpp
/// Straightens the boundaries of a disk segmentation. Region boundaries follow the Voronoi cells
/// of the dual graph and zig-zag along triangle edges; each boundary segment between two
/// junction vertices is replaced by a shorter edge path through the faces of the two regions it
/// separates, when both regions stay disks and keep their neighbours and junctions.

#include <cstddef>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

struct SmoothSeamsOptions {
  /// Passes over the boundary segments at most (>= 1). The first pass tries every segment; each
  /// later one only those whose two regions changed since their last try. Every accepted
  /// replacement shortens the seams, so the passes end on their own long before this cap.
  int max_passes = 8;
  /// A replacement path must be shorter than (1 - min_gain) x the segment's length (>= 0): a
  /// relative margin that keeps rounding noise from moving faces back and forth.
  double min_gain = 1e-9;
  /// The faces a replacement moves form a strip along the old path; on each side its area may
  /// be at most max_strip_width x (the segment's mean edge length) x (its length) (>= 0), i.e.
  /// that many edge lengths wide on average. Straightening a zig-zag moves thin strips; the
  /// bound keeps a segment whose ends are close from sweeping a region into a sliver.
  double max_strip_width = 2.0;
  /// When > 0, a replacement path keeps to the vertices within this many edge rings of the old
  /// path: it straightens the zig-zag where the seam runs instead of taking a shortcut across
  /// the regions (0: anywhere in the two regions).
  int corridor = 0;
};

struct SmoothSeamsResult {
  std::size_t segments = 0;      ///< boundary segments between two junction vertices
  std::size_t loops = 0;         ///< closed seams without a junction (left as they are)
  std::size_t straightened = 0;  ///< segments replaced by a shorter path at least once
  std::size_t replacements = 0;  ///< accepted replacements over all passes
  std::size_t rejected = 0;      ///< shorter paths refused (topology, or strip too wide)
  std::size_t passes = 0;        ///< passes run
  std::size_t faces_moved = 0;   ///< face relabellings over all accepted replacements
  double length_before = 0.0;    ///< total 3D length of the region boundaries, before
  double length_after = 0.0;     ///< and after (never more than before)
  /// A changed region failed the exit disk check (a bug: never seen); the input labels were
  /// restored and the counts of moves above reset.
  bool reverted = false;
};

/// `labels` holds a disk segmentation (one id per face, ids 0..k-1, every region a disk, as
/// refine and merge leave it). For each boundary segment S between regions A and B -- a maximal
/// path of mesh edges with A on one side and B on the other, ending at junction vertices (where
/// three or more regions meet, or on the mesh boundary) -- finds the shortest edge path P from
/// one end of S to the other (A* on edge lengths, the straight-line distance as heuristic, so it
/// only explores near S) whose inner vertices have all their faces in A or B, lie off the mesh
/// boundary and touch no other A-B boundary; then moves the faces between S and P to the other
/// region, one face at a time, each move kept only if it leaves both regions disks (the face
/// meets the region it joins, and the rest of the one it leaves, in one arc of its boundary),
/// leaves no region empty, and changes the set of regions at no vertex of the mesh boundary or
/// of another region; the faces moved per side must fit max_strip_width. A replacement is kept
/// only if it completes (the new boundary is P);
/// otherwise its moves are undone. So the number of regions, their adjacency (which pairs share
/// an edge, and the connected components of each shared boundary) and every junction stay as
/// they were, and the total seam length never grows. A closed seam without a junction (a closed
/// genus-0 surface in two regions) is left alone: shortening it would shrink one region. Cost:
/// per try, the A* band around S plus the faces moved; deterministic (ties by index). A final
/// linear check measures every changed region; should one not be a disk (a bug), the input labels
/// are restored (`reverted`). Throws Error(invalid_option) on bad options.
///
/// With `only` (region ids), only the segments between two regions of that list are tried, so
/// no face of another region moves (split_charts straightens the seams of the charts it split
/// without touching the maps of the others); the segments and the exit check still cost one pass
/// over the mesh.
SmoothSeamsResult smooth_seams(const Mesh& mesh, std::vector<int>& labels,
                               const SmoothSeamsOptions& options = {},
                               const std::vector<int>* only = nullptr);

/// Total 3D length of the interior edges whose two faces have different labels.
double seam_length(const Mesh& mesh, const std::vector<int>& labels);

}  // namespace diskify
