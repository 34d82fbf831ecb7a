#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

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

void run_stages(Run& run, Pipeline pipeline, const diskify::CutOptions& options,
                const AtlasOptions& atlas, bool unwrap,
                const std::function<void(const std::string&)>& progress) {
  AtlasOptions o = atlas;
  o.pipeline = pipeline;
  o.cut = options;
  o.unwrap = unwrap;
  o.progress = progress;
  diskify::make_atlas(run.soup, o, run);
}

Run run_pipeline(const std::string& input, Pipeline pipeline, const diskify::CutOptions& options,
                 const AtlasOptions& atlas,
                 const std::function<void(const std::string&)>& progress) {
  Run run;
  run.input = input;
  {
    if (progress) progress("read");
    Stopwatch w(run.seconds, "read");
    run.soup = diskify::read_soup(input);
  }
  run_stages(run, pipeline, options, atlas, true, progress);
  return run;
}

CLI::Validator cg_tolerance_check() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(in, &used);
          if (used == in.size() && v > 0.0 && v <= 0.5) return {};
        } catch (const std::exception&) {
        }
        return "must be a number in (0, 0.5], got '" + in + "'";
      },
      "(0, 0.5]");
}

CLI::Validator not_nan_check() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        try {
          if (std::isnan(std::stod(in))) return "NaN is not in range, got '" + in + "'";
        } catch (const std::exception&) {
        }
        return {};
      },
      "");
}

void add_common_options(CLI::App& app, CommonArgs& a, const std::string& default_output) {
  app.add_option("INPUT", a.input, "input mesh (.obj .off .ply .stl)")->required();
  app.add_option("-o,--output", a.output,
                 "output mesh; the extension picks the format: .obj (the input's v/f plus vt), "
                 ".gltf / .glb (glTF 2.0, vertices split at seams, TEXCOORD_0, _CHART_ID) or .ply "
                 "(per-vertex s/t and a chart id per face); default: " +
                     default_output);
  app.add_option("--metric", a.metric,
                 "distance on the dual graph: geodesic (eq. 5; merge by perimeter/area) or "
                 "isophotic (eq. 6; merge by sharpness)")
      ->check(CLI::IsMember({"geodesic", "isophotic"}))
      ->capture_default_str();
  app.add_option("--samples", a.samples,
                 "initial farthest-point samples: a positive integer, or auto = 2(g+1) per "
                 "component of genus g")
      ->capture_default_str();
  app.add_option("--refine-samples", a.refine_samples,
                 "samples per split of a non-disk region (Algorithm 1), at least 2")
      ->capture_default_str();
  app.add_option("--threshold", a.threshold,
                 "merge while the best score >= EPS; default: eps_5 = 0.7624 (geodesic) or "
                 "0.01 (isophotic)");
  app.add_option("--small-chart", a.small_chart,
                 "after merging, charts below this fraction of their component's area merge into "
                 "their best neighbour when the union is a disk; 0 = the paper's merge only")
      ->check(CLI::Range(0.0, 0.999))
      ->check(not_nan_check())
      ->capture_default_str();
  app.add_flag("--no-merge", a.no_merge, "skip region merging (Algorithm 2)");
  app.add_flag("--no-smooth-seams", a.no_smooth_seams,
               "keep the zig-zag region boundaries of the Voronoi cells (by default each boundary "
               "between two junctions becomes a shorter edge path where both regions stay disks "
               "with the same neighbours)");
  app.add_flag("--keep-squeezed", a.keep_squeezed,
               "keep charts whose map squeezes part of them to almost no UV area (by default "
               "diskify-segment splits them, diskify-cut cuts a slit into them, and both "
               "unwrap again)");
  app.add_option("--max-distortion", a.max_distortion,
                 "diskify-segment: split a chart whose distortion (symmetric Dirichlet energy per "
                 "unit area at its best scale, minus 4; 0 = isometric) exceeds D, and unwrap "
                 "the pieces again; a number >= 0, none, or auto (" +
                     std::to_string(kDefaultMaxDistortion).substr(0, 4) +
                     " for slim, none for the other methods)")
      ->capture_default_str();
  app.add_option("--slim-iterations", a.slim_iterations,
                 "slim: at most this many iterations per chart")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--slim-proxy", a.slim_proxy,
                 "slim: the quadratic proxy each iteration solves: isotropic (one reweighted "
                 "Laplacian for u and v, the default) or full (SLIM's 2n x 2n anisotropic proxy, "
                 "several times slower)")
      ->check(CLI::IsMember({"isotropic", "full"}))
      ->capture_default_str();
  app.add_option("--slim-solver", a.slim_solver,
                 "slim: how the isotropic proxy is solved: auto (amg for charts of " +
                     std::to_string(diskify::ParameterizeOptions{}.slim_amg_min_vertices) +
                     " vertices or more, direct below), direct (a sparse factorization per "
                     "iteration) or amg (conjugate gradients preconditioned by algebraic "
                     "multigrid, near-linear in the chart's size)")
      ->check(CLI::IsMember({"auto", "direct", "amg"}))
      ->capture_default_str();
  app.add_option("--slim-cg-tolerance", a.slim_cg_tolerance,
                 "slim with amg: conjugate gradients stop at this residual relative to the "
                 "right-hand side")
      ->check(cg_tolerance_check())
      ->capture_default_str();
  app.add_option("--threads", a.threads,
                 "threads that unwrap charts at once, and pack (0 = the machine's cores); the "
                 "output is byte-identical for every count")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app.add_option("--slim-tolerance", a.slim_tolerance,
                 "slim: stop when an iteration lowers the energy by less than this fraction")
      ->check(CLI::Range(0.0, 1.0))
      ->check(not_nan_check())
      ->capture_default_str();
  app.add_option("--seed", a.seed, "random seed; the same seed gives byte-identical outputs")
      ->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "print nothing but errors");
  app.add_option("--report", a.report, "JSON report path (default: next to the output, .json)");
  app.add_option("--param", a.param,
                 "unwrapping per disk: slim (symmetric Dirichlet minimized with a free boundary "
                 "from mvc, never flips; the default), tutte, mvc (mean value), harmonic "
                 "(cotangent; a chart it flips is redone with mvc), lscm (free boundary), arap "
                 "(from mvc, flip-safe)")
      ->check(CLI::IsMember({"tutte", "mvc", "harmonic", "lscm", "arap", "slim"}))
      ->capture_default_str();
  app.add_option("--boundary", a.boundary,
                 "fixed boundary of tutte/mvc/harmonic: rounded (a rounded rectangle fitted to "
                 "the chart's length and width, packs tightest), ellipse (fitted the same way), "
                 "circle, or square (triangles with all corners on one side collapse); arap "
                 "starts from the ellipse for rounded and ellipse, else from the circle")
      ->check(CLI::IsMember({"rounded", "ellipse", "circle", "square"}))
      ->capture_default_str();
  app.add_option("--pack", a.pack,
                 "chart placement: horizon (outline packing, one texel density), skyline "
                 "(rectangles, one texel density) or grid (the paper's)")
      ->check(CLI::IsMember({"horizon", "skyline", "grid"}))
      ->capture_default_str();
  app.add_option("--resolution", a.resolution, "texture side in pixels that --padding refers to")
      ->check(CLI::Range(1, 32768))
      ->capture_default_str();
  app.add_option("--padding", a.padding, "gap between charts in pixels at --resolution")
      ->check(CLI::Range(0.0, 1024.0))
      ->check(not_nan_check())
      ->capture_default_str();
  app.add_option("--pack-angles", a.pack_angles,
                 "horizon / skyline: rotations tried for the long charts that set the atlas's "
                 "scale, evenly in [0, 90) degrees (1: only the minimum-area rectangle's)")
      ->check(CLI::Range(1, 90))
      ->capture_default_str();
  app.add_option("--pack-target", a.pack_target,
                 "diskify-segment: while the packing fills less than this fraction of the "
                 "square, split the longest chart across its length (into two disks within "
                 "--max-distortion) and pack again; a split is kept if it raises the "
                 "utilization by more than 2%, at most 4 (0: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->check(not_nan_check())
      ->capture_default_str();
  app.add_option("--layout", a.layout, "also draw the UV layout to FILE.svg or FILE.png");
  app.add_option("--render", a.render,
                 "also render the mesh in 3D colored by chart (the segmentation picture) to "
                 "FILE.png");
  app.add_option("--checker", a.checker,
                 "also render the mesh in 3D with a 16x16 checkerboard texture over the UV "
                 "square (shows the unwrapping's stretch) to FILE.png");
  app.add_option("--picture-size", a.picture_size,
                 "side in pixels of the --layout, --render and --checker pictures")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  app.add_option("--azimuth", a.azimuth,
                 "view of --render/--checker: degrees about the vertical +y axis (0 = looking "
                 "along -z)")
      ->capture_default_str();
  app.add_option("--elevation", a.elevation,
                 "view of --render/--checker: degrees above the horizontal, -90..90")
      ->check(CLI::Range(-90.0, 90.0))
      ->check(not_nan_check())
      ->capture_default_str();
  app.add_flag("--reorient", a.reorient,
               "write the faces repair reoriented (a triangle soup with mixed winding) in their "
               "new, consistent winding (v0, v2, v1) instead of the file's corner order");
  app.add_flag("--metrics", a.metrics,
               "also score the result with diskify-eval's metrics (report field \"metrics\")");
}

double default_max_distortion(diskify::ParamMethod method) {
  return method == diskify::ParamMethod::slim ? kDefaultMaxDistortion
                                              : std::numeric_limits<double>::infinity();
}

namespace {

/// A number >= 0, "none" (+inf) or "auto" (`automatic`); `option` names the flag in errors.
double parse_bound(const std::string& value, double automatic, const char* option) {
  if (value == "auto") return automatic;
  if (value == "none") return std::numeric_limits<double>::infinity();
  std::size_t used = 0;
  double d = -1.0;
  try {
    d = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !(d >= 0.0) || !std::isfinite(d))
    throw diskify::Error(
        diskify::ErrorCode::invalid_option,
        std::string(option) + ": expected a number >= 0, 'none' or 'auto', got '" + value + "'");
  return d;
}

}  // namespace

double parse_max_distortion(const std::string& value, diskify::ParamMethod method) {
  return parse_bound(value, default_max_distortion(method), "--max-distortion");
}

double parse_seam_weight(const std::string& value) {
  return parse_bound(value, std::numeric_limits<double>::infinity(), "--seam-weight");
}

void add_cut_options(CLI::App& app, CutArgs& c) {
  app.add_option("--weight", c.weight,
                 "boundary weight of the spanning tree: length (short cut) or sharpness (cut "
                 "along sharp features)")
      ->check(CLI::IsMember({"length", "sharpness"}))
      ->capture_default_str();
  app.add_flag("--no-prune", c.no_prune, "keep dangling branches of the cut (longer cut)");
}

void add_cone_options(CLI::App& app, CommonArgs& a) {
  app.add_option("--seam-weight", a.seam_weight,
                 "after the first map, add cut branches from the disk's boundary to the vertex "
                 "it distorts most, each kept only if it lowers the map's distortion energy by "
                 "more than LAMBDA x its length (lengths over the square root of the mesh's "
                 "area); a number >= 0, or none (no branches: the default, which measured best "
                 "on the shared meshes, BENCHMARKS.md)")
      ->capture_default_str();
}

diskify::CutOptions cut_options(const CommonArgs& a, const CutArgs& c) {
  diskify::CutOptions o;
  o.segment = segment_options(a);
  o.graph.weight = diskify::parse_boundary_weight(c.weight);
  o.graph.prune = !c.no_prune;
  return o;
}

AtlasOptions atlas_options(const CommonArgs& a) {
  AtlasOptions o;
  o.parameterize.method = diskify::parse_param_method(a.param);
  o.parameterize.slim_iterations = a.slim_iterations;
  o.parameterize.slim_proxy = diskify::parse_slim_proxy(a.slim_proxy);
  o.parameterize.slim_solver = diskify::parse_slim_solver(a.slim_solver);
  o.parameterize.slim_cg_tolerance = a.slim_cg_tolerance;
  o.parameterize.slim_tolerance = a.slim_tolerance;
  o.parameterize.threads = a.threads;
  o.split.max_distortion = parse_max_distortion(a.max_distortion, o.parameterize.method);
  o.cones.seam_weight = parse_seam_weight(a.seam_weight);
  o.parameterize.boundary = diskify::parse_boundary_shape(a.boundary);
  o.split_squeezed = !a.keep_squeezed;
  o.pack.method = diskify::parse_pack_method(a.pack);
  o.pack.resolution = a.resolution;
  o.pack.padding = a.padding;
  o.pack.angles = a.pack_angles;
  o.pack.threads = a.threads;
  o.pack_split.target = a.pack_target;
  return o;
}

void ensure_parent_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec)
    throw diskify::Error(diskify::ErrorCode::io, path + ": cannot create the folder '" +
                                                     parent.string() + "' (" + ec.message() + ")");
}

diskify::UvMesh write_outputs(Run& run, const CommonArgs& a, const std::string& output) {
  ensure_parent_folder(output);
  if (!a.report.empty()) ensure_parent_folder(a.report);
  for (const std::string* p : {&a.layout, &a.render, &a.checker})
    if (!p->empty()) ensure_parent_folder(*p);
  diskify::UvMesh uv =
      diskify::make_uv_mesh(run.soup, run.repaired.mesh, run.repaired.first_triangle, a.reorient);
  diskify::write_result(output, uv);
  write_pictures(uv, a);
  return uv;
}

void write_pictures(const diskify::UvMesh& uv, const CommonArgs& a) {
  for (const std::string* p : {&a.layout, &a.render, &a.checker})
    if (!p->empty()) ensure_parent_folder(*p);
  if (!a.layout.empty()) {
    diskify::LayoutOptions o;
    o.size = a.picture_size;
    diskify::write_uv_layout(a.layout, uv, o);
  }
  diskify::RenderOptions view;
  view.size = a.picture_size;
  view.azimuth = a.azimuth;
  view.elevation = a.elevation;
  if (!a.render.empty()) {
    view.mode = diskify::RenderMode::regions;
    diskify::write_render(a.render, uv, view);
  }
  if (!a.checker.empty()) {
    view.mode = diskify::RenderMode::checker;
    diskify::write_render(a.checker, uv, view);
  }
}

diskify::UvMesh write_segment_files(Run& run, const CommonArgs& a, const std::string& output) {
  const std::string base = strip_extension(output);
  diskify::Mesh& mesh = run.repaired.mesh;
  diskify::UvMesh uv = write_outputs(run, a, output);
  diskify::write_region_ids(base + ".regions.txt", run.soup, mesh, run.repaired.first_triangle);
  diskify::write_region_ply(base + ".regions.ply", run.soup, mesh, run.repaired.first_triangle);
  return uv;
}

diskify::UvMesh write_cut_files(Run& run, const CommonArgs& a, const std::string& output) {
  diskify::UvMesh uv = write_outputs(run, a, output);
  diskify::write_cut_polylines(strip_extension(output) + ".cut.obj", run.soup, run.repaired.mesh);
  return uv;
}

nlohmann::json smooth_json(const diskify::SmoothSeamsResult& s) {
  return {{"segments", s.segments},         {"loops", s.loops},
          {"straightened", s.straightened}, {"replacements", s.replacements},
          {"rejected", s.rejected},         {"passes", s.passes},
          {"faces_moved", s.faces_moved},   {"length_before", s.length_before},
          {"length_after", s.length_after}, {"reverted", s.reverted}};
}

nlohmann::json segment_report(Run& run, const CommonArgs& a, const std::string& output,
                              const diskify::UvMesh& uv) {
  const diskify::SegmentOptions o = segment_options(a);
  const std::string base = strip_extension(output);
  diskify::Mesh& mesh = run.repaired.mesh;
  const auto& s = run.segmentation;
  nlohmann::json j;
  j["tool"] = "diskify-segment";
  j["input"] = a.input;
  j["outputs"] = nlohmann::json::object();
  if (!output.empty())
    j["outputs"] = {{"obj", output},
                    {"region_ids", base + ".regions.txt"},
                    {"region_ply", base + ".regions.ply"}};
  j["options"] = {{"metric", a.metric},
                  {"samples", o.samples},
                  {"refine_samples", o.refine_samples},
                  {"threshold", s.threshold},
                  {"merge", o.merge},
                  {"small_chart", o.small_chart},
                  {"smooth_seams", o.smooth_seams},
                  {"seed", o.seed}};
  j["repair"] = repair_json(run.repaired.report);
  j["mesh"] = {{"vertices", mesh.n_vertices()}, {"faces", mesh.n_faces()}};
  j["segmentation"] = {{"initial_samples", s.initial_samples},
                       {"voronoi_regions", s.voronoi_regions},
                       {"refined_regions", s.refined_regions},
                       {"refine_splits", s.refine_splits},
                       {"merges", s.merges},
                       {"small_chart_merges", s.small_merges},
                       {"regions", s.regions}};
  j["smooth"] = smooth_json(s.smooth);
  j["regions"] = region_statistics(mesh, s.regions);
  j.update(atlas_json(run, a));
  add_common_report(j, run, a, uv);
  j["seconds"] = seconds_json(run.seconds);
  return j;
}

nlohmann::json cut_report(Run& run, const CommonArgs& a, const CutArgs& cut_args,
                          const std::string& output, const diskify::UvMesh& uv) {
  const diskify::CutOptions o = cut_options(a, cut_args);
  diskify::Mesh& mesh = run.repaired.mesh;
  const auto& c = run.cut;
  const double sqrt_area = c.area > 0.0 ? std::sqrt(c.area) : 1.0;
  nlohmann::json j;
  j["tool"] = "diskify-cut";
  j["input"] = a.input;
  j["outputs"] = nlohmann::json::object();
  if (!output.empty())
    j["outputs"] = {{"obj", output}, {"cut_polylines", strip_extension(output) + ".cut.obj"}};
  j["options"] = {{"metric", a.metric},
                  {"weight", cut_args.weight},
                  {"samples", o.segment.samples},
                  {"refine_samples", o.segment.refine_samples},
                  {"threshold", c.segmentation.threshold},
                  {"merge", o.segment.merge},
                  {"smooth_seams", o.segment.smooth_seams},
                  {"prune", o.graph.prune},
                  {"seed", o.segment.seed}};
  j["repair"] = repair_json(run.repaired.report);
  j["mesh"] = {{"vertices_after_cut", mesh.n_vertices()}, {"faces", mesh.n_faces()}};
  j["segmentation"] = {{"regions", c.segmentation.regions},
                       {"refined_regions", c.segmentation.refined_regions},
                       {"extra_splits", c.extra_splits},
                       {"regions_used", c.graph.regions}};
  j["smooth"] = smooth_json(c.segmentation.smooth);
  j["cut"] = {{"segments", c.graph.segments.size()},
              {"tree_segments", c.graph.tree_segments},
              {"cut_segments", c.graph.cut_segments},
              {"pruned_edges", c.graph.pruned_edges},
              {"cut_edges", c.cut.cut_edges},
              {"new_vertices", c.cut.new_vertices},
              {"cut_length", c.graph.cut_length},
              {"cut_length_normalized", c.graph.cut_length / sqrt_area},
              {"disks", c.components}};
  const auto& cones = run.cones;
  const double lambda = parse_seam_weight(a.seam_weight);
  j["cones"] = {{"seam_weight", std::isfinite(lambda) ? nlohmann::json(lambda) : "none"},
                {"tried", cones.tried},
                {"branches", cones.branches},
                {"rejected_overlaps", cones.rejected_overlaps},
                {"branch_edges", cones.branch_edges},
                {"branch_length_normalized", cones.branch_length},
                {"energy_before", cones.energy_before},
                {"energy_after", cones.energy_after}};
  j.update(atlas_json(run, a));
  add_common_report(j, run, a, uv);
  j["seconds"] = seconds_json(run.seconds);
  return j;
}

namespace {
/// The glibc tunable that makes malloc ask for transparent huge pages.
constexpr const char* kHugePagesTunable = "glibc.malloc.hugetlb=1";
}  // namespace

void use_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
  const char* wanted = std::getenv("DISKIFY_HUGE_PAGES");
  if (wanted && std::strcmp(wanted, "0") == 0) return;
  if (std::getenv("GLIBC_TUNABLES")) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && (std::strstr(preload, "valgrind") || std::strstr(preload, "vgpreload"))) return;
  if (::setenv("GLIBC_TUNABLES", kHugePagesTunable, 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  ::unsetenv("GLIBC_TUNABLES");  // not re-executed: run as is
#else
  (void)argv;
#endif
}

bool huge_pages_enabled() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables && std::strstr(tunables, kHugePagesTunable) != nullptr;
}

void add_common_report(nlohmann::json& report, Run& run, const CommonArgs& a,
                       const diskify::UvMesh& uv) {
  report["huge_pages"] = huge_pages_enabled();
  if (!a.layout.empty()) report["outputs"]["layout"] = a.layout;
  if (!a.render.empty()) report["outputs"]["render"] = a.render;
  if (!a.checker.empty()) report["outputs"]["checker"] = a.checker;
  if (a.metrics) {
    Stopwatch w(run.seconds, "evaluate");
    report["metrics"] = metrics_json(diskify::evaluate(run.soup, uv));
  }
}

nlohmann::json atlas_json(const Run& run, const CommonArgs& a) {
  const auto& p = run.parameterization;
  nlohmann::json j;
  j["parameterization"] = {{"method", a.param},
                           {"boundary", a.boundary},
                           {"charts", p.charts},
                           {"flipped_triangles", p.flipped_triangles},
                           {"degenerate_triangles", p.degenerate_triangles},
                           {"fallbacks", p.fallbacks},
                           {"fallbacks_to_mvc", p.fallbacks_to_mvc},
                           {"fallbacks_to_tutte", p.fallbacks_to_tutte},
                           {"overlap_fixes", run.overlap_fixes}};
  if (p.slim_iterations > 0 || p.slim_skipped > 0)
    j["parameterization"]["slim"] = {
        {"iterations", p.slim_iterations},         {"halvings", p.slim_halvings},
        {"factorizations", p.slim_factorizations}, {"skipped", p.slim_skipped},
        {"energy_start", p.slim_energy_start},     {"energy_end", p.slim_energy_end},
        {"amg_charts", p.slim_amg_charts},         {"cg_iterations", p.slim_cg_iterations},
        {"amg_fallbacks", p.slim_amg_fallbacks},   {"full_proxy", p.slim_full_proxy}};
  const auto& sp = run.split;
  auto finite = [](double x) -> nlohmann::json {
    if (std::isinf(x)) return "inf";
    return x;
  };
  j["split"] = {{"max_distortion", finite(parse_max_distortion(
                                       a.max_distortion, diskify::parse_param_method(a.param)))},
                {"rounds", sp.rounds},
                {"distortion_splits", sp.distortion_splits},
                {"overlap_splits", sp.overlap_splits},
                {"squeeze_splits", sp.squeeze_splits},
                {"remaining_distorted", sp.remaining_distorted},
                {"remaining_overlaps", sp.remaining_overlaps},
                {"remaining_squeezed", sp.remaining_squeezed},
                {"overlap_fallbacks", sp.overlap_fallbacks},
                {"guarded_overlaps", sp.guarded_overlaps},
                {"smoothed_segments", sp.smoothed_segments},
                {"smoothed_length", finite(sp.smoothed_length)},
                {"given_up", sp.given_up},
                {"finished", sp.finished},
                {"merged_back", sp.merged_back},
                {"max_chart_distortion", finite(sp.max_chart_distortion)},
                {"mean_chart_distortion", finite(sp.mean_chart_distortion)}};
  j["squeeze"] = {{"squeezed_charts", run.squeeze.squeezed_charts},
                  {"rounds", run.squeeze.rounds},
                  {"splits", run.squeeze.splits},
                  {"slit_edges", run.squeeze.slit_edges},
                  {"remaining", run.squeeze.remaining}};
  j["zero_area"] = {{"found", run.zero_area.found},
                    {"charts", run.zero_area.charts},
                    {"rounds", run.zero_area.rounds},
                    {"isolated", run.zero_area.isolated},
                    {"remaining", run.zero_area.remaining}};
  j["packing"] = {{"method", diskify::to_string(run.packing.method)},
                  {"requested", a.pack},
                  {"resolution", a.resolution},
                  {"padding", a.padding},
                  {"angles", a.pack_angles},
                  {"target", a.pack_target},
                  {"split_trials", run.pack_split.trials},
                  {"splits", run.pack_split.kept},
                  {"utilization_before_splits", run.pack_split.utilization_before},
                  {"utilization", run.packing.utilization},
                  {"texel_scale", run.packing.scale},
                  {"grid_side", run.packing.grid_side},
                  {"attempts", run.packing.attempts},
                  {"fallback", run.pack_fallback}};
  return j;
}

diskify::SegmentOptions segment_options(const CommonArgs& a) {
  diskify::SegmentOptions o;
  o.metric = diskify::parse_metric(a.metric);
  o.samples = parse_samples("--samples", a.samples);
  if (a.refine_samples < 2)
    throw diskify::Error(
        diskify::ErrorCode::invalid_option,
        "--refine-samples: must be at least 2 (got " + std::to_string(a.refine_samples) + ")");
  o.refine_samples = a.refine_samples;
  o.threshold = a.threshold;
  o.small_chart = a.small_chart;
  o.merge = !a.no_merge;
  o.smooth_seams = !a.no_smooth_seams;
  o.seed = a.seed;
  return o;
}

int tool_main(CLI::App& app, int argc, char** argv, const char* tool,
              const std::function<int()>& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the help or the message; CLI11's own codes (100+) become the documented
    // usage-error status 2 (--help and --version stay 0).
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
    return 1;
  }
}

bool is_mesh_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl";
}

std::vector<std::string> collect_mesh_files(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  for (const auto& a : args) {
    const std::filesystem::path p(a);
    const std::string ext = p.extension().string();
    if (std::filesystem::is_directory(p)) {
      std::vector<std::string> in_dir;
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file() && is_mesh_file(e.path())) in_dir.push_back(e.path().string());
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (ext == ".txt" || ext == ".tsv" || ext == ".csv") {
      std::ifstream in(a);
      if (!in) throw diskify::Error(diskify::ErrorCode::io, a + ": cannot open the manifest");
      std::string line;
      while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::string first = line.substr(0, line.find_first_of("\t,"));
        // A manifest row may name the file in any column (e.g. MANIFEST.tsv's second column):
        // take the first column that is a mesh file name.
        std::istringstream cols(line);
        std::string col;
        while (std::getline(cols, col, ext == ".csv" ? ',' : '\t'))
          if (is_mesh_file(col)) {
            first = col;
            break;
          }
        if (!is_mesh_file(first)) continue;  // header or comment row
        std::filesystem::path f(first);
        if (f.is_relative()) f = p.parent_path() / f;
        files.push_back(f.string());
      }
    } else {
      files.push_back(a);
    }
  }
  return files;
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
          {"dropped_degenerate_fan_triangles", r.dropped_degenerate_fan_triangles},
          {"skipped_repeated_index_faces", r.skipped_repeated_index_faces},
          {"skipped_small_faces", r.skipped_small_faces},
          {"nonmanifold_edges", r.nonmanifold_edges},
          {"misoriented_edges", r.misoriented_edges},
          {"reoriented_faces", r.reoriented_faces},
          {"nonorientable_edges", r.nonorientable_edges},
          {"split_vertices", r.split_vertices},
          {"isolated_vertices", r.isolated_vertices},
          {"degenerate_faces", r.degenerate_faces},
          {"isolated_faces", r.isolated_faces},
          {"components", r.components}};
}

nlohmann::json metrics_json(const diskify::Metrics& m) {
  auto number = [](double x) -> nlohmann::json {
    if (std::isnan(x)) return nullptr;
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    return x;
  };
  return {{"failed", m.failed},
          {"failure", diskify::to_string(m.failure)},
          {"failure_reason", m.failure_reason},
          {"remeshed", m.remeshed},
          {"remeshed_reason", m.remeshed_reason},
          {"vertices", m.vertices},
          {"uvs", m.uvs},
          {"triangles", m.triangles},
          {"charts", m.charts},
          {"disk_charts", m.disk_charts},
          {"degenerate_faces", m.degenerate_faces},
          {"zero_uv_faces", m.zero_uv_faces},
          {"flipped_faces", m.flipped_faces},
          {"area_discrepancy", number(m.area_discrepancy)},
          {"angle_discrepancy", number(m.angle_discrepancy)},
          {"flipped", number(m.flipped)},
          {"max_area_distortion", number(m.max_area_distortion)},
          {"max_angle_distortion", number(m.max_angle_distortion)},
          {"symmetric_dirichlet", number(m.symmetric_dirichlet)},
          {"cut_length", number(m.cut_length)},
          {"overlap", number(m.overlap)},
          {"utilization", number(m.utilization)},
          {"bbox_utilization", number(m.bbox_utilization)}};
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
