#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "diskify/error.hpp"

namespace tools {

Stopwatch::Stopwatch(Seconds& out, std::string name)
    : out_(out), name_(std::move(name)), begin_(std::chrono::steady_clock::now()) {}

void Stopwatch::stop() {
  if (!running_) return;
  running_ = false;
  const auto end = std::chrono::steady_clock::now();
  out_.emplace_back(name_, std::chrono::duration<double>(end - begin_).count());
}

void run_stages(Run& run, Pipeline pipeline, const diskify::CutOptions& options, bool unwrap,
                const std::function<void(const std::string&)>& progress) {
  auto stage = [&](const char* name) {
    if (progress) progress(name);
  };
  {
    stage("repair");
    Stopwatch w(run.seconds, "repair");
    run.repaired = diskify::repair(run.soup);
  }
  diskify::CutOptions o = options;
  o.segment.progress = progress;
  if (pipeline == Pipeline::segment) {
    run.segmentation = diskify::segment(run.repaired.mesh, o.segment);
    for (auto& s : run.segmentation.seconds) run.seconds.push_back(s);
  } else {
    run.cut = diskify::cut_to_disk(run.repaired.mesh, o);
    run.segmentation = run.cut.segmentation;
    for (auto& s : run.cut.seconds) run.seconds.push_back(s);
  }
  if (!unwrap) return;
  {
    stage("parameterize");
    Stopwatch w(run.seconds, "parameterize");
    run.parameterization = diskify::parameterize_tutte(run.repaired.mesh);
  }
  {
    stage("pack");
    Stopwatch w(run.seconds, "pack");
    run.packing = diskify::pack_grid(run.repaired.mesh);
  }
}

Run run_pipeline(const std::string& input, Pipeline pipeline, const diskify::CutOptions& options,
                 const std::function<void(const std::string&)>& progress) {
  Run run;
  run.input = input;
  {
    if (progress) progress("read");
    Stopwatch w(run.seconds, "read");
    run.soup = diskify::read_soup(input);
  }
  run_stages(run, pipeline, options, true, progress);
  return run;
}

int parse_samples(const std::string& option, const std::string& value) {
  if (value == "auto") return 0;
  std::size_t used = 0;
  long n = 0;
  try {
    n = std::stol(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || n < 1 || n > 10000000)
    throw diskify::Error(diskify::ErrorCode::invalid_option,
                         option + ": expected 'auto' or a positive integer, got '" + value + "'");
  return int(n);
}

double normalized_seam_length(diskify::Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  double length = 0.0, area = 0.0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    if (region[mesh.face_handle(h)] != region[mesh.opposite_face_handle(h)])
      length += mesh.calc_edge_length(e);
  }
  for (auto f : mesh.faces()) area += mesh.calc_face_area(f);
  return area > 0.0 ? length / std::sqrt(area) : 0.0;
}

nlohmann::json region_statistics(diskify::Mesh& mesh, std::size_t regions) {
  auto region = diskify::face_region(mesh);
  std::vector<std::size_t> size(regions, 0);
  for (auto f : mesh.faces()) ++size[std::size_t(region[f])];
  nlohmann::json j;
  j["count"] = regions;
  if (regions) {
    j["faces_min"] = *std::min_element(size.begin(), size.end());
    j["faces_max"] = *std::max_element(size.begin(), size.end());
    j["faces_mean"] = double(mesh.n_faces()) / double(regions);
  }
  j["seam_length_normalized"] = normalized_seam_length(mesh);
  return j;
}

nlohmann::json repair_json(const diskify::RepairReport& r) {
  return {{"input_vertices", r.input_vertices},
          {"input_faces", r.input_faces},
          {"polygons_triangulated", r.polygons_triangulated},
          {"triangles", r.triangles},
          {"skipped_repeated_index_faces", r.skipped_repeated_index_faces},
          {"skipped_small_faces", r.skipped_small_faces},
          {"nonmanifold_edges", r.nonmanifold_edges},
          {"misoriented_edges", r.misoriented_edges},
          {"split_vertices", r.split_vertices},
          {"isolated_vertices", r.isolated_vertices},
          {"degenerate_faces", r.degenerate_faces},
          {"isolated_faces", r.isolated_faces},
          {"components", r.components}};
}

nlohmann::json seconds_json(const Seconds& s) {
  nlohmann::json j = nlohmann::json::object();
  for (auto& [name, t] : s) j[name] = t;
  return j;
}

std::string strip_extension(const std::string& path) {
  std::filesystem::path p(path);
  return (p.parent_path() / p.stem()).string();
}

std::string stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

}  // namespace tools
