// diskify-cut: cut each connected component of a mesh open into one topological disk
// (Algorithm 3) and unwrap it.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "common.hpp"
#include "diskify/error.hpp"

namespace {

int run(const tools::CommonArgs& a, const tools::CutArgs& cut_args) {
  const diskify::CutOptions o = tools::cut_options(a, cut_args);

  const std::string output = a.output.empty() ? tools::stem(a.input) + "_cut.obj" : a.output;
  const std::string base = tools::strip_extension(output);
  const std::string report = a.report.empty() ? base + ".json" : a.report;
  const std::string polylines = base + ".cut.obj";

  auto progress = [&](const std::string& stage) {
    if (!a.quiet) std::fprintf(stderr, "[diskify-cut] %s...\n", stage.c_str());
  };
  tools::Run run =
      tools::run_pipeline(a.input, tools::Pipeline::cut, o, tools::atlas_options(a), progress);
  diskify::UvMesh uv;
  {
    progress("write");
    tools::Stopwatch w(run.seconds, "write");
    uv = tools::write_cut_files(run, a, output);
  }
  const auto& c = run.cut;
  const double sqrt_area = c.area > 0.0 ? std::sqrt(c.area) : 1.0;
  const nlohmann::json j = tools::cut_report(run, a, cut_args, output, uv);
  diskify::write_file_atomically(report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });

  if (!a.quiet) {
    double total = 0.0;
    for (auto& [name, t] : run.seconds) total += t;
    const auto& rr = run.repaired.report;
    std::fprintf(stderr,
                 "diskify-cut: %s\n"
                 "  input      %zu vertices, %zu faces\n"
                 "  repair     %zu misoriented edges: %zu faces reoriented, %zu non-orientable "
                 "edges split;\n"
                 "             %zu skipped faces, %zu dropped degenerate fan triangles\n"
                 "  regions    %zu disks used (%zu segments, %zu in the tree)\n"
                 "  cut        %zu edges, length %.4g (%.3f normalized), %zu pruned\n"
                 "  result     %zu disk%s, %zu flipped / %zu degenerate UV triangles\n"
                 "  time       %.3f s\n"
                 "  wrote      %s, %s, %s\n",
                 a.input.c_str(), run.repaired.report.input_vertices,
                 run.repaired.report.input_faces, rr.misoriented_edges, rr.reoriented_faces,
                 rr.nonorientable_edges, rr.skipped_repeated_index_faces + rr.skipped_small_faces,
                 rr.dropped_degenerate_fan_triangles, c.graph.regions, c.graph.segments.size(),
                 c.graph.tree_segments, c.cut.cut_edges, c.graph.cut_length,
                 c.graph.cut_length / sqrt_area, c.graph.pruned_edges, c.components,
                 c.components == 1 ? "" : "s", run.parameterization.flipped_triangles,
                 run.parameterization.degenerate_triangles, total, output.c_str(),
                 polylines.c_str(), report.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tools::use_huge_pages(argv);
  CLI::App app{
      "diskify-cut: cut every connected component of a triangle mesh open into one topological "
      "disk along region boundaries (Algorithm 3), and unwrap it with Tutte's embedding.\nWrites "
      "an OBJ with the input's own vertices and faces plus per-corner UVs (seams show as "
      "different vt on the two sides of a cut edge), the cut as OBJ polylines (.cut.obj) and a "
      "JSON report."};
  tools::CommonArgs a;
  tools::CutArgs c;
  tools::add_common_options(app, a, "<input name>_cut.obj in the current folder");
  tools::add_cut_options(app, c);
  tools::add_cone_options(app, a);
  return tools::tool_main(app, argc, argv, "diskify-cut", [&] { return run(a, c); });
}
