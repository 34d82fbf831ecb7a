#pragma once
/// \file segment.hpp
/// The segmentation branch of the pipeline: dual graph -> FPS-Voronoi -> refine (Algorithm 1)
/// -> merge (Algorithm 2). Writes face_region(mesh).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "diskify/dual_graph.hpp"
#include "diskify/merge.hpp"
#include "diskify/mesh.hpp"
#include "diskify/smooth_seams.hpp"

namespace diskify {

struct SegmentOptions {
  Metric metric = Metric::geodesic;  ///< dual-graph distance; also picks the merge score
                                     ///< (geodesic: perimeter/area eq. 8, isophotic: sharpness)
  int samples = 0;                   ///< initial FPS samples over the whole mesh; 0 = automatic:
                                     ///< N(g) = 2(g + 1) per component (appendix D.2)
  int refine_samples = 5;            ///< k of Algorithm 1 (>= 2)
  double threshold = -1.0;           ///< merge threshold eps; < 0 = the score's default
  bool refine = true;                ///< run Algorithm 1; false leaves the plain Voronoi cells,
                                     ///< which need not be disks (a baseline: merge is skipped)
  bool merge = true;                 ///< run Algorithm 2
  double small_chart = 0.05;         ///< see MergeOptions::small_chart; 0 = paper's merge only
  /// Straighten the region boundaries last (smooth_seams): each boundary segment between two
  /// junctions becomes a shorter edge path where both regions stay disks and keep their
  /// neighbours. Needs refine (disk regions); the seams never get longer.
  bool smooth_seams = true;
  SmoothSeamsOptions smooth;  ///< passes and margin of the straightening
  std::uint64_t seed = 0;     ///< same seed + same mesh => same regions
  /// Called when a stage starts, with its name (e.g. "voronoi"); may be empty.
  std::function<void(const std::string&)> progress;
};

struct SegmentResult {
  std::size_t initial_samples = 0;  ///< FPS samples of the initial Voronoi partition
  std::size_t voronoi_regions = 0;
  std::size_t refined_regions = 0;  ///< disks after Algorithm 1
  std::size_t refine_splits = 0;
  std::size_t regions = 0;  ///< final charts
  std::size_t merges = 0;
  std::size_t small_merges = 0;  ///< small charts merged after Algorithm 2
  double threshold = 0.0;        ///< merge threshold used
  SmoothSeamsResult smooth;      ///< the seam straightening (all zero when it is off)
  /// Wall seconds per stage, in order: dual_graph, voronoi, refine, merge, smooth.
  std::vector<std::pair<std::string, double>> seconds;
};

/// Segments the mesh into topological disks and stores the ids (0..regions-1) in
/// face_region(mesh). Every face gets exactly one region; every region is a disk (checked).
/// If `dual_out` is given, the dual graph built for the segmentation is moved into it, so that a
/// later stage (cut_to_disk's extra splits) need not build it again.
SegmentResult segment(Mesh& mesh, const SegmentOptions& options = {},
                      DualGraph* dual_out = nullptr);

/// The initial sample count that samples = 0 stands for: sum over components of 2(g + 1).
std::size_t automatic_samples(const Mesh& mesh);

}  // namespace diskify
