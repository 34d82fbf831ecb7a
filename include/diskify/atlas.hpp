#pragma once
/// \file atlas.hpp
/// The whole pipeline, from a polygon soup to a packed UV atlas, as the tools (and the Python
/// module) run it: repair -> segment (Algorithms 1-2) or cut to one disk per component
/// (Algorithm 3) -> unwrap every disk -> split or slit the charts the map squeezes -> pack.
/// Every stage is also a function of its own (repair.hpp, segment.hpp, cut.hpp,
/// parameterize.hpp, squeeze.hpp, pack.hpp); this header only chains them, times them and
/// applies the documented fallbacks, so that a caller gets the tools' result without a tool.

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "diskify/cone_cuts.hpp"
#include "diskify/cut.hpp"
#include "diskify/io.hpp"
#include "diskify/mesh.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "diskify/split_charts.hpp"
#include "diskify/squeeze.hpp"
#include "diskify/zero_area.hpp"

namespace diskify {

enum class Pipeline {
  segment,  ///< disk charts: segment (Algorithms 1-2); diskify-segment
  cut       ///< one disk per component: segment, then cut (Algorithm 3); diskify-cut
};

/// "segment" or "cut".
const char* to_string(Pipeline pipeline);
/// Inverse of to_string(Pipeline); throws diskify::Error(invalid_option) naming the value.
Pipeline parse_pipeline(const std::string& name);

struct AtlasOptions {
  Pipeline pipeline = Pipeline::segment;
  /// cut.segment: the segmentation (both pipelines; its seed also seeds the squeeze splits);
  /// cut.graph: the cut graph (Pipeline::cut only).
  CutOptions cut;
  ParameterizeOptions parameterize;
  /// Split the charts the map squeezes (Pipeline::segment; segmentation.regions then counts the
  /// final charts) or slit them (Pipeline::cut: still one disk per component), and unwrap again
  /// (squeeze.hpp). Timed within "parameterize".
  bool split_squeezed = true;
  SqueezeOptions squeeze;  ///< its seed is replaced by cut.segment.seed
  /// Pipeline::segment: the distortion bound and the overlap test of split_charts (its seed is
  /// replaced by cut.segment.seed, its squeeze test by split_squeezed and squeeze).
  SplitChartsOptions split;
  /// Pipeline::cut: cut branches to the cones after the first map (cone_cuts.hpp), when
  /// cones.seam_weight is finite; off by default here (the tools turn it on for slim).
  ConeCutOptions cones = [] {
    ConeCutOptions c;
    c.seam_weight = std::numeric_limits<double>::infinity();
    return c;
  }();
  PackOptions pack;
  /// Pipeline::segment: while the packing fills less than pack_split.target of the square, the
  /// longest chart is split across its length and the charts packed again (pack_with_splits in
  /// split_charts.hpp; within split's distortion bound). Its trials count in the "pack" stage.
  PackSplitOptions pack_split;
  bool unwrap = true;  ///< false: stop after the segmentation or the cut (no UVs, no packing)
  /// Called when a stage starts, with its name ("repair", "voronoi", ..., "pack"); may be empty.
  std::function<void(const std::string&)> progress;
};

struct AtlasResult {
  RepairResult repaired;  ///< the mesh (face_region, halfedge_uv, ...) and the maps to the input
  SegmentResult segmentation;  ///< also set for Pipeline::cut (the segmentation the cut used)
  CutResult cut;               ///< Pipeline::cut only
  ParameterizeResult parameterization;  ///< of the final UVs
  SqueezeResult squeeze;                ///< Pipeline::cut with split_squeezed
  SplitChartsResult split;              ///< Pipeline::segment
  /// Pipeline::cut: disks whose map overlapped itself, unwrapped again without overlap.
  std::size_t overlap_fixes = 0;
  ConeCutResult cones;  ///< Pipeline::cut: the branches to the cones
  /// Zero-area UV triangles left by the steps above, split off (both pipelines; zero_area.hpp).
  /// In Pipeline::cut a disk they split is no longer one chart per component.
  ZeroAreaResult zero_area;
  PackResult packing;
  PackSplitResult pack_split;  ///< Pipeline::segment
  /// Why the grid packing was used instead of the requested packer (the charts could not fit at
  /// the requested padding and resolution), or empty.
  std::string pack_fallback;
  /// Wall seconds per stage in order: repair, the segmentation's stages (dual_graph, voronoi,
  /// refine, merge), the cut's (cut_prepare, cut_graph, cut, validate), parameterize, pack.
  /// make_atlas appends, so a caller may put its own "read" first.
  std::vector<std::pair<std::string, double>> seconds;
};

/// Runs the pipeline on `soup` into `result` (its mesh is filled in place: OpenMesh meshes have
/// no move assignment, and a copy would lose the spare capacity the cut needs). On return the
/// mesh's charts are disks with UVs in [0,1]^2 (when options.unwrap). If the requested packer
/// cannot fit the charts, the grid packing is used and result.pack_fallback says why. Throws
/// diskify::Error for unusable input (no face survives repair) and invalid options.
/// Coordinates beyond 2^64 (or all below 2^-64) in magnitude, whose squared lengths would
/// overflow (or areas underflow), are computed on scaled by a power of two (exact) that brings
/// the largest into [1, 2); the mesh, the cut's lengths and area and the packing scale are given
/// back in the input's units.
void make_atlas(const Soup& soup, const AtlasOptions& options, AtlasResult& result);

/// The result as the output files hold it: the input's vertices and faces (polygons as fan
/// triangles) with per-corner UVs (make_uv_mesh; `reorient` writes the faces repair reoriented
/// in their new winding).
UvMesh atlas_uv_mesh(const Soup& soup, AtlasResult& result, bool reorient = false);

}  // namespace diskify
