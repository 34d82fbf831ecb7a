// diskify-plot: CSV reading, series and skipped rows, decade ticks, the SVG and the PNG, the
// tool's errors.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "diskify/error.hpp"
#include "plot_svg.hpp"

namespace fs = std::filesystem;

namespace {

// The columns diskify-bench writes, in its order.
const char* const kHeader =
    "preset,method,mesh,subdivide,input_faces,triangles,samples,voronoi_regions,refined_regions,"
    "regions,seam_length,cut_length,charts,utilization,flipped,degenerate,area_discrepancy,"
    "angle_discrepancy,flipped_fraction,overlap,eval_failed,read,repair,dual_graph,voronoi,"
    "refine,merge,cut_prepare,cut_graph,cut,validate,parameterize,pack,write,total,status\n";

/// A bench row: `stages` holds read..write (13 values), total is their sum.
std::string row(const std::string& mesh, int level, int triangles, const std::string& stages,
                const std::string& status = "ok") {
  std::istringstream in(stages);
  double total = 0;
  for (std::string v; std::getline(in, v, ',');) total += std::stod(v);
  std::ostringstream s;
  s << "custom,tutte," << mesh << "," << level << "," << triangles << "," << triangles
    << ",2,2,2,2,1,1,2,0.5,0,0,0.1,0.1,0,0,0," << stages << "," << total << "," << status << "\n";
  return s.str();
}

// Segment pipeline: every cut_* and validate zero; write zero (no --write-dir).
const char* const kSeg = "0.001,0.01,0.002,0.004,0.001,0.002,0,0,0,0,0.02,0.005,0";

tools::CsvTable table(const std::string& text) {
  std::istringstream in(text);
  return tools::parse_csv(in, "test.csv");
}

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

int run_plot(const std::string& args, std::string* err = nullptr) {
  const fs::path log =
      fs::temp_directory_path() / ("diskify-plot-" + std::to_string(::getpid()) + ".log");
  const std::string cmd =
      std::string(DISKIFY_PLOT_TOOL) + " " + args + " >/dev/null 2>'" + log.string() + "'";
  const int status = std::system(cmd.c_str());
  if (err) {
    std::ifstream in(log);
    std::ostringstream s;
    s << in.rdbuf();
    *err = s.str();
  }
  fs::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("plot: decade ticks enclose the range, exact powers of ten are their own bounds") {
  CHECK(tools::decade_range(0.0023, 4.1) == std::vector<int>{-3, -2, -1, 0, 1});
  CHECK(tools::decade_range(5856, 2304000) == std::vector<int>{3, 4, 5, 6, 7});
  CHECK(tools::decade_range(1e-3, 1.0) == std::vector<int>{-3, -2, -1, 0});
  CHECK(tools::decade_range(1000, 1000) == std::vector<int>{3, 4});
  CHECK(tools::decade_range(20, 30) == std::vector<int>{1, 2});
  CHECK_THROWS_AS(tools::decade_range(0, 1), diskify::Error);
}

TEST_CASE("plot: the log-log slope shares it between meshes of different cost") {
  std::vector<tools::PlotPoint> p;
  for (double n : {1e3, 1e4, 1e5}) {
    p.push_back({n, 2e-6 * n * n, "a"});  // quadratic, two meshes 50x apart
    p.push_back({n, 1e-4 * n * n, "b"});
  }
  CHECK(tools::loglog_slope(p) == doctest::Approx(2.0));
  // A scatter (one point per mesh): one fit through all.
  CHECK(tools::loglog_slope({{1e3, 1e-3, "a"}, {1e5, 1e-1, "b"}}) == doctest::Approx(1.0));
  CHECK(std::isnan(tools::loglog_slope({{1e3, 1e-3, "a"}})));
}

TEST_CASE("plot: CSV fields, quotes and a row of the wrong length") {
  const tools::CsvTable t = table("a,b,c\n1,\"x,y\",\"say \"\"hi\"\"\"\n\n2,3,4\r\n");
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0][1] == "x,y");
  CHECK(t.rows[0][2] == "say \"hi\"");
  CHECK(t.rows[1][2] == "4");
  CHECK(t.column("c") == 2);
  CHECK(t.column("d") == -1);
  CHECK_THROWS_WITH_AS(table("a,b\n1,2,3\n"), "test.csv:2: 3 fields, the header has 2",
                       diskify::Error);
  CHECK_THROWS_AS(table(""), diskify::Error);
}

TEST_CASE("plot: one series per stage, lines per mesh across levels, skipped rows and values") {
  // Two meshes at two levels each, one failed row. Segment pipeline: no cut series.
  const std::string csv = std::string(kHeader) + row("a.obj", 0, 1000, kSeg) +
                          row("a.obj", 1, 4000, kSeg) + row("b.obj", 0, 2000, kSeg) +
                          row("b.obj", 1, 8000, kSeg) + row("c.obj", 0, 500, kSeg, "error: boom") +
                          row("d.obj", 0, 0, kSeg, "ok");  // no triangles
  const tools::PlotData data = tools::collect_plot_data({table(csv)}, {});
  CHECK(data.rows == 4);
  CHECK(data.skipped_rows == 2);
  CHECK_FALSE(data.cut_pipeline);
  // preprocessing, voronoi, refine, merge, parameterize, pack, io, total.
  REQUIRE(data.series.size() == 8);
  CHECK(data.series.front().stage.name == "preprocessing");
  CHECK(data.series[6].stage.name == "io");
  CHECK(data.series[6].points[0].seconds == doctest::Approx(0.001));  // read + write (0)
  CHECK(data.series.back().stage.name == "total");
  CHECK(data.skipped_values == 0);
  CHECK(data.groups == std::vector<std::string>{"a.obj", "b.obj"});

  const tools::SvgPlot plot = tools::render_svg(data, {});
  CHECK(plot.polylines == 16);  // 8 series x 2 meshes
  CHECK(plot.markers == 32);
  CHECK(occurrences(plot.svg, "<polyline class=\"data\"") == 16);
  CHECK(occurrences(plot.svg, "<g class=\"series\"") == 8);
  CHECK(occurrences(plot.svg, "class=\"reference\"") == 1);
  CHECK(plot.x_decades == std::vector<int>{3, 4});
  CHECK(plot.y_decades == std::vector<int>{-3, -2, -1});
  CHECK(occurrences(plot.svg, "class=\"xtick\"") == 2);
  CHECK(plot.svg.find("preprocessing (dual graph)") != std::string::npos);

  // The same meshes at one level each: a scatter, no lines.
  const std::string scatter = std::string(kHeader) + row("a.obj", 0, 1000, kSeg) +
                              row("b.obj", 0, 2000, kSeg) + row("c.obj", 0, 3000, kSeg);
  const tools::SvgPlot s = tools::render_svg(tools::collect_plot_data({table(scatter)}, {}), {});
  CHECK(s.polylines == 0);
  CHECK(s.markers == 24);
}

TEST_CASE("plot: zero seconds are skipped, the cut series appears for cut rows only") {
  // A cut-pipeline row (cut_prepare .. validate positive) and a segment row with refine = 0.
  const std::string cut_row =
      "0.001,0.01,0.002,0.004,0.001,0.002,0.003,0.0005,0.0004,0.001,"
      "0.02,0.005,0.004";
  const std::string seg_zero = "0.001,0.01,0.002,0.004,0,0.002,0,0,0,0,0.02,0.005,0";
  const std::string csv =
      std::string(kHeader) + row("a.obj", 0, 1000, cut_row) + row("b.obj", 0, 1000, seg_zero);
  tools::PlotDataOptions o;
  const tools::PlotData all = tools::collect_plot_data({table(csv)}, o);
  CHECK(all.cut_pipeline);
  REQUIRE(all.series.size() == 9);
  CHECK(all.series[4].stage.name == "cut");
  CHECK(all.series[4].points.size() == 1);
  CHECK(all.series[4].points[0].seconds == doctest::Approx(0.0009));  // cut_graph + cut
  CHECK(all.skipped_values == 2);                                     // b.obj: refine 0, cut 0

  o.pipeline = tools::PlotPipeline::segment;
  const tools::PlotData seg = tools::collect_plot_data({table(csv)}, o);
  CHECK(seg.rows == 1);
  CHECK(seg.other_pipeline_rows == 1);
  CHECK_FALSE(seg.cut_pipeline);
  CHECK(seg.empty_stages == std::vector<std::string>{"refine"});  // b.obj's refine is 0
  CHECK(seg.series.size() == 7);

  o.pipeline = tools::PlotPipeline::any;
  o.stages = tools::parse_plot_stages("repair,total");
  const tools::PlotData two = tools::collect_plot_data({table(csv)}, o);
  REQUIRE(two.series.size() == 2);
  CHECK(two.series[0].stage.name == "repair");
  CHECK_THROWS_AS(tools::parse_plot_stages("voronoi,nonsense"), diskify::Error);
}

TEST_CASE("plot: missing columns and nothing to plot are errors") {
  CHECK_THROWS_WITH_AS(tools::collect_plot_data({table("mesh,status\nx,ok\n")}, {}),
                       "test.csv: missing column 'triangles'", diskify::Error);
  CHECK_THROWS_WITH_AS(
      tools::collect_plot_data({table("mesh,triangles,status,voronoi\nx,10,ok,0.1\n")}, {}),
      "test.csv: missing column 'dual_graph' (needed by stage 'preprocessing')", diskify::Error);
  tools::PlotDataOptions o;
  o.stages = tools::parse_plot_stages("voronoi");
  CHECK(tools::collect_plot_data({table("mesh,triangles,status,voronoi\nx,10,ok,0.1\n")}, o)
            .series.size() == 1);
  CHECK_THROWS_WITH_AS(
      tools::collect_plot_data({table("mesh,triangles,status,voronoi\nx,10,failed,0.1\n")}, o),
      "nothing to plot: no row with status ok and positive seconds (1 rows whose status is not "
      "ok, 0 of the other pipeline)",
      diskify::Error);
  o.pipeline = tools::PlotPipeline::cut;  // a segment row only
  CHECK_THROWS_WITH_AS(
      tools::collect_plot_data({table("mesh,triangles,status,voronoi\nx,10,ok,0.1\n")}, o),
      "nothing to plot: no row with status ok and positive seconds (0 rows whose status is not "
      "ok, 1 of the other pipeline)",
      diskify::Error);
}

TEST_CASE("plot: the PNG drawing has the scaled size, a white margin and the series colours") {
  const std::string csv = std::string(kHeader) + row("a.obj", 0, 1000, kSeg) +
                          row("a.obj", 1, 4000, kSeg) + row("b.obj", 0, 2000, kSeg);
  const tools::PlotData data = tools::collect_plot_data({table(csv)}, {});
  tools::SvgOptions o;
  o.width = 400;
  o.height = 300;
  o.title = "T";
  const tools::Raster r = tools::rasterize_plot(data, o, 2);
  REQUIRE(r.width == 800);
  REQUIRE(r.height == 600);
  REQUIRE(r.rgb.size() == std::size_t(800 * 600 * 3));
  auto pixel = [&](int x, int y) {
    const unsigned char* p = &r.rgb[(std::size_t(y) * 800 + std::size_t(x)) * 3];
    return (int(p[0]) << 16) | (int(p[1]) << 8) | int(p[2]);
  };
  CHECK(pixel(0, 0) == 0xffffff);
  CHECK(pixel(799, 599) == 0xffffff);
  // Every series' colour is somewhere (lines, markers and the legend); black is the total.
  for (std::size_t i = 0; i < data.series.size(); ++i) {
    const int want = std::stoi(tools::series_color(data, i).substr(1), nullptr, 16);
    std::size_t n = 0;
    for (int y = 0; y < 600; ++y)
      for (int x = 0; x < 800; ++x) n += pixel(x, y) == want ? 1 : 0;
    CHECK_MESSAGE(n > 20, data.series[i].stage.name);
  }
  const std::vector<unsigned char> png = tools::encode_png(r);
  REQUIRE(png.size() > 8);
  CHECK(std::string(png.begin(), png.begin() + 8) == "\x89PNG\r\n\x1a\n");
  CHECK_THROWS_AS(tools::rasterize_plot(data, o, 0), diskify::Error);
}

TEST_CASE("diskify-plot: writes the SVG and the PNG; errors are one line and leave no file") {
  const fs::path dir = fs::temp_directory_path() / ("diskify-plot-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path csv = dir / "bench.csv", svg = dir / "out.svg";
  std::ofstream(csv) << kHeader << row("a.obj", 0, 1000, kSeg) << row("a.obj", 1, 4000, kSeg)
                     << row("b.obj", 0, 500, kSeg, "error: x");
  std::string err;
  CHECK(run_plot("'" + csv.string() + "' -o '" + svg.string() + "' --title 'T <1>'", &err) == 0);
  CHECK(err.find("skipped 1 rows") != std::string::npos);
  REQUIRE(fs::exists(svg));
  {
    std::ifstream in(svg);
    std::ostringstream s;
    s << in.rdbuf();
    CHECK(s.str().find("T &lt;1&gt;") != std::string::npos);
    CHECK(s.str().find("</svg>") != std::string::npos);
  }

  const fs::path png = dir / "out.png";
  CHECK(run_plot("'" + csv.string() + "' -q -o '" + png.string() + "' --width 400 --height 300",
                 &err) == 0);
  {
    std::ifstream in(png, std::ios::binary);
    std::string magic(8, '\0');
    in.read(&magic[0], 8);
    CHECK(magic == "\x89PNG\r\n\x1a\n");
  }
  CHECK(run_plot("'" + csv.string() + "' -o '" + (dir / "out.txt").string() + "'", &err) == 1);
  CHECK(err.find("must end in .svg or .png") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out.txt"));

  const fs::path bad = dir / "bad.csv", none = dir / "none.svg";
  std::ofstream(bad) << "mesh,status\nx,ok\n";
  CHECK(run_plot("'" + bad.string() + "' -o '" + none.string() + "'", &err) == 1);
  CHECK(err == "diskify-plot: error: " + bad.string() + ": missing column 'triangles'\n");
  CHECK_FALSE(fs::exists(none));
  CHECK(run_plot("'" + (dir / "missing.csv").string() + "' -o '" + none.string() + "'", &err) == 1);
  CHECK(err.rfind("diskify-plot: error: ", 0) == 0);
  CHECK(err.find("cannot open") != std::string::npos);
  CHECK_FALSE(fs::exists(none));
  CHECK(run_plot("'" + csv.string() + "' --stages bogus -o '" + none.string() + "'", &err) == 1);
  CHECK_FALSE(fs::exists(none));
  fs::remove_all(dir);
}

TEST_CASE("plot: the smooth and optimize stages are drawn when every CSV has their column") {
  const std::string header =
      "mesh,triangles,status,dual_graph,voronoi,refine,merge,smooth,parameterize,optimize,pack,"
      "read,write,total\n";
  const std::string csv = header +
                          "a.obj,1000,ok,0.01,0.02,0.01,0.01,0.003,0.1,0.5,0.02,0.01,0,0.7\n" +
                          "a.obj,4000,ok,0.04,0.08,0.04,0.04,0.012,0.4,2.0,0.08,0.04,0,2.8\n";
  const tools::PlotData data = tools::collect_plot_data({table(csv)}, {});
  std::vector<std::string> names;
  for (const auto& s : data.series) names.push_back(s.stage.name);
  CHECK(names == std::vector<std::string>{"preprocessing", "voronoi", "refine", "merge", "smooth",
                                          "parameterize", "optimize", "pack", "io", "total"});
  // An older CSV without them: neither is drawn, and nothing is missing.
  const std::string old = std::string(kHeader) + row("a.obj", 0, 1000, kSeg);
  const tools::PlotData both = tools::collect_plot_data({table(csv), table(old)}, {});
  for (const auto& s : both.series) {
    CHECK(s.stage.name != "smooth");
    CHECK(s.stage.name != "optimize");
  }
}
