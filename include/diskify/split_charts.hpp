#pragma once
/// \file split_charts.hpp
/// Distortion-bounded and overlap-free charts (segment pipeline). After unwrapping, a chart is
/// split in two disks when its map distorts more than a bound, overlaps itself, or squeezes
/// part of it to almost no UV area; only the new charts are unwrapped again, for a few rounds.
///
/// Distortion of a chart: its symmetric Dirichlet energy at the best uniform scale, per unit 3D
/// area, minus 4 (the value of an isometry): with a = sum_T A_T |J_T|^2 and
/// b = sum_T A_T |J_T^-1|^2, distortion = 2 sqrt(a b) / A - 4 >= 0, 0 only for an isometry up to
/// scale. A chart with a flipped or collapsed triangle has infinite distortion.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "diskify/mesh.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/smooth_seams.hpp"

namespace diskify {

struct SplitChartsOptions {
  /// Split a chart whose distortion exceeds this (>= 0; +inf: no bound).
  double max_distortion = std::numeric_limits<double>::infinity();
  bool split_overlaps = true;  ///< split a chart whose map overlaps itself (overlap.hpp)
  /// Split a chart whose squeezed triangles (UV share < squeeze_ratio x 3D share) hold more than
  /// squeeze_fraction of its 3D area (what fixed-boundary maps do to long protrusions).
  bool split_squeezed = true;
  double squeeze_ratio = 1e-8;
  double squeeze_fraction = 0.001;
  /// Split / unwrap rounds at most (>= 0; 0 = only measure). The rounds go on until no chart
  /// is flagged; this cap only guards against a chart the splits cannot bring within the bound.
  /// On the 26 shared meshes at the default bound the most is 18 (cow), and every chart ends
  /// within the bound. With 6 rounds, the previous cap, cow, truck, beast_quads and plane_holes
  /// kept 18 charts over it, the worst at distortion 19.6 (cow, whose hooves were blank under a
  /// checker) and 23.6 (truck) against the bound 0.35.
  int max_rounds = 32;
  /// slim: the pieces of a split chart start from the chart's map (ParameterizeOptions::
  /// warm_start) instead of a fresh mean-value map. Off by default: on airplane, beast_quads,
  /// cow and kitten it cut the optimization's seconds by 1.3x but raised the mean area / angle
  /// distortion from 0.106 / 0.248 to 0.121 / 0.281 (BENCHMARKS.md).
  bool warm_start = false;
  /// Straighten the seams a round's splits made (smooth_seams between two of its new charts)
  /// before they are unwrapped: the splits follow Dijkstra paths and Voronoi cells, which
  /// zig-zag along triangle edges like the segmentation's did.
  bool smooth_seams = true;
  /// One pass, one edge ring: straightening removes the zig-zag along the split; a shortcut
  /// across the two pieces (the unbounded smoothing of segment()) would move the seam away from
  /// the distortion it was cut through (bimba: a 1275-face chart split into 1134 and 141 faces,
  /// and four more splits), and more passes let it creep there strip by strip.
  SmoothSeamsOptions smooth = split_seam_smoothing();
  static SmoothSeamsOptions split_seam_smoothing() {
    SmoothSeamsOptions o;
    o.max_passes = 1;
    o.corridor = 1;
    o.max_strip_width = 1.0;
    return o;
  }
  /// slim: an unwrap that another round may still split stops optimizing a chart (of at least
  /// ParameterizeOptions::slim_give_up_min_vertices vertices) once the chart cannot come within
  /// give_up x max_distortion (ParameterizeOptions::slim_give_up); the chart is split from that
  /// map. A chart that stopped early and ends unsplit is optimized on to the end. >= 1; +inf:
  /// never. At 2, no chart on the shared meshes stopped that would have ended within the bound
  /// (BENCHMARKS.md).
  double give_up = 2.0;
  /// The split through the seed, for charts split for their distortion. Every face goes to the
  /// nearer (in the dual graph) of the most distorted face and one of its neighbours, so the
  /// border crosses the chart through the distortion, as a cut to a cone point does: a vertex
  /// on the border is free to open up, while the angle defect of an interior vertex is what
  /// a map must stretch to flatten. Of the seed's three neighbours, the one whose two sides
  /// are disks and leave the least interior curvature (the sum of |angle defect| over interior
  /// vertices) in the more curved side; it replaces the split along the boundary when that is
  /// below through_seed x what the boundary split leaves (0: never). BENCHMARKS.md, "The split
  /// through the seed, chosen by curvature": at the bound 0.35, 22.5 charts against 23.0, cut
  /// length 6.71 against 6.93, area / angle 0.084 / 0.180 against 0.086 / 0.182. Taking it
  /// whenever its sides are disks cut the charts further but doubled turbineblade's time.
  double through_seed = 0.8;
  /// The short split, for charts split for their distortion. The split along the boundary
  /// (split_charts) runs lengthwise through the chart, which is what a squeezed protrusion
  /// needs, but across a chart that is long for another reason it leaves a seam as long as the
  /// chart. So when it gives two disks, the farthest-point Voronoi split seeded at the same face
  /// is tried too, and taken if its two sides are disks and its seam is shorter than
  /// short_split x the boundary split's (3D lengths, before straightening; 0: never).
  /// BENCHMARKS.md, "The short split": over the shared meshes at the bound 0.25, mean cut
  /// length 7.54 -> 7.21 and utilization 0.612 -> 0.630, for 23.7 -> 24.7 charts and the same
  /// distortion.
  double short_split = 0.5;
  /// A piece of a short split is split the short way again only if its distortion is at most
  /// short_split_progress x that of the chart it came from: otherwise the bisector missed the
  /// distortion, and the boundary split, which cuts into it, is used. The last round
  /// (max_rounds) always splits along the boundary, since no round is left to split a piece
  /// the bisector left distorted. Without the last-round rule, airplane's angle discrepancy
  /// went from 0.17 to 0.25 at the bound 0.35, with charts left at 7 x the bound; without
  /// either rule, to 0.31 at the bound 0.25. >= 0.
  double short_split_progress = 0.5;
  /// After the rounds, each chart under this fraction of the charts' total 3D area, smallest
  /// first, joins the neighbour it shares the longest seam with (or the second longest) when
  /// their union is a disk whose new map is within the bound and neither overlaps nor is
  /// squeezed; a refused trial leaves both maps as they were. With slim a trial starts from the
  /// two maps joined (the piece moved by the similarity that best fits its seam onto the
  /// neighbour's) when no triangle of that start is not positive; no trial is made for a
  /// union above 50,000 faces or past 4 x the mesh's faces unwrapped. The rounds cut tips and
  /// corners into small pieces, each split taken for the chart it came from, not for the pieces'
  /// final neighbours. In [0, 1]; 0: off.
  double merge_back = 0.01;
  std::uint64_t seed = 0;  ///< seeds the fallback splits
};

/// `param` as split_charts unwraps charts that a later round may split: with
/// ParameterizeOptions::slim_give_up at options.give_up x options.max_distortion (slim, a finite
/// bound, max_rounds > 0). The unwrap before split_charts uses it too (atlas.cpp).
ParameterizeOptions split_unwrap_options(const ParameterizeOptions& param,
                                         const SplitChartsOptions& options);

struct SplitChartsResult {
  std::size_t rounds = 0;             ///< rounds that split something
  std::size_t distortion_splits = 0;  ///< charts split for their distortion
  std::size_t overlap_splits = 0;     ///< charts split because they overlapped
  std::size_t squeeze_splits = 0;     ///< charts split because they were squeezed
  std::size_t charts = 0;             ///< charts at the end
  /// Charts still over the bound, overlapping or squeezed after max_rounds (or unsplittable:
  /// a single triangle).
  std::size_t remaining_distorted = 0, remaining_overlaps = 0, remaining_squeezed = 0;
  /// Overlapping charts that could not be split away, unwrapped again without overlap
  /// (unwrap_without_overlap), so that no chart overlaps at the end.
  std::size_t overlap_fallbacks = 0;
  /// Overlapping charts within the bound unwrapped again without overlap instead of being split
  /// (split only if that map still overlaps or exceeds the bound).
  std::size_t guarded_overlaps = 0;
  /// The straightening of the splits' seams, over all rounds: segments replaced by a shorter
  /// path, and the 3D seam length this removed (in the mesh's units).
  std::size_t smoothed_segments = 0;
  double smoothed_length = 0.0;
  /// Charts whose optimization stopped early (SplitChartsOptions::give_up), over all unwraps
  /// including the first one's (the `given_up` list), and those of them that ended unsplit and
  /// were optimized on.
  std::size_t given_up = 0, finished = 0;
  std::size_t merged_back = 0;         ///< small charts joined to a neighbour (merge_back)
  double max_chart_distortion = 0.0;   ///< over the final charts
  double mean_chart_distortion = 0.0;  ///< area-weighted, over the final charts
  /// Totals over every unwrap the rounds made (its charts count the charts unwrapped again).
  ParameterizeResult parameterization;
};

/// Unwraps the listed charts again so that none overlaps itself: with slim, optimized with
/// slim_guard (every step keeps the boundary simple; its start is a bijection), and a chart that
/// still overlaps (a start whose boundary points coincide) gets the bijective start alone; with
/// another method, the bijective start (mvc for arap, tutte otherwise, on a convex boundary).
/// Adds the unwraps' counts to `total`; returns regions.size().
std::size_t unwrap_without_overlap(Mesh& mesh, const ParameterizeOptions& param,
                                   const std::vector<int>& regions, ParameterizeResult& total);

/// Per chart of face_region(mesh) (ids 0..k-1), its distortion (see above) from halfedge_uv.
std::vector<double> chart_distortions(Mesh& mesh);

/// For a mesh whose regions (face_region, ids 0..k-1, every region a disk) were unwrapped with
/// `param`: repeats, up to options.max_rounds, (0) with slim, unwrap the overlapping charts that
/// are within the distortion bound again without overlap (unwrap_without_overlap), (1) flag the
/// charts over the distortion bound, overlapping or squeezed (each with a seed face: the most
/// distorted face, a face at the overlap, the most squeezed face), (2) split each flagged chart in
/// two: its boundary loop is cut into two arcs of equal length at the boundary point nearest the
/// seed and at the opposite point, every face goes to the nearer arc (a farthest-point Voronoi
/// split if that leaves a side empty), and pieces that are not disks are refined into disks
/// (Algorithm 1); the first piece keeps the chart's id, the others get new ids k, k+1, ...; (3)
/// unwrap only the new charts (parameterize_regions). Charts that still overlap at the end are
/// unwrapped again by unwrap_without_overlap. Then small charts merge into a neighbour where the
/// union stays within the bound (SplitChartsOptions::merge_back; ids stay 0..k-1, a merged
/// chart's id going to the chart with the last id). Every region is a disk throughout;
/// deterministic for a given seed. `given_up`: the regions whose first unwrap stopped early
/// (ParameterizeResult::slim_given_up of an unwrap with split_unwrap_options); any of them, like
/// any chart of a later round that stopped early, that ends unsplit is optimized on. Throws
/// Error(invalid_option) for options out of range.
SplitChartsResult split_charts(Mesh& mesh, const ParameterizeOptions& param,
                               const SplitChartsOptions& options = {},
                               const std::vector<int>& given_up = {});

/// Splits for the packing (segment pipeline): a greedy packer in a square cannot do better than
/// its longest chart lets it, and a few long charts (a strip, a limb) leave most of the square
/// empty whatever the order. While the packing uses less than `target` of the square, the
/// chart with the longest principal extent is split across its length into two disks (the
/// farthest-point Voronoi split whose first sample is its face farthest along that axis), the
/// two are unwrapped again, and the packing is done again; the split is kept if both new maps
/// are within the split options' distortion bound, do not overlap and are not squeezed, and
/// the packing's utilization grows by more than `min_gain` (relative); otherwise both charts'
/// regions and UVs are put back as they were, and the next longest chart is tried.
struct PackSplitOptions {
  double target = 0.65;    ///< try splits while the utilization is below this (0: never)
  int max_splits = 4;      ///< splits kept at most (>= 0)
  int max_refused = 2;     ///< trials refused before giving up (>= 0)
  double min_gain = 0.02;  ///< a split must raise the utilization by this fraction (>= 0)
  /// No trial for a chart above this many faces: it unwraps the chart again, and the packer's
  /// whole run too (see PackOptions), so on big meshes one trial costs seconds.
  int max_faces = 60000;
};

struct PackSplitResult {
  std::size_t trials = 0;               ///< splits tried
  std::size_t kept = 0;                 ///< splits kept
  double utilization_before = 0.0;      ///< of the first packing
  ParameterizeResult parameterization;  ///< totals over the trials' unwraps
};

/// Throws Error(invalid_option) for options out of range (pack_with_splits checks them too).
void check_pack_split_options(const PackSplitOptions& options);

/// Packs the charts of face_region(mesh) (ids 0..k-1, each a disk with its map) with `pack`,
/// then makes the splits above (none for the grid packing, whose cells have no common scale);
/// returns the final packing (of the UVs the mesh ends with). Region ids stay 0..k'-1 (a kept
/// split's second chart gets the next id). Deterministic. Throws what pack() throws, and
/// Error(invalid_option) for options out of range.
PackResult pack_with_splits(Mesh& mesh, const ParameterizeOptions& param,
                            const SplitChartsOptions& split, const PackOptions& pack,
                            const PackSplitOptions& options, PackSplitResult& result);

}  // namespace diskify
