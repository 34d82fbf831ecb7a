/// \file atlas.cpp
/// The pipeline of diskify-segment and diskify-cut as one library call: each stage is timed
/// into AtlasResult::seconds, and the documented fallbacks (grid packing when the packer cannot
/// fit the charts) live here rather than in the tools.

#include "diskify/atlas.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "diskify/error.hpp"
#include "diskify/overlap.hpp"
#include "diskify/zero_area.hpp"

namespace diskify {
namespace {

/// Appends (name, wall seconds) to `out` when it goes out of scope.
class StageTimer {
 public:
  StageTimer(std::vector<std::pair<std::string, double>>& out, const char* name)
      : out_(out), name_(name), begin_(std::chrono::steady_clock::now()) {}
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;
  ~StageTimer() {
    const auto end = std::chrono::steady_clock::now();
    out_.emplace_back(name_, std::chrono::duration<double>(end - begin_).count());
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  const char* name_;
  std::chrono::steady_clock::time_point begin_;
};

/// 0, or the exponent e such that 2^e brings the largest coordinate magnitude m of the vertices
/// that faces use into [1, 2), when m is beyond 2^64 or below 2^-64: squared lengths of
/// coordinates near 1e154 overflow, and areas of coordinates near 1e-154 underflow (found by
/// fuzz_pipeline: a torus at 1e300 failed with "non-finite boundary length", one at 1e-300 came
/// out as 192 degenerate faces in 180 charts). Scaling by a power of two is exact. (An exponent,
/// not a factor: for subnormal coordinates 2^e is beyond double's range.)
int extreme_exponent(const Soup& soup) {
  double m = 0.0;
  for (const int v : soup.face_indices)
    if (v >= 0 && static_cast<std::size_t>(v) < soup.points.size())
      for (int k = 0; k < 3; ++k) m = std::max(m, std::fabs(soup.points[std::size_t(v)][k]));
  if (!(m > 0.0) || !std::isfinite(m) || (m < 0x1p64 && m > 0x1p-64)) return 0;
  return -std::ilogb(m);
}

Vec3 scaled(const Vec3& p, int e) {
  return Vec3(std::ldexp(p[0], e), std::ldexp(p[1], e), std::ldexp(p[2], e));
}

/// Gives the mesh and the lengths and areas of the result back in the input's units.
void unscale(AtlasResult& result, int e) {
  Mesh& mesh = result.repaired.mesh;
  for (auto v : mesh.vertices()) mesh.set_point(v, scaled(mesh.point(v), -e));
  result.cut.area = std::ldexp(result.cut.area, -2 * e);
  result.cut.graph.cut_length = std::ldexp(result.cut.graph.cut_length, -e);
  for (BoundarySegment& s : result.cut.graph.segments) s.length = std::ldexp(s.length, -e);
  result.packing.scale = std::ldexp(result.packing.scale, e);
}

/// The slim work of a later pass (cone branches, overlap redo) added to the pipeline's counts;
/// the chart and triangle counts are the caller's to set.
void add_slim_work(ParameterizeResult& total, const ParameterizeResult& pass) {
  total.slim_iterations += pass.slim_iterations;
  total.slim_factorizations += pass.slim_factorizations;
  total.slim_amg_charts += pass.slim_amg_charts;
  total.slim_cg_iterations += pass.slim_cg_iterations;
  total.slim_amg_fallbacks += pass.slim_amg_fallbacks;
}

/// options.split with the pipeline's seed, squeeze test and seam smoothing.
SplitChartsOptions split_options(const AtlasOptions& options) {
  SplitChartsOptions split = options.split;
  split.seed = options.cut.segment.seed;
  split.split_squeezed = options.split_squeezed;
  split.squeeze_ratio = options.squeeze.ratio;
  split.squeeze_fraction = options.squeeze.fraction;
  split.smooth_seams = split.smooth_seams && options.cut.segment.smooth_seams;
  return split;
}

}  // namespace

const char* to_string(Pipeline pipeline) {
  return pipeline == Pipeline::cut ? "cut" : "segment";
}

Pipeline parse_pipeline(const std::string& name) {
  if (name == "segment") return Pipeline::segment;
  if (name == "cut") return Pipeline::cut;
  throw Error(ErrorCode::invalid_option,
              "unknown pipeline '" + name + "' (expected segment or cut)");
}

void make_atlas(const Soup& soup, const AtlasOptions& options, AtlasResult& result) {
  if (options.pipeline != Pipeline::segment && options.pipeline != Pipeline::cut)
    throw Error(
        ErrorCode::invalid_option,
        "unknown pipeline (value " + std::to_string(static_cast<int>(options.pipeline)) + ")");
  auto stage = [&](const char* name) {
    if (options.progress) options.progress(name);
  };
  const int exponent = extreme_exponent(soup);
  {
    stage("repair");
    StageTimer timer(result.seconds, "repair");
    if (exponent == 0) {
      repair(soup, result.repaired);  // in place: no copy of the mesh
    } else {
      Soup copy = soup;
      for (Vec3& p : copy.points) p = scaled(p, exponent);
      repair(copy, result.repaired);
    }
  }
  struct Unscale {  // on every return, and when a stage throws
    AtlasResult& result;
    int exponent;
    ~Unscale() {
      if (exponent != 0) unscale(result, exponent);
    }
  } unscale_on_return{result, exponent};
  Mesh& mesh = result.repaired.mesh;
  CutOptions cut_options = options.cut;
  cut_options.segment.progress = options.progress;
  if (options.pipeline == Pipeline::segment) {
    result.segmentation = segment(mesh, cut_options.segment);
    for (const auto& s : result.segmentation.seconds) result.seconds.push_back(s);
  } else {
    result.cut = cut_to_disk(mesh, cut_options);
    result.segmentation = result.cut.segmentation;
    for (const auto& s : result.cut.seconds) result.seconds.push_back(s);
  }
  if (!options.unwrap) return;
  const SplitChartsOptions split = split_options(options);  // the splits and the pack splits
  {
    stage("parameterize");
    StageTimer timer(result.seconds, "parameterize");
    // The segment pipeline splits charts after this unwrap: those it will split for their
    // distortion need not be optimized to the end.
    result.parameterization =
        parameterize(mesh, options.pipeline == Pipeline::segment
                               ? split_unwrap_options(options.parameterize, split)
                               : options.parameterize);
    double optimize = result.parameterization.optimize_seconds;
    if (options.pipeline == Pipeline::segment) {
      result.split =
          split_charts(mesh, options.parameterize, split, result.parameterization.slim_given_up);
      result.segmentation.regions = result.split.charts;
      // The counts of every unwrap; the flips and degenerate triangles of the final UVs.
      accumulate(result.parameterization, result.split.parameterization);
      result.parameterization.charts = result.split.charts;
      result.parameterization.flipped_triangles = result.split.parameterization.flipped_triangles;
      result.parameterization.degenerate_triangles =
          result.split.parameterization.degenerate_triangles;
      optimize = result.parameterization.optimize_seconds;
    } else {
      if (options.split_squeezed) {
        SqueezeOptions squeeze = options.squeeze;
        squeeze.seed = options.cut.segment.seed;
        result.squeeze = slit_squeezed_disks(mesh, options.parameterize, squeeze);
        if (result.squeeze.rounds > 0) {
          optimize += result.squeeze.parameterization.optimize_seconds;
          result.parameterization = result.squeeze.parameterization;
        }
      }
      // One disk per component cannot be split: a disk whose map overlaps itself is unwrapped
      // again without overlap; before the cone branches, so that their trials start from a
      // bijection and stay one (guarded), and after them for any that did not.
      auto fix_overlaps = [&]() {
        std::vector<int> overlapping;
        for (const ChartOverlap& o : find_chart_overlaps(mesh)) overlapping.push_back(o.region);
        if (overlapping.empty()) return;
        ParameterizeResult redo;
        result.overlap_fixes +=
            unwrap_without_overlap(mesh, options.parameterize, overlapping, redo);
        optimize += redo.optimize_seconds;
        result.parameterization.slim_guarded += redo.slim_guarded;
        add_slim_work(result.parameterization, redo);
        count_uv_triangles(mesh, result.parameterization);  // the final UVs' counts
      };
      if (std::isfinite(options.cones.seam_weight)) {
        fix_overlaps();
        result.cones = cut_to_cones(mesh, options.parameterize, options.cones);
        const ParameterizeResult& p = result.cones.parameterization;
        optimize += p.optimize_seconds;
        add_slim_work(result.parameterization, p);
        result.parameterization.fallbacks += p.fallbacks;
        if (result.cones.branches > 0) count_uv_triangles(mesh, result.parameterization);
      }
      fix_overlaps();
    }
    // Last: no zero-area UV triangle on a triangle with 3D area, in either pipeline, whatever
    // the method and the squeeze rounds left (zero_area.hpp).
    result.zero_area = split_zero_area(mesh, options.parameterize, options.cut.segment.seed);
    if (result.zero_area.rounds > 0) {
      optimize += result.zero_area.parameterization.optimize_seconds;
      result.parameterization.fallbacks += result.zero_area.parameterization.fallbacks;
      result.parameterization.fallbacks_to_mvc +=
          result.zero_area.parameterization.fallbacks_to_mvc;
      result.parameterization.fallbacks_to_tutte +=
          result.zero_area.parameterization.fallbacks_to_tutte;
      auto region = face_region(mesh);
      int charts = 0;
      for (auto f : mesh.faces()) charts = std::max(charts, region[f] + 1);
      result.parameterization.charts = static_cast<std::size_t>(charts);
      if (options.pipeline == Pipeline::segment)
        result.segmentation.regions = result.parameterization.charts;
      count_uv_triangles(mesh, result.parameterization);
    }
    result.parameterization.optimize_seconds = optimize;
  }
  // The optimization is its own stage: "parameterize" keeps the start maps, the splits and the
  // checks.
  result.seconds.back().second =
      std::max(0.0, result.seconds.back().second - result.parameterization.optimize_seconds);
  result.seconds.emplace_back("optimize", result.parameterization.optimize_seconds);
  {
    stage("pack");
    StageTimer timer(result.seconds, "pack");
    // Before the try: a bad option is the caller's error, not a reason to fall back to the grid.
    check_pack_split_options(options.pack_split);
    try {
      if (options.pipeline == Pipeline::segment && options.pack_split.target > 0.0) {
        result.packing = pack_with_splits(mesh, options.parameterize, split, options.pack,
                                          options.pack_split, result.pack_split);
        if (result.pack_split.kept > 0) {
          result.parameterization.charts += result.pack_split.kept;
          result.segmentation.regions = result.parameterization.charts;
          add_slim_work(result.parameterization, result.pack_split.parameterization);
          count_uv_triangles(mesh, result.parameterization);
        }
      } else {
        result.packing = pack(mesh, options.pack);
      }
    } catch (const Error& e) {
      if (e.code() != ErrorCode::invalid_option || options.pack.method == PackMethod::grid) throw;
      result.pack_fallback = e.what();  // e.g. too many charts for the padding: never fail on it
      result.packing = pack_grid(mesh, options.pack);
    }
  }
}

UvMesh atlas_uv_mesh(const Soup& soup, AtlasResult& result, bool reorient) {
  return make_uv_mesh(soup, result.repaired.mesh, result.repaired.first_triangle, reorient);
}

}  // namespace diskify
