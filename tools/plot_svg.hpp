#pragma once
/// \file plot_svg.hpp
/// diskify-plot's parts, testable without running the tool: reading diskify-bench CSV files,
/// choosing the points of each stage series, and drawing them as a log-log SVG plot
/// (seconds against triangles), or as a PNG of the same drawing (plot_png.cpp).

#include <cstddef>
#include <istream>
#include <string>
#include <vector>

namespace tools {

/// A CSV file: the header and the rows, every row with as many fields as the header.
struct CsvTable {
  std::string name;  ///< the file name, for messages
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of `column` in the header, or -1.
  int column(const std::string& column) const;
};

/// Reads CSV text (fields separated by ',', optionally in double quotes with "" for a quote;
/// blank lines ignored). Throws diskify::Error(parse) naming `name` and the line for an empty
/// input or a row whose field count differs from the header's.
CsvTable parse_csv(std::istream& in, const std::string& name);
/// parse_csv on the file `path`; throws diskify::Error(io) if it cannot be read.
CsvTable read_csv_file(const std::string& path);

/// One series of the plot: a label and the CSV columns whose sum it draws.
struct PlotStage {
  std::string name;                  ///< as given to --stages, e.g. "io"
  std::string label;                 ///< legend text, e.g. "io (read + write)"
  std::vector<std::string> columns;  ///< summed, e.g. {"read", "write"}
};

/// Every stage diskify-plot knows, in drawing order.
const std::vector<PlotStage>& known_plot_stages();
/// Stages from a comma-separated list of names; throws diskify::Error(invalid_option) naming
/// an unknown one.
std::vector<PlotStage> parse_plot_stages(const std::string& list);

enum class PlotPipeline { any, segment, cut };

struct PlotDataOptions {
  /// Empty: the default stages (preprocessing, Voronoi, refine, merge, cut if any row comes from
  /// the cut pipeline, parameterize, pack, io, total).
  std::vector<PlotStage> stages;
  /// Rows of the other pipeline are left out (a row is a cut-pipeline row when one of its
  /// cut_prepare, cut_graph, cut, validate seconds is positive).
  PlotPipeline pipeline = PlotPipeline::any;
};

struct PlotPoint {
  double triangles = 0, seconds = 0;
  std::string group;  ///< preset, method and mesh: points of one group are joined by lines
};

struct PlotSeries {
  PlotStage stage;
  std::vector<PlotPoint> points;
};

struct PlotData {
  std::vector<PlotSeries> series;         ///< only series with at least one point
  std::vector<std::string> groups;        ///< distinct groups, in order of first appearance
  std::size_t rows = 0;                   ///< rows used
  std::size_t skipped_rows = 0;           ///< status not "ok", or no positive triangle count
  std::size_t other_pipeline_rows = 0;    ///< left out by PlotDataOptions::pipeline
  std::size_t skipped_values = 0;         ///< zero, negative or missing seconds of a used row
  std::vector<std::string> empty_stages;  ///< asked for but without a single point
  bool cut_pipeline = false;              ///< some used row comes from the cut pipeline
};

/// Collects the points of each stage from the tables. Throws diskify::Error(parse) naming the
/// file and the column when a needed column (mesh, triangles, status, or a stage's) is missing,
/// and diskify::Error(invalid_input) when nothing is left to plot.
PlotData collect_plot_data(const std::vector<CsvTable>& tables, const PlotDataOptions& options);

/// Exponents k of the decades 10^k that enclose [lo, hi] (lo, hi > 0): from floor(log10 lo) to
/// ceil(log10 hi), at least two. Exact powers of ten are their own bounds.
std::vector<int> decade_range(double lo, double hi);

/// Exponent b of seconds ~ triangles^b: least squares on log10 values with one intercept per
/// group (mesh), so meshes of different cost per triangle share one slope; when no group has two
/// points (a scatter), one intercept for all. NaN with fewer than two distinct triangle counts.
double loglog_slope(const std::vector<PlotPoint>& points);

struct SvgOptions {
  std::string title;
  int width = 900, height = 600;
};

/// Where things go: the decades, the plot area in pixels (the legend is to its right), the
/// slope-1 reference's seconds per triangle. Shared by the SVG and the PNG drawings.
struct PlotFrame {
  std::vector<int> x_decades, y_decades;
  double width = 0, height = 0, left = 70, right = 0, top = 50, bottom = 0;
  double reference = 0;               ///< median seconds per triangle of the last series
  double px(double triangles) const;  ///< pixel column of a triangle count
  double py(double seconds) const;    ///< pixel row of a number of seconds
};
PlotFrame make_frame(const PlotData& data, const SvgOptions& options);

/// Colour of series `i` ("#rrggbb"): black for the total, a fixed palette for the others.
std::string series_color(const PlotData& data, std::size_t i);

struct SvgPlot {
  std::string svg;
  std::size_t polylines = 0;  ///< data lines (groups with two or more points, per series)
  std::size_t markers = 0;    ///< data points
  std::vector<int> x_decades, y_decades;
};

/// Draws the log-log plot: decade ticks, labels and grid lines, one colour per series, one
/// marker shape per group (mesh), lines joining the points of a group, a dashed O(n) line
/// through the median seconds per triangle of the last series, a legend and the title.
SvgPlot render_svg(const PlotData& data, const SvgOptions& options);

/// An RGB image, rows top to bottom, 3 bytes a pixel.
struct Raster {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

/// The same plot as render_svg, rasterized at `scale` (1..8) pixels per SVG unit with a built-in
/// 5x7 pixel font (ASCII and µ; other characters as '?'): options.width * scale by
/// options.height * scale pixels.
Raster rasterize_plot(const PlotData& data, const SvgOptions& options, int scale = 2);

/// The image as PNG bytes (stb_image_write).
std::vector<unsigned char> encode_png(const Raster& image);

}  // namespace tools
