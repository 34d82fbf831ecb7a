// diskify-eval: score any OBJ with UVs (Diskify's or another program's) against the mesh it was
// made from, with the benchmark's metrics (shared/reference/metrics.md, diskify/metrics.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "common.hpp"
#include "diskify/error.hpp"
#include "diskify/metrics.hpp"

namespace {

struct Args {
  std::string input, uv_mesh, json;
  int overlap_resolution = diskify::EvaluateOptions{}.overlap_resolution;
  bool quiet = false;
};

int run(const Args& a) {
  const diskify::Soup input = diskify::read_soup(a.input);
  diskify::EvaluateOptions options;
  options.overlap_resolution = a.overlap_resolution;
  const diskify::Metrics m = diskify::evaluate_obj(input, a.uv_mesh, options);

  const bool json_to_stdout = a.json == "-";
  if (!a.quiet) {
    // With --json -, stdout holds only the JSON; the summary goes to stderr.
    std::FILE* out = json_to_stdout ? stderr : stdout;
    std::fprintf(out, "%s\n", diskify::summary_line(m).c_str());
  }
  if (!a.json.empty()) {
    nlohmann::json j;
    j["tool"] = "diskify-eval";
    j["input"] = a.input;
    j["uv_mesh"] = a.uv_mesh;
    j["options"] = {{"overlap_resolution", a.overlap_resolution}};
    j["metrics"] = tools::metrics_json(m);
    j["summary"] = diskify::summary_line(m);
    if (json_to_stdout)
      std::cout << j.dump(2) << "\n" << std::flush;
    else
      diskify::write_file_atomically(a.json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "diskify-eval: score a mesh with UVs against its input with the benchmark's metrics "
      "(failure, v/f preserved, charts and disks, area and angle discrepancy, flipped fraction, "
      "max area and angle distortion, symmetric Dirichlet, cut length, rasterized UV overlap, "
      "packing utilization).\nPrints one summary line; a mesh that fails the benchmark (missing "
      "file, no faces, missing or non-finite UVs, zero UV area) is a result, reported with exit "
      "status 0. Exit status 1 when the input or an existing UV mesh cannot be read."};
  Args a;
  app.add_option("INPUT_MESH", a.input, "the mesh the UVs were made for (.obj .off .ply .stl)")
      ->required();
  app.add_option("UV_MESH", a.uv_mesh, "the OBJ with texture coordinates to score")->required();
  app.add_option("--json", a.json, "also write the metrics as JSON to FILE ('-' = stdout)");
  app.add_option("--overlap-resolution", a.overlap_resolution,
                 "pixels along the longer side of the UV bounding box for the overlap raster; "
                 "0 = skip the overlap")
      ->check(CLI::Range(0, 16384))
      ->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "do not print the summary line");
  return tools::tool_main(app, argc, argv, "diskify-eval", [&] { return run(a); });
}
