// diskify-bench: runs the pipeline's stages over meshes and prints per-stage seconds (median of
// several runs) and counts as CSV. A measuring tool, not a test.
#include <malloc.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "common.hpp"
#include "diskify/error.hpp"
#include "diskify/metrics.hpp"
#include "diskify/topology.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kStages[] = {"read",     "repair",       "dual_graph",  "voronoi",   "refine",
                               "merge",    "smooth",       "cut_prepare", "cut_graph", "cut",
                               "validate", "parameterize", "optimize",    "pack",      "write"};

/// Starts a new peak of this process's resident memory (Linux: freed heap is handed back, then
/// /proc/self/clear_refs resets VmHWM to the current resident size). False where unsupported.
bool reset_peak_memory() {
  malloc_trim(0);
  std::ofstream clear("/proc/self/clear_refs");
  if (!clear) return false;
  clear << "5";
  return static_cast<bool>(clear.flush());
}

/// The peak resident memory since the last reset_peak_memory(), in bytes (VmHWM); 0 if unknown.
double peak_memory_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::atof(line.c_str() + 6);
  return 0.0;
}

/// 1-to-4 midpoint subdivision of a soup (polygons fan-triangulated first): 4x the faces, same
/// shape and topology. Used to make large meshes from the shared ones for scaling runs.
diskify::Soup subdivide(const diskify::Soup& in) {
  diskify::Soup out;
  out.points = in.points;
  std::unordered_map<std::uint64_t, int> mid;
  auto midpoint = [&](int a, int b) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b));
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    out.points.push_back((out.points[a] + out.points[b]) * 0.5);
    const int id = int(out.points.size()) - 1;
    mid.emplace(key, id);
    return id;
  };
  for (std::size_t f = 0; f < in.n_faces(); ++f) {
    const int* v = in.face(f);
    for (int i = 1; i + 1 < in.degree(f); ++i) {
      const int a = v[0], b = v[i], c = v[i + 1];
      if (a == b || b == c || a == c) {  // keep repeated-index faces as they are
        out.add_face({a, b, c});
        continue;
      }
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      out.add_face({a, ab, ca});
      out.add_face({b, bc, ab});
      out.add_face({c, ca, bc});
      out.add_face({ab, bc, ca});
    }
  }
  return out;
}

/// `levels` rounds of Loop subdivision (OpenMesh's LoopT, what Debian's
/// OpenMesh-commandlineSubdivider runs): 4x the faces per level, smoothed. Needs a manifold
/// triangle mesh; throws diskify::Error naming the first face that is not one.
diskify::Soup loop_subdivide(const diskify::Soup& in, int levels) {
  diskify::Mesh mesh;
  mesh.reserve(in.n_vertices(), 3 * in.n_faces(), in.n_faces());
  for (const diskify::Vec3& p : in.points) mesh.add_vertex(p);
  std::vector<OpenMesh::VertexHandle> corners;
  for (std::size_t f = 0; f < in.n_faces(); ++f) {
    corners.clear();
    for (int i = 0; i < in.degree(f); ++i) corners.emplace_back(in.face(f)[i]);
    if (in.degree(f) != 3 || !mesh.add_face(corners).is_valid())
      throw diskify::Error(diskify::ErrorCode::invalid_input,
                           "Loop subdivision needs a manifold triangle mesh; face " +
                               std::to_string(f) + " is not one (use --subdivision midpoint)");
  }
  OpenMesh::Subdivider::Uniform::LoopT<diskify::Mesh> loop;
  loop.attach(mesh);
  loop(static_cast<std::size_t>(levels));
  loop.detach();
  diskify::Soup out;
  out.points.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) out.points.push_back(mesh.point(v));
  std::vector<int> face;
  for (auto f : mesh.faces()) {
    face.clear();
    for (auto v : mesh.fv_range(f)) face.push_back(v.idx());
    out.add_face(face);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  tools::use_huge_pages(argv);
  CLI::App app{
      "diskify-bench: run Diskify's stages over mesh files or folders and print CSV with the "
      "median wall seconds of each stage over --runs runs, plus counts and quality figures."};
  std::vector<std::string> inputs;
  std::string metric = "geodesic", samples = "auto", csv_path, pipeline = "segment", write_dir;
  std::string weight = "length";
  int runs = 5, refine_samples = 5;
  double threshold = -1.0, small_chart = diskify::SegmentOptions{}.small_chart;
  std::vector<int> levels{0};
  std::string subdivision = "midpoint";
  bool no_uv = false, no_merge = false, keep_squeezed = false;
  std::string max_distortion = "auto";
  std::string seam_weight = "none";
  bool warm_start = false;
  double give_up = diskify::SplitChartsOptions{}.give_up;
  double short_split = diskify::SplitChartsOptions{}.short_split;
  double through_seed = diskify::SplitChartsOptions{}.through_seed;
  int split_rounds = diskify::SplitChartsOptions{}.max_rounds;
  double merge_back = diskify::SplitChartsOptions{}.merge_back;
  double pack_target = diskify::PackSplitOptions{}.target;
  double pack_gain = diskify::PackSplitOptions{}.min_gain;
  int pack_splits = diskify::PackSplitOptions{}.max_splits;
  int slim_iterations = diskify::ParameterizeOptions{}.slim_iterations;
  double slim_tolerance = diskify::ParameterizeOptions{}.slim_tolerance;
  int threads = diskify::ParameterizeOptions{}.threads;
  std::string slim_proxy = diskify::to_string(diskify::ParameterizeOptions{}.slim_proxy);
  std::string slim_solver = diskify::to_string(diskify::ParameterizeOptions{}.slim_solver);
  double slim_cg_tolerance = diskify::ParameterizeOptions{}.slim_cg_tolerance;
  int slim_amg_from = diskify::ParameterizeOptions{}.slim_amg_min_vertices;
  double slim_full_proxy_from = diskify::ParameterizeOptions{}.slim_full_proxy_from;
  std::uint64_t seed = 0;
  app.add_option("INPUTS", inputs, "mesh files and/or folders (every .obj .off .ply .stl inside)")
      ->required();
  app.add_option("--runs", runs, "runs per mesh; seconds are the median")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--pipeline", pipeline,
                 "segment (disk charts, as diskify-segment) or cut (one disk per component, as "
                 "diskify-cut)")
      ->check(CLI::IsMember({"segment", "cut"}))
      ->capture_default_str();
  app.add_option("--weight", weight, "cut pipeline: boundary weight, length or sharpness")
      ->check(CLI::IsMember({"length", "sharpness"}))
      ->capture_default_str();
  std::string param = "slim", pack = "horizon", boundary = "rounded";
  app.add_option("--param", param, "unwrapping: slim, tutte, mvc, harmonic, lscm or arap")
      ->check(CLI::IsMember({"tutte", "mvc", "harmonic", "lscm", "arap", "slim"}))
      ->capture_default_str();
  app.add_option("--boundary", boundary,
                 "fixed boundary of tutte/mvc/harmonic: rounded, ellipse, circle or square")
      ->check(CLI::IsMember({"rounded", "ellipse", "circle", "square"}))
      ->capture_default_str();
  app.add_option("--pack", pack, "packing: horizon, skyline or grid")
      ->check(CLI::IsMember({"horizon", "skyline", "grid"}))
      ->capture_default_str();
  int pack_angles = diskify::PackOptions{}.angles;
  app.add_option("--pack-angles", pack_angles,
                 "skyline / horizon: rotations tried for the long charts that set the atlas's "
                 "scale, evenly in [0, 90) degrees (1: only the minimum-area rectangle's)")
      ->check(CLI::Range(1, 90))
      ->capture_default_str();
  app.add_option("--write-dir", write_dir,
                 "also write each result OBJ into this folder and time the 'write' stage");
  app.add_option("--metric", metric, "geodesic or isophotic")
      ->check(CLI::IsMember({"geodesic", "isophotic"}))
      ->capture_default_str();
  app.add_option("--samples", samples, "initial samples: auto or a positive integer")
      ->capture_default_str();
  app.add_option("--refine-samples", refine_samples, "samples per split (>= 2)")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  app.add_option("--subdivide", levels,
                 "subdivision levels to run each mesh at, e.g. 0,1,2,3 (x4 faces per level; "
                 "see --subdivision)")
      ->delimiter(',')
      ->check(CLI::Range(0, 6));
  app.add_option("--subdivision", subdivision,
                 "how --subdivide subdivides: midpoint (1-to-4, same shape; any mesh) or loop "
                 "(Loop's smoothing scheme, OpenMesh's LoopT; manifold triangle meshes only)")
      ->check(CLI::IsMember({"midpoint", "loop"}))
      ->capture_default_str();
  app.add_option("--threshold", threshold, "merge threshold (default: the metric's)");
  app.add_option("--small-chart", small_chart, "small-chart merge fraction (0 = off)")
      ->capture_default_str();
  app.add_flag("--no-uv", no_uv, "stop after segmentation (no parameterize / pack)");
  app.add_flag("--no-merge", no_merge, "skip merging");
  bool no_smooth_seams = false;
  app.add_flag("--no-smooth-seams", no_smooth_seams, "keep the zig-zag region boundaries");
  app.add_flag("--keep-squeezed", keep_squeezed,
               "do not split (segment) or slit (cut) the charts the map squeezes");
  app.add_option("--max-distortion", max_distortion,
                 "segment pipeline: distortion bound of the chart split (a number, none, or auto: "
                 "as diskify-segment, per method)")
      ->capture_default_str();
  app.add_option(
         "--seam-weight", seam_weight,
         "cut pipeline: weight of the branches to the cones (a number or none, as diskify-cut)")
      ->capture_default_str();
  app.add_option("--give-up", give_up,
                 "segment pipeline, slim: a chart that a later round may split stops optimizing "
                 "once it cannot come within this many times the distortion bound (>= 1; inf: "
                 "never)")
      ->check(CLI::Range(1.0, std::numeric_limits<double>::infinity()))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--through-seed", through_seed,
                 "segment pipeline: split a chart over the distortion bound through its most "
                 "distorted face when that leaves less than this fraction of the interior "
                 "curvature the split along its boundary leaves (0: never)")
      ->check(CLI::Range(0.0, 1e9))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--split-rounds", split_rounds,
                 "segment pipeline: rounds of chart splits and unwraps at most (0: measure only)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--merge-back", merge_back,
                 "segment pipeline: after the split rounds, charts under this fraction of the "
                 "total area join a neighbour where the union stays within the bound (0: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--pack-target", pack_target,
                 "segment pipeline: while the packing fills less than this of the square, split "
                 "the longest chart across its length and pack again (0: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--pack-gain", pack_gain,
                 "segment pipeline: a split for the packing is kept if it raises the "
                 "utilization by more than this fraction")
      ->check(CLI::Range(0.0, 10.0))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--pack-splits", pack_splits,
                 "segment pipeline: splits for the packing kept at most")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--short-split", short_split,
                 "segment pipeline: take the seeded Voronoi split of a chart instead of the split "
                 "along its boundary when its seam is shorter than this fraction of the other's "
                 "(0: never)")
      ->check(CLI::Range(0.0, 1e9))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_flag("--warm-start", warm_start,
               "slim: unwrap the pieces of a split chart from the chart's map, not from a fresh "
               "start (to measure the warm start)");
  app.add_option("--slim-iterations", slim_iterations, "slim: iterations per chart at most")
      ->capture_default_str();
  app.add_option("--slim-proxy", slim_proxy, "slim: isotropic or full (SLIM's 2n x 2n proxy)")
      ->check(CLI::IsMember({"isotropic", "full"}))
      ->capture_default_str();
  app.add_option("--slim-solver", slim_solver, "slim: auto, direct or amg")
      ->check(CLI::IsMember({"auto", "direct", "amg"}))
      ->capture_default_str();
  app.add_option("--slim-cg-tolerance", slim_cg_tolerance,
                 "slim with amg: relative residual of the conjugate gradients")
      ->check(tools::cg_tolerance_check())
      ->capture_default_str();
  app.add_option("--slim-amg-from", slim_amg_from,
                 "slim with --slim-solver auto: charts of at least this many vertices use amg")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--slim-full-proxy-from", slim_full_proxy_from,
                 "slim, isotropic proxy: a chart still this distorted after its iterations goes "
                 "on with the full proxy (inf: never)")
      ->check(CLI::Range(0.0, std::numeric_limits<double>::infinity()))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_option("--threads", threads,
                 "threads that unwrap charts at once (0 = the machine's cores)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app.add_option("--slim-tolerance", slim_tolerance, "slim: relative energy decrease to stop at")
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--csv", csv_path, "write the CSV here instead of stdout");
  std::vector<std::string> presets, methods;
  std::string table_path;
  app.add_option("--presets", presets,
                 "run these configurations (comma-separated): voronoi (plain Voronoi, charts may "
                 "not be disks), voronoi-iter (refined to disks, no merging), disks-geodesic, "
                 "disks-angle (isophotic + sharpness), cut-geodesic (length weight), cut-angle "
                 "(isophotic + sharpness); default: the single configuration the other options "
                 "give")
      ->delimiter(',')
      ->check(CLI::IsMember({"voronoi", "voronoi-iter", "disks-geodesic", "disks-angle",
                             "cut-geodesic", "cut-angle"}));
  app.add_option("--methods", methods, "parameterization methods to run each preset with")
      ->delimiter(',')
      ->check(CLI::IsMember({"tutte", "mvc", "harmonic", "lscm", "arap", "slim"}));
  app.add_option(
      "--table", table_path,
      "write a Markdown table in the layout of the paper's Tables 1 and 2 (rows: method x "
      "segmentation; averages over non-failed meshes, failure rate over all), plus the "
      "same restricted to the inputs that are not disks");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    tools::AtlasOptions base_atlas;
    base_atlas.parameterize.method = diskify::parse_param_method(param);
    base_atlas.parameterize.boundary = diskify::parse_boundary_shape(boundary);
    base_atlas.pack.method = diskify::parse_pack_method(pack);
    base_atlas.split_squeezed = !keep_squeezed;
    base_atlas.parameterize.slim_iterations = slim_iterations;
    base_atlas.parameterize.slim_tolerance = slim_tolerance;
    base_atlas.parameterize.threads = threads;
    base_atlas.pack.threads = threads;
    base_atlas.pack.angles = pack_angles;
    base_atlas.parameterize.slim_proxy = diskify::parse_slim_proxy(slim_proxy);
    base_atlas.parameterize.slim_solver = diskify::parse_slim_solver(slim_solver);
    base_atlas.parameterize.slim_cg_tolerance = slim_cg_tolerance;
    base_atlas.parameterize.slim_amg_min_vertices = slim_amg_from;
    base_atlas.parameterize.slim_full_proxy_from = slim_full_proxy_from;
    base_atlas.split.max_distortion =
        tools::parse_max_distortion(max_distortion, base_atlas.parameterize.method);
    base_atlas.split.warm_start = warm_start;
    base_atlas.split.give_up = give_up;
    base_atlas.split.short_split = short_split;
    base_atlas.split.through_seed = through_seed;
    base_atlas.split.max_rounds = split_rounds;
    base_atlas.split.merge_back = merge_back;
    base_atlas.pack_split.target = pack_target;
    base_atlas.pack_split.min_gain = pack_gain;
    base_atlas.pack_split.max_splits = pack_splits;
    base_atlas.cones.seam_weight = tools::parse_seam_weight(seam_weight);
    diskify::CutOptions base;
    base.graph.weight = diskify::parse_boundary_weight(weight);
    const tools::Pipeline base_mode =
        pipeline == "cut" ? tools::Pipeline::cut : tools::Pipeline::segment;
    diskify::SegmentOptions& o = base.segment;
    o.metric = diskify::parse_metric(metric);
    o.samples = tools::parse_samples("--samples", samples);
    o.refine_samples = refine_samples;
    o.merge = !no_merge;
    o.smooth_seams = !no_smooth_seams;
    o.threshold = threshold;
    o.small_chart = small_chart;
    o.seed = seed;
    const auto files = tools::collect_mesh_files(inputs);
    if (files.empty()) throw diskify::Error(diskify::ErrorCode::io, "no mesh files found");

    std::ostringstream csv;
    csv << "preset,method,mesh,subdivide,input_faces,triangles,samples,voronoi_regions,refined_"
           "regions,"
           "regions,seam_length,cut_length,charts,utilization,flipped,degenerate,area_discrepancy,"
           "angle_discrepancy,flipped_fraction,overlap,eval_failed,over_bound";
    for (const char* s : kStages) csv << "," << s;
    csv << ",total,peak_mb,bytes_per_triangle,status\n";
    std::size_t ok = 0;
    double seam_sum = 0.0, chart_sum = 0.0, cut_sum = 0.0, uv_chart_sum = 0.0;
    struct Config {
      std::string preset, method;
      tools::Pipeline mode;
      diskify::CutOptions options;
      tools::AtlasOptions atlas;
    };
    std::vector<Config> configs;
    if (presets.empty()) presets.push_back("");
    if (methods.empty()) methods.push_back(param);
    for (const auto& pr : presets)
      for (const auto& me : methods) {
        Config c{pr.empty() ? "custom" : pr, me, base_mode, base, base_atlas};
        c.atlas.parameterize.method = diskify::parse_param_method(me);
        c.atlas.split.max_distortion =
            tools::parse_max_distortion(max_distortion, c.atlas.parameterize.method);
        c.atlas.cones.seam_weight = tools::parse_seam_weight(seam_weight);
        if (pr == "voronoi" || pr == "voronoi-iter") {
          // The baselines stay the paper's: no squeezed, distorted or overlapping chart splits.
          c.mode = tools::Pipeline::segment;
          c.options.segment.refine = pr == "voronoi-iter";
          c.options.segment.merge = false;
          c.atlas.split_squeezed = false;
          c.atlas.split.split_overlaps = false;
          c.atlas.split.max_distortion = std::numeric_limits<double>::infinity();
        } else if (pr == "disks-geodesic" || pr == "disks-angle") {
          c.mode = tools::Pipeline::segment;
          c.options.segment.metric =
              pr == "disks-angle" ? diskify::Metric::isophotic : diskify::Metric::geodesic;
        } else if (pr == "cut-geodesic" || pr == "cut-angle") {
          c.mode = tools::Pipeline::cut;
          const bool angle = pr == "cut-angle";
          c.options.segment.metric = angle ? diskify::Metric::isophotic : diskify::Metric::geodesic;
          c.options.graph.weight =
              angle ? diskify::BoundaryWeight::sharpness : diskify::BoundaryWeight::length;
        }
        configs.push_back(c);
      }
    // Per configuration: sums over non-failed meshes, and counts; [0] all inputs, [1] non-disks.
    struct Sums {
      std::size_t total = 0, failed = 0;
      double area = 0, angle = 0, flipped = 0, cut = 0;
    };
    std::vector<std::array<Sums, 2>> sums(configs.size());
    std::map<std::string, bool> input_is_disk;
    for (std::size_t ci = 0; ci < configs.size(); ++ci)
      for (const auto& file : files) {
        const Config& config = configs[ci];
        const tools::Pipeline mode = config.mode;
        const diskify::CutOptions& co = config.options;
        const tools::AtlasOptions& atlas = config.atlas;
        for (int level : levels) {
          std::map<std::string, std::vector<double>> times;
          tools::Run last;
          std::string status = "ok";
          const bool measured_memory = reset_peak_memory();
          double peak = 0.0;
          try {
            for (int r = 0; r < runs; ++r) {
              tools::Run run;
              run.input = file;
              {
                tools::Stopwatch w(run.seconds, "read");
                run.soup = diskify::read_soup(file);
              }
              if (subdivision == "loop" && level > 0)
                run.soup = loop_subdivide(run.soup, level);
              else
                for (int l = 0; l < level; ++l) run.soup = subdivide(run.soup);
              tools::run_stages(run, mode, co, atlas, !no_uv, {});
              if (!write_dir.empty() && !no_uv) {
                tools::Stopwatch w(run.seconds, "write");
                diskify::write_uv_obj((fs::path(write_dir) / fs::path(file).filename()).string() +
                                          ".x" + std::to_string(level) + ".obj",
                                      run.soup, run.repaired.mesh, run.repaired.first_triangle);
              }
              for (auto& [name, t] : run.seconds) times[name].push_back(t);
              if (r + 1 == runs) {
                if (measured_memory) peak = peak_memory_bytes();
                last = std::move(run);
              }
            }
          } catch (const std::exception& e) {
            status = std::string("error: ") + e.what();
            std::replace(status.begin(), status.end(), ',', ';');
            std::replace(status.begin(), status.end(), '\n', ' ');
          }
          const auto& s = last.segmentation;
          const bool ok_run = status == "ok";
          // Segment: length of the region boundaries; cut: length of the cut network. Both divided
          // by sqrt(area).
          double seam = 0.0;
          if (ok_run)
            seam = mode == tools::Pipeline::segment
                       ? tools::normalized_seam_length(last.repaired.mesh)
                       : last.cut.graph.cut_length / std::sqrt(std::max(last.cut.area, 1e-300));
          double cut_length = 0.0;
          std::size_t charts = 0;
          diskify::Metrics metrics;
          if (ok_run && !no_uv) {
            const diskify::UvMesh uvm =
                diskify::make_uv_mesh(last.soup, last.repaired.mesh, last.repaired.first_triangle);
            cut_length = diskify::benchmark_cut_length(uvm);
            charts = diskify::count_charts(uvm);
            metrics = diskify::evaluate(last.soup, uvm);
          }
          csv << config.preset << "," << config.method << "," << fs::path(file).filename().string()
              << "," << level << "," << last.soup.n_faces() << "," << last.repaired.mesh.n_faces()
              << "," << s.initial_samples << "," << s.voronoi_regions << "," << s.refined_regions
              << "," << s.regions << "," << seam << "," << cut_length << "," << charts << ","
              << last.packing.utilization << "," << last.parameterization.flipped_triangles << ","
              << last.parameterization.degenerate_triangles << "," << metrics.area_discrepancy
              << "," << metrics.angle_discrepancy << "," << metrics.flipped << ","
              << metrics.overlap << "," << (metrics.failed ? 1 : 0) << ","
              << last.split.remaining_distorted;
          double total = 0.0;
          for (const char* st : kStages) {
            const double m = median(times[st]);
            total += m;
            csv << "," << m;
          }
          csv << "," << total << ",";
          if (peak > 0.0)
            csv << peak / (1024.0 * 1024.0) << ","
                << peak / double(std::max<std::size_t>(1, last.repaired.mesh.n_faces()));
          else
            csv << ",";
          csv << "," << status << "\n";
          if (status == "ok") {
            ++ok;
            seam_sum += seam;
            chart_sum += double(s.regions);
            cut_sum += cut_length;
            uv_chart_sum += double(charts);
          }
          // Tables: the input's own topology decides the non-disk subset.
          if (!input_is_disk.count(file)) {
            bool disk = false;
            try {
              const diskify::RepairResult rr = diskify::repair(diskify::read_soup(file));
              disk = diskify::topology(rr.mesh).is_disk();
            } catch (const std::exception&) {
            }
            input_is_disk[file] = disk;
          }
          const bool failed = !ok_run || metrics.failed;
          for (int subset = 0; subset < 2; ++subset) {
            if (subset == 1 && input_is_disk[file]) continue;
            Sums& t = sums[ci][std::size_t(subset)];
            ++t.total;
            if (failed) {
              ++t.failed;
              continue;
            }
            t.area += metrics.area_discrepancy;
            t.angle += metrics.angle_discrepancy;
            t.flipped += metrics.flipped;
            t.cut += metrics.cut_length;
          }
          std::fprintf(stderr, "[diskify-bench] %s %s %s x%d: %s\n", config.preset.c_str(),
                       config.method.c_str(), file.c_str(), level, status.c_str());
        }
      }
    if (!table_path.empty()) {
      std::ostringstream md;
      const char* titles[2] = {"All inputs", "Inputs that are not disks"};
      for (int subset = 0; subset < 2; ++subset) {
        md << "### " << titles[subset] << "\n\n"
           << "| method | segmentation | area dist. | angle dist. | flipped | cut length | "
              "failure rate | meshes |\n|---|---|---|---|---|---|---|---|\n";
        for (std::size_t ci = 0; ci < configs.size(); ++ci) {
          const Sums& t = sums[ci][std::size_t(subset)];
          const double n = double(t.total - t.failed);
          char line[512];
          if (n > 0)
            std::snprintf(line, sizeof line,
                          "| %s | %s | %.2f | %.2f | %.2f%% | %.2f | %.1f%% | %zu |\n",
                          configs[ci].method.c_str(), configs[ci].preset.c_str(), t.area / n,
                          t.angle / n, 100.0 * t.flipped / n, t.cut / n,
                          t.total ? 100.0 * double(t.failed) / double(t.total) : 0.0, t.total);
          else
            std::snprintf(line, sizeof line, "| %s | %s | - | - | - | - | %.1f%% | %zu |\n",
                          configs[ci].method.c_str(), configs[ci].preset.c_str(),
                          t.total ? 100.0 : 0.0, t.total);
          md << line;
        }
        md << "\n";
      }
      diskify::write_file_atomically(table_path, [&](std::ostream& out) { out << md.str(); });
    }
    if (csv_path.empty()) {
      std::cout << csv.str();
    } else {
      diskify::write_file_atomically(csv_path, [&](std::ostream& out) { out << csv.str(); });
    }
    const std::size_t total_runs = configs.size() * files.size() * levels.size();
    const double n_ok = ok ? double(ok) : 1.0;
    std::fprintf(stderr,
                 "[diskify-bench] %zu/%zu ok; means over ok runs: seam length %.3f, regions %.2f",
                 ok, total_runs, seam_sum / n_ok, chart_sum / n_ok);
    if (!no_uv)
      std::fprintf(stderr, ", benchmark cut length %.3f, UV charts %.2f", cut_sum / n_ok,
                   uv_chart_sum / n_ok);
    std::fprintf(stderr, "\n");
    // Failed runs are results (recorded in the CSV with their error); the exit status is 0.
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "diskify-bench: error: %s\n", e.what());
    return 1;
  }
}
