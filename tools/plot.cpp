// diskify-plot: draws diskify-bench CSV files as a log-log plot of seconds per stage against the
// number of triangles (SVG or PNG), as the paper's Figures 6 and 7.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "common.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "plot_svg.hpp"

namespace {

struct PlotArgs {
  std::vector<std::string> inputs;
  std::string output = "bench.svg", title, stages, pipeline = "auto";
  int width = 900, height = 600, scale = 2;
  bool quiet = false;
};

int run(const PlotArgs& a) {
  std::vector<tools::CsvTable> tables;
  for (const auto& path : a.inputs) tables.push_back(tools::read_csv_file(path));
  tools::PlotDataOptions options;
  if (!a.stages.empty()) options.stages = tools::parse_plot_stages(a.stages);
  options.pipeline = a.pipeline == "segment" ? tools::PlotPipeline::segment
                     : a.pipeline == "cut"   ? tools::PlotPipeline::cut
                                             : tools::PlotPipeline::any;
  const tools::PlotData data = tools::collect_plot_data(tables, options);
  tools::SvgOptions svg;
  svg.width = a.width;
  svg.height = a.height;
  svg.title = a.title;
  if (svg.title.empty())
    svg.title = std::string("Diskify: seconds per stage (") +
                (data.cut_pipeline ? "cut" : "segment") + " pipeline)";
  std::string ext = std::filesystem::path(a.output).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".svg" && ext != ".png")
    throw diskify::Error(diskify::ErrorCode::invalid_option,
                         "-o: " + a.output + ": the name must end in .svg or .png");
  std::string bytes;
  std::size_t points = 0;
  if (ext == ".svg") {
    const tools::SvgPlot plot = tools::render_svg(data, svg);
    bytes = plot.svg;
    points = plot.markers;
  } else {
    const std::vector<unsigned char> png =
        tools::encode_png(tools::rasterize_plot(data, svg, a.scale));
    bytes.assign(png.begin(), png.end());
    for (const auto& s : data.series) points += s.points.size();
  }
  tools::ensure_parent_folder(a.output);
  diskify::write_file_atomically(a.output, [&](std::ostream& out) { out << bytes; });
  if (!a.quiet) {
    if (data.skipped_rows)
      std::fprintf(stderr, "diskify-plot: skipped %zu rows whose status is not ok\n",
                   data.skipped_rows);
    if (data.other_pipeline_rows)
      std::fprintf(stderr, "diskify-plot: left out %zu rows of the other pipeline\n",
                   data.other_pipeline_rows);
    if (data.skipped_values)
      std::fprintf(stderr, "diskify-plot: skipped %zu zero or missing values (log axis)\n",
                   data.skipped_values);
    for (const auto& s : data.empty_stages)
      std::fprintf(stderr, "diskify-plot: stage '%s' has no positive value, not drawn\n",
                   s.c_str());
    for (const auto& s : data.series) {
      // Cost per triangle at the largest triangle count of the series.
      const auto& top =
          *std::max_element(s.points.begin(), s.points.end(),
                            [](const auto& x, const auto& y) { return x.triangles < y.triangles; });
      std::fprintf(stderr,
                   "diskify-plot: %-13s slope %5.2f, %.3g us per triangle at %.0f triangles\n",
                   s.stage.name.c_str(), tools::loglog_slope(s.points),
                   1e6 * top.seconds / top.triangles, top.triangles);
    }
    std::fprintf(stderr, "diskify-plot: wrote %s (%zu rows, %zu series, %zu points)\n",
                 a.output.c_str(), data.rows, data.series.size(), points);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "diskify-plot: draw diskify-bench CSV files as a log-log plot (SVG or PNG), seconds per "
      "stage "
      "against triangles. Points of one mesh at several --subdivide levels are joined by lines; "
      "rows whose status is not ok and zero values are skipped (reported on stderr)."};
  PlotArgs a;
  std::string names;
  for (const auto& s : tools::known_plot_stages()) names += (names.empty() ? "" : ", ") + s.name;
  app.add_option("CSV", a.inputs, "diskify-bench CSV files")->required();
  app.add_option("-o,--output", a.output, "the file to write: .svg, or .png (rasterized)")
      ->capture_default_str();
  app.add_option("--title", a.title, "plot title (default: names the pipeline)");
  app.add_option("--stages", a.stages,
                 "comma-separated series, of: " + names +
                     " (default: preprocessing,voronoi,refine,merge,smooth,cut,parameterize,"
                     "optimize,pack,io,total; cut only for cut-pipeline rows, smooth and optimize "
                     "only if every CSV has the column)");
  app.add_option("--pipeline", a.pipeline,
                 "plot only the rows of this pipeline: segment, cut or auto (all rows)")
      ->check(CLI::IsMember({"auto", "segment", "cut"}))
      ->capture_default_str();
  app.add_option("--width", a.width, "width in pixels")
      ->check(CLI::Range(300, 10000))
      ->capture_default_str();
  app.add_option("--height", a.height, "height in pixels")
      ->check(CLI::Range(200, 10000))
      ->capture_default_str();
  app.add_option("--scale", a.scale, "PNG only: pixels per SVG unit")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "no messages on stderr except errors");
  return tools::tool_main(app, argc, argv, "diskify-plot", [&] { return run(a); });
}
