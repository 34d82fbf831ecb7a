#pragma once
// Shared by the diskify-* tools: the segmentation pipeline with per-stage timing, option
// parsing helpers and the JSON report.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/cut.hpp"
#include "diskify/export.hpp"
#include "diskify/io.hpp"
#include "diskify/metrics.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/render.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "diskify/squeeze.hpp"

namespace tools {

using Seconds = std::vector<std::pair<std::string, double>>;

/// Measures one stage: `Stopwatch w(seconds, "read"); ...; w.stop();` (or at scope exit).
class Stopwatch {
 public:
  Stopwatch(Seconds& out, std::string name);
  ~Stopwatch() { stop(); }
  void stop();

 private:
  Seconds& out_;
  std::string name_;
  std::chrono::steady_clock::time_point begin_;
  bool running_ = true;
};

using Pipeline = diskify::Pipeline;
using AtlasOptions = diskify::AtlasOptions;

/// Everything the pipeline produced for one input: the library's AtlasResult (seconds start
/// with "read") plus the input and its soup.
struct Run : diskify::AtlasResult {
  std::string input;
  diskify::Soup soup;
};

/// make_atlas on run.soup (already set) with `atlas`, its pipeline, cut options, unwrap flag and
/// progress callback replaced by the arguments.
void run_stages(Run& run, Pipeline pipeline, const diskify::CutOptions& options,
                const AtlasOptions& atlas, bool unwrap,
                const std::function<void(const std::string&)>& progress);

/// read, then run_stages.
Run run_pipeline(const std::string& input, Pipeline pipeline, const diskify::CutOptions& options,
                 const AtlasOptions& atlas,
                 const std::function<void(const std::string&)>& progress);

/// Options that diskify-segment and diskify-cut share: input, outputs, the segmentation.
struct CommonArgs {
  std::string input, output, report;
  std::string metric = "geodesic";
  std::string samples = "auto";
  int refine_samples = diskify::SegmentOptions{}.refine_samples;
  double threshold = -1.0;
  double small_chart = diskify::SegmentOptions{}.small_chart;
  bool no_merge = false;
  bool no_smooth_seams = false;
  std::uint64_t seed = 0;
  bool quiet = false;
  std::string param = "slim", boundary = "rounded", pack = "horizon", layout;
  int resolution = diskify::PackOptions{}.resolution;
  double padding = diskify::PackOptions{}.padding;
  int pack_angles = diskify::PackOptions{}.angles;
  double pack_target = diskify::PackSplitOptions{}.target;
  std::string render, checker;  ///< 3D pictures: by region, with a checker texture
  int picture_size = diskify::LayoutOptions{}.size;  ///< side of every picture
  double azimuth = diskify::RenderOptions{}.azimuth, elevation = diskify::RenderOptions{}.elevation;
  bool metrics = false;                 ///< add diskify-eval's metrics to the report
  bool keep_squeezed = false;           ///< do not split (segment) or slit (cut) squeezed charts
  bool reorient = false;                ///< write the faces repair reoriented in their new winding
  std::string max_distortion = "auto";  ///< a number >= 0, "none", or "auto" (per method)
  std::string seam_weight = "none";     ///< diskify-cut: a number >= 0, or "none" (no branches)
  int slim_iterations = diskify::ParameterizeOptions{}.slim_iterations;
  double slim_tolerance = diskify::ParameterizeOptions{}.slim_tolerance;
  int threads = diskify::ParameterizeOptions{}.threads;  ///< --threads: 0 = the machine's cores
  std::string slim_proxy = diskify::to_string(diskify::ParameterizeOptions{}.slim_proxy);
  std::string slim_solver = diskify::to_string(diskify::ParameterizeOptions{}.slim_solver);
  double slim_cg_tolerance = diskify::ParameterizeOptions{}.slim_cg_tolerance;
};

/// --slim-cg-tolerance's check: a number in (0, 0.5], with a readable message.
CLI::Validator cg_tolerance_check();
/// Refuses NaN, after a range check: CLI::Range, PositiveNumber and NonNegativeNumber let it
/// through (every comparison with NaN is false).
CLI::Validator not_nan_check();

/// Declares the shared options on `app`; `default_output` describes the -o default.
void add_common_options(CLI::App& app, CommonArgs& args, const std::string& default_output);

/// The default distortion bound of diskify-segment for a method: kDefaultMaxDistortion for
/// slim, none (+inf) for the other methods (their maps are not optimized, so a bound would
/// only multiply charts).
double default_max_distortion(diskify::ParamMethod method);
inline constexpr double kDefaultMaxDistortion = 0.35;

/// Parses --max-distortion: a number >= 0, "none" (+inf) or "auto" (default_max_distortion).
double parse_max_distortion(const std::string& value, diskify::ParamMethod method);

/// Parses --seam-weight: a number >= 0 or "none" (+inf: no branches).
double parse_seam_weight(const std::string& value);

/// diskify-cut's own options, beyond CommonArgs.
struct CutArgs {
  std::string weight = "length";
  bool no_prune = false;
};

/// Declares diskify-cut's own options on `app`.
void add_cut_options(CLI::App& app, CutArgs& args);

/// Declares --seam-weight (diskify-cut, diskify-bench) into args.seam_weight.
void add_cone_options(CLI::App& app, CommonArgs& args);

/// The options of diskify-cut's pipeline: segment_options, and the cut graph's weight and
/// pruning. Throws Error(invalid_option) naming the option for a bad value.
diskify::CutOptions cut_options(const CommonArgs& args, const CutArgs& cut);

/// The unwrapping and packing options the shared arguments ask for.
AtlasOptions atlas_options(const CommonArgs& args);

/// Writes the result's files common to the tools: the mesh (format by the extension of
/// args.output: .obj .gltf .glb .ply) and, if asked, the UV layout picture and the two 3D
/// renderings (--render, --checker), creating missing folders for the outputs. Returns the
/// UvMesh.
diskify::UvMesh write_outputs(Run& run, const CommonArgs& args, const std::string& output);

/// The pictures of write_outputs alone (--layout, --render, --checker, when asked for).
void write_pictures(const diskify::UvMesh& uv, const CommonArgs& args);

/// What diskify-segment writes for the output mesh `output`: write_outputs, then
/// <base>.regions.txt and <base>.regions.ply. Returns the UvMesh.
diskify::UvMesh write_segment_files(Run& run, const CommonArgs& args, const std::string& output);

/// What diskify-cut writes for the output mesh `output`: write_outputs, then the cut polylines
/// <base>.cut.obj. Returns the UvMesh.
diskify::UvMesh write_cut_files(Run& run, const CommonArgs& args, const std::string& output);

/// diskify-segment's JSON report of `run`, whose files (write_segment_files) went to `output`
/// ("" = none were written: "outputs" then lists only the pictures); `uv` is the result's UvMesh
/// (add_common_report). Ends with "seconds", so call it when every stage is timed.
/// The "smooth" report object: the counts of the seam straightening.
nlohmann::json smooth_json(const diskify::SmoothSeamsResult& s);

nlohmann::json segment_report(Run& run, const CommonArgs& args, const std::string& output,
                              const diskify::UvMesh& uv);

/// diskify-cut's JSON report, as segment_report (files: write_cut_files).
nlohmann::json cut_report(Run& run, const CommonArgs& args, const CutArgs& cut,
                          const std::string& output, const diskify::UvMesh& uv);

/// The report fields the shared arguments add: the pictures under "outputs" (layout, render,
/// checker, when asked for) and, with --metrics, "metrics" (metrics_json of diskify::evaluate on
/// the written UvMesh against the input, timed as run.seconds "evaluate").
void add_common_report(nlohmann::json& report, Run& run, const CommonArgs& args,
                       const diskify::UvMesh& uv);

/// Creates the folder `path` goes into, if missing; throws Error(io) if it cannot.
void ensure_parent_folder(const std::string& path);

/// Report fields on the unwrapping and the packing.
nlohmann::json atlas_json(const Run& run, const CommonArgs& args);

/// The segmentation options the shared arguments ask for; throws Error(invalid_option) naming
/// the option for a bad value.
diskify::SegmentOptions segment_options(const CommonArgs& args);

/// Transparent huge pages for the tool's heap, where the machine offers them only on request
/// (Debian's default, "madvise"): unless GLIBC_TUNABLES is already set (the user's own, or
/// this call's in the re-executed process), DISKIFY_HUGE_PAGES is 0, or the process runs under
/// valgrind, sets GLIBC_TUNABLES=glibc.malloc.hugetlb=1 and re-executes /proc/self/exe with the
/// same arguments, so that malloc asks the kernel for 2 MiB pages. The unwrap allocates and
/// frees large arrays chart after chart, and on this machine (a VM) faulting their 4 KiB pages
/// in took up to a fifth of the run: diskify-segment on turbineblade 3.18 -> 2.50 s, peak
/// memory 2-7% higher (BENCHMARKS.md, "Huge pages"). If the re-execution fails, the tool runs
/// as is. Call first in main(), before any output. Linux with glibc only.
void use_huge_pages(char** argv);
/// Whether this process's malloc uses huge pages (GLIBC_TUNABLES holds glibc.malloc.hugetlb=1).
bool huge_pages_enabled();

/// Parses the command line and runs `run`, turning every exception into a one-line
/// "<tool>: error: ..." on stderr and exit status 1 (2 for usage errors, from CLI11).
int tool_main(CLI::App& app, int argc, char** argv, const char* tool,
              const std::function<int()>& run);

/// True for .obj .off .ply .stl (any case).
bool is_mesh_file(const std::filesystem::path& p);

/// Mesh files from the command line: files as given, folders (every mesh file inside, sorted)
/// and manifests (.txt/.tsv/.csv: the first column of each row that names a mesh file; paths
/// relative to the manifest; '#' lines and header rows skipped).
std::vector<std::string> collect_mesh_files(const std::vector<std::string>& args);

/// Parses "auto" (-> 0) or a positive integer; throws diskify::Error(invalid_option) naming
/// `option` otherwise.
int parse_samples(const std::string& option, const std::string& value);

/// Sum of the 3D lengths of mesh edges between two different regions, divided by the square
/// root of the mesh area (the benchmark's area normalization).
double normalized_seam_length(diskify::Mesh& mesh);

/// Region statistics: count, faces per region (min / mean / max), normalized seam length.
nlohmann::json region_statistics(diskify::Mesh& mesh, std::size_t regions);

nlohmann::json repair_json(const diskify::RepairReport& r);

/// The metrics as JSON: every field of diskify::Metrics under its own name, "failure" as its
/// to_string. Finite numbers as numbers, +inf as the string "inf" (JSON has no infinity), values
/// not computed (NaN: a failed mesh, or overlap resolution 0) as null.
nlohmann::json metrics_json(const diskify::Metrics& m);
nlohmann::json seconds_json(const Seconds& s);

/// `path` without its extension (".obj"), keeping folders.
std::string strip_extension(const std::string& path);
/// The file name of `path` without folders and extension.
std::string stem(const std::string& path);

}  // namespace tools
