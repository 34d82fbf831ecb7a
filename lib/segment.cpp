#include "diskify/segment.hpp"

#include <chrono>

#include "diskify/error.hpp"
#include "diskify/refine.hpp"
#include "diskify/topology.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {

namespace {

class StageClock {
 public:
  StageClock(std::vector<std::pair<std::string, double>>& out,
             const std::function<void(const std::string&)>& progress)
      : out_(out), progress_(progress) {}
  void start(const std::string& name) {
    stop();
    if (progress_) progress_(name);
    name_ = name;
    begin_ = std::chrono::steady_clock::now();
  }
  void stop() {
    if (name_.empty()) return;
    const auto end = std::chrono::steady_clock::now();
    out_.emplace_back(name_, std::chrono::duration<double>(end - begin_).count());
    name_.clear();
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  const std::function<void(const std::string&)>& progress_;
  std::string name_;
  std::chrono::steady_clock::time_point begin_;
};

}  // namespace

std::size_t automatic_samples(const Mesh& mesh) {
  const ComponentTopology ct = component_topology(mesh);
  std::size_t n = 0;
  for (std::size_t c = 0; c < ct.components.size(); ++c) n += 2 * (std::size_t(ct.genus(c)) + 1);
  return n;
}

SegmentResult segment(Mesh& mesh, const SegmentOptions& options, DualGraph* dual_out) {
  if (options.samples < 0)
    throw Error(ErrorCode::invalid_option, "samples must be >= 1, or 0 for automatic");
  if (!(options.small_chart >= 0.0 && options.small_chart < 1.0))
    throw Error(ErrorCode::invalid_option, "small chart fraction must be in [0, 1)");
  if (options.refine_samples < 2)
    throw Error(ErrorCode::invalid_option, "refine samples must be at least 2 (got " +
                                               std::to_string(options.refine_samples) + ")");
  if (mesh.n_faces() == 0) throw Error(ErrorCode::invalid_input, "segment: the mesh has no faces");
  SegmentResult result;
  StageClock clock(result.seconds, options.progress);

  clock.start("dual_graph");
  DualGraph dual = build_dual_graph(mesh, options.metric);

  clock.start("voronoi");
  std::vector<int> all(mesh.n_faces());
  for (std::size_t f = 0; f < all.size(); ++f) all[f] = int(f);
  std::vector<int> labels;
  FpsVoronoi voronoi(dual);
  const std::size_t samples =
      options.samples > 0 ? std::size_t(options.samples) : automatic_samples(mesh);
  const VoronoiResult vr = voronoi.partition(all, int(samples), options.seed, labels);
  result.initial_samples = std::size_t(vr.cells);
  result.voronoi_regions = std::size_t(vr.cells);

  clock.start("refine");
  if (options.refine) {
    RefineOptions refine_options;
    refine_options.samples = options.refine_samples;
    refine_options.seed = options.seed;
    const RefineResult rr = refine_to_disks(mesh, dual, labels, refine_options);
    result.refined_regions = rr.regions;
    result.refine_splits = rr.splits;
  } else {
    result.refined_regions = std::size_t(compact_labels(labels));
  }
  result.regions = result.refined_regions;

  clock.start("merge");
  if (options.merge && options.refine) {
    MergeOptions merge_options;
    merge_options.score =
        options.metric == Metric::geodesic ? MergeScore::perimeter_area : MergeScore::sharpness;
    merge_options.threshold = options.threshold;
    merge_options.small_chart = options.small_chart;
    const MergeResult mr = merge_regions(mesh, labels, merge_options);
    result.regions = mr.regions;
    result.merges = mr.merges;
    result.small_merges = mr.small_merges;
    result.threshold = mr.threshold;
  }

  clock.start("smooth");
  if (options.smooth_seams && options.refine) {
    result.smooth = smooth_seams(mesh, labels, options.smooth);
    compact_labels(labels);  // ids in order of lowest face again, as merge leaves them
  }
  clock.stop();

  auto region = face_region(mesh);
  for (auto f : mesh.faces()) region[f] = labels[f.idx()];
  if (dual_out) *dual_out = std::move(dual);
  return result;
}

}  // namespace diskify
