// diskify-segment: cut a mesh into topological disks (charts) and write a first UV atlas.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "common.hpp"
#include "diskify/error.hpp"

namespace {

int run(const tools::CommonArgs& a) {
  diskify::CutOptions co;
  co.segment = tools::segment_options(a);

  const std::string output = a.output.empty() ? tools::stem(a.input) + "_segmented.obj" : a.output;
  const std::string base = tools::strip_extension(output);
  const std::string report = a.report.empty() ? base + ".json" : a.report;

  auto progress = [&](const std::string& stage) {
    if (!a.quiet) std::fprintf(stderr, "[diskify-segment] %s...\n", stage.c_str());
  };
  tools::Run run =
      tools::run_pipeline(a.input, tools::Pipeline::segment, co, tools::atlas_options(a), progress);
  diskify::Mesh& mesh = run.repaired.mesh;
  diskify::UvMesh uv;
  {
    progress("write");
    tools::Stopwatch w(run.seconds, "write");
    uv = tools::write_segment_files(run, a, output);
  }
  const auto& s = run.segmentation;
  const nlohmann::json j = tools::segment_report(run, a, output, uv);
  diskify::write_file_atomically(report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });

  if (!a.quiet) {
    double total = 0.0;
    for (auto& [name, t] : run.seconds) total += t;
    const auto& r = run.repaired.report;
    std::fprintf(stderr,
                 "diskify-segment: %s\n"
                 "  input      %zu vertices, %zu faces (%zu polygons triangulated)\n"
                 "  repair     %zu non-manifold edges, %zu misoriented edges, %zu split vertices,\n"
                 "             %zu faces reoriented, %zu non-orientable edges split,\n"
                 "             %zu skipped faces, %zu dropped degenerate fan triangles,\n"
                 "             %zu degenerate faces, %zu components\n"
                 "  regions    %zu Voronoi -> %zu disks (%zu splits) -> %zu charts (%zu merges)\n"
                 "  seams      %.3f (length / sqrt(area))\n"
                 "  uv         %s: %zu flipped, %zu degenerate triangles; %s packing, %.1f%% used\n"
                 "  time       %.3f s\n"
                 "  wrote      %s, %s.regions.{txt,ply}, %s\n",
                 a.input.c_str(), r.input_vertices, r.input_faces, r.polygons_triangulated,
                 r.nonmanifold_edges, r.misoriented_edges, r.split_vertices, r.reoriented_faces,
                 r.nonorientable_edges, r.skipped_repeated_index_faces + r.skipped_small_faces,
                 r.dropped_degenerate_fan_triangles, r.degenerate_faces, r.components,
                 s.voronoi_regions, s.refined_regions, s.refine_splits, s.regions, s.merges,
                 tools::normalized_seam_length(mesh), a.param.c_str(),
                 run.parameterization.flipped_triangles, run.parameterization.degenerate_triangles,
                 diskify::to_string(run.packing.method), 100.0 * run.packing.utilization, total,
                 output.c_str(), base.c_str(), report.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tools::use_huge_pages(argv);
  CLI::App app{
      "diskify-segment: cut a triangle mesh into topological disks (charts) and write a UV "
      "atlas.\nReads OBJ, OFF, PLY (ascii/binary) and STL; writes an OBJ with the input's own "
      "vertices and faces plus per-corner UVs, the per-face region ids (.regions.txt), a PLY "
      "colored by region (.regions.ply) and a JSON report."};
  tools::CommonArgs a;
  tools::add_common_options(app, a, "<input name>_segmented.obj in the current folder");
  return tools::tool_main(app, argc, argv, "diskify-segment", [&] { return run(a); });
}
