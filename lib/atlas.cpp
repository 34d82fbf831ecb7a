/// \file atlas.cpp
/// The pipeline of diskify-segment and diskify-cut as one library call: each stage is timed
/// into AtlasResult::seconds, and the documented fallbacks (grid packing when the packer cannot
/// fit the charts) live here rather than in the tools.

#include "diskify/atlas.hpp"

#include <chrono>

#include "diskify/error.hpp"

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
  {
    stage("repair");
    StageTimer timer(result.seconds, "repair");
    repair(soup, result.repaired);  // in place: no copy of the mesh
  }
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
  {
    stage("parameterize");
    StageTimer timer(result.seconds, "parameterize");
    result.parameterization = parameterize(mesh, options.parameterize);
    if (options.split_squeezed) {
      SqueezeOptions squeeze = options.squeeze;
      squeeze.seed = options.cut.segment.seed;
      if (options.pipeline == Pipeline::segment) {
        result.squeeze = split_squeezed_charts(mesh, options.parameterize, squeeze);
        if (result.squeeze.rounds > 0) result.segmentation.regions = result.squeeze.charts;
      } else {
        result.squeeze = slit_squeezed_disks(mesh, options.parameterize, squeeze);
      }
      if (result.squeeze.rounds > 0) result.parameterization = result.squeeze.parameterization;
    }
  }
  {
    stage("pack");
    StageTimer timer(result.seconds, "pack");
    try {
      result.packing = pack(mesh, options.pack);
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
