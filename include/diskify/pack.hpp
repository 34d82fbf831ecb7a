#pragma once
/// \file pack.hpp
/// Placing the charts of a segmented mesh into the unit square: the paper's grid (section 4.3)
/// and two packers that keep the charts' relative texel density (one scale for all charts) with
/// a padding given in texels.

#include <cstddef>
#include <string>

#include "diskify/mesh.hpp"

namespace diskify {

enum class PackMethod {
  grid,     ///< the paper's grid: one square cell per chart, best of `rotations` angles
  skyline,  ///< each chart's padded tight bounding rectangle, bottom-left on a skyline
  horizon   ///< each chart's padded outline (its lower and upper edge per texel column), placed
            ///< at the lowest position where it overlaps none of the charts placed so far: like
            ///< "Tetris" packing (Levy et al. 2002, section 6) round charts nest into each
            ///< other's gaps, and small charts also fill the holes left under bigger ones
            ///< (up to PackOptions::hole_charts charts)
};

/// "grid", "skyline" or "horizon".
const char* to_string(PackMethod method);
/// Inverse of to_string; throws diskify::Error(invalid_option) naming the value otherwise.
PackMethod parse_pack_method(const std::string& name);

struct PackOptions {
  PackMethod method = PackMethod::horizon;  ///< used by pack(); pack_grid ignores it

  // grid only
  double margin = 0.02;  ///< empty border inside each grid cell, as a fraction of the cell side
  int rotations = 90;    ///< rotations tried per chart, evenly in [0, 90) degrees

  // skyline and horizon
  int resolution = 1024;  ///< side of the square texture, in texels, that `padding` refers to
                          ///< (1 .. 32768); the packers place charts on this texel grid
  double padding = 4.0;   ///< minimum gap between two charts, in texels at `resolution` (>= 0);
                          ///< every chart also stays padding / 2 texels from the square's edge
  int orientations = 4;   ///< turns tried per chart after it is rotated to its minimum-area
                          ///< rectangle: 1 (none), 2 (also 90 degrees) or 4 (0, 90, 180, 270)
  /// Rotations tried (1..90) for a long chart (its longer side at least 0.6 times the side of
  /// a square of all charts' area: the charts that set the scale), evenly in [0, 90) degrees
  /// from its minimum-area rectangle, each with the `orientations` turns. They are tried (in
  /// every placement order again up to 16 charts, in the first above) once no order packed a
  /// scale without them, so a scale that packs without them still packs the same way.
  int angles = 6;
  /// horizon: up to this many charts (>= 0), small charts also drop into the holes under bigger
  /// ones; above, every outline rests on the ones below it. Searching the holes costs about
  /// charts x texel columns x chart width x holes per column per packing tried: 35-48 s for an
  /// unwelded STL soup of 4520 one-triangle charts, against 0.55 s resting, for a utilization of
  /// 0.38 instead of 0.30 (BENCHMARKS.md, "Packing thousands of charts").
  int hole_charts = 1000;
  /// horizon: once the packings of one scale (every placement order tried at it, together)
  /// have visited more than hole_work x columns^2 column intervals in the hole search (>= 0;
  /// columns = min(resolution, 2048)), the remaining charts rest on the ones below. A count,
  /// not a clock, so the result stays deterministic. Of the shared meshes only beast_quads
  /// reaches it; soups of 250-1000 one-triangle charts used 90-240 x 1024^2 per packing, 2.8-4.9
  /// s in all (BENCHMARKS.md, "A budget for the hole search", "One budget per scale").
  double hole_work = 32.0;
  /// skyline / horizon: threads (0 = the machine's cores; at most 2 are used): the search for
  /// the largest scale packs, next to each scale, the one it will likely try next, used only if
  /// it does. The result is the same for every count.
  int threads = 0;
};

struct PackResult {
  PackMethod method = PackMethod::grid;
  std::size_t charts = 0;
  int grid_side = 0;         ///< grid: p = ceil(sqrt(charts)); 0 for the other methods
  double utilization = 0.0;  ///< total UV chart area / area of [0,1]^2
  /// skyline / horizon: the one factor from 3D length to UV length that every chart got, so
  /// that a chart's UV area is scale^2 times its 3D area (texels per 3D unit = scale *
  /// resolution); 0 for grid. Charts without 3D area, or without UV area, are sized by their
  /// edge lengths instead (see pack()).
  double scale = 0.0;
  int attempts = 0;  ///< skyline / horizon: scales tried by the search for the largest one
};

/// The paper's grid packing (section 4.3): charts, in region-id order, go row by row into a
/// p x p grid, p = ceil(sqrt(k)); each chart is rotated by the tried angle that lets it be
/// scaled largest into its cell, then scaled uniformly and centered. Rewrites
/// halfedge_uv(mesh) in place; every UV ends in [0,1]^2.
PackResult pack_grid(Mesh& mesh, const PackOptions& options = {});

/// Packs the charts (regions of face_region(mesh), ids 0..k-1, all used) into [0,1]^2 with
/// `options.method`; rewrites halfedge_uv(mesh) in place, keeping each chart's shape up to a
/// rotation and a uniform scale (orientation is kept: no mirroring).
///
/// skyline and horizon: every chart is first scaled so that its UV area equals its 3D area
/// (one texel density for all charts; a chart with zero 3D or zero UV area is scaled so that
/// its UV edge lengths sum to its 3D edge lengths instead, and a chart with neither collapses
/// to a point), rotated to its minimum-area bounding rectangle (rotating calipers over its
/// convex hull), then all charts get one common scale, the largest the search finds for which
/// the packing fits the square. Charts are placed greedily, largest first, each in the best of
/// `orientations` turns: the one whose top ends lowest, ties to the leftmost. A scale fits when
/// one of up to four orders packs (decreasing rectangle area, longer side, shorter side, chart
/// area; ties by rectangle area, longer side, chart id), tried in that order; above 256 charts
/// only the first order is used; else when one of them (the first only above 16 charts) packs
/// with the long charts also turned by the `angles` rotations. Two charts are at
/// least `padding` texels apart (in the max norm, hence also in the Euclidean norm), every UV is in
/// [0,1]^2, and the same input gives bit-identical UVs. Throws diskify::Error(invalid_option) for
/// options out of range or when the charts cannot fit at any scale (too many charts for the padding
/// at this resolution), and diskify::Error(invalid_input) for bad region ids or non-finite UVs.
PackResult pack(Mesh& mesh, const PackOptions& options = {});

/// pack() (skyline or horizon) for a caller that wants a packing only if it beats one it has:
/// first tries `scale` (PackResult::scale's units); if no placement order packs it, returns
/// false and leaves the UVs as they were (one packing per order instead of a whole search);
/// otherwise searches the largest scale from there up, writes the UVs and `result`, and returns
/// true. Throws what pack() throws, and Error(invalid_option) for the grid method or a scale
/// that is not positive and finite.
bool pack_at_least(Mesh& mesh, const PackOptions& options, double scale, PackResult& result);

}  // namespace diskify
