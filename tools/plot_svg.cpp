#include "plot_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "diskify/error.hpp"
#include "markup.hpp"

namespace tools {

namespace {

using diskify::Error;
using diskify::ErrorCode;

/// Splits one CSV line; quoted fields may hold commas and "" for a quote.
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

/// The number in `text`, or NaN when it is empty or not entirely a number.
double parse_number(const std::string& text) {
  if (text.empty()) return std::nan("");
  std::size_t used = 0;
  try {
    const double v = std::stod(text, &used);
    return used == text.size() ? v : std::nan("");
  } catch (const std::exception&) {
    return std::nan("");
  }
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// Largest k with 10^k <= v (exact for powers of ten, which log10 may round either way).
int floor_decade(double v) {
  int k = int(std::floor(std::log10(v)));
  if (std::pow(10.0, k + 1) <= v) ++k;
  if (std::pow(10.0, k) > v) --k;
  return k;
}

const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                               "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#aec7e8", "#ffbb78"};

/// One marker of `shape` (0..5) centred at (x, y).
std::string marker(int shape, double x, double y, const std::string& fill) {
  const double r = 3.5;
  std::ostringstream s;
  s << "<path class=\"marker\" fill=\"" << fill << "\" stroke=\"#222\" stroke-width=\"0.5\" d=\"";
  switch (shape % 6) {
    case 0:  // circle
      s << "M" << fmt(x - r) << "," << fmt(y) << " a" << r << "," << r << " 0 1,0 " << 2 * r
        << ",0 a" << r << "," << r << " 0 1,0 " << -2 * r << ",0Z";
      break;
    case 1:  // square
      s << "M" << fmt(x - r) << "," << fmt(y - r) << " h" << 2 * r << " v" << 2 * r << " h"
        << -2 * r << "Z";
      break;
    case 2:  // triangle up
      s << "M" << fmt(x) << "," << fmt(y - 1.2 * r) << " L" << fmt(x + 1.1 * r) << ","
        << fmt(y + 0.8 * r) << " L" << fmt(x - 1.1 * r) << "," << fmt(y + 0.8 * r) << "Z";
      break;
    case 3:  // diamond
      s << "M" << fmt(x) << "," << fmt(y - 1.3 * r) << " L" << fmt(x + 1.3 * r) << "," << fmt(y)
        << " L" << fmt(x) << "," << fmt(y + 1.3 * r) << " L" << fmt(x - 1.3 * r) << "," << fmt(y)
        << "Z";
      break;
    case 4:  // triangle down
      s << "M" << fmt(x) << "," << fmt(y + 1.2 * r) << " L" << fmt(x + 1.1 * r) << ","
        << fmt(y - 0.8 * r) << " L" << fmt(x - 1.1 * r) << "," << fmt(y - 0.8 * r) << "Z";
      break;
    default:  // cross
      s << "M" << fmt(x - r) << "," << fmt(y - 0.4 * r) << " h" << 0.6 * r << " v" << -0.6 * r
        << " h" << 0.8 * r << " v" << 0.6 * r << " h" << 0.6 * r << " v" << 0.8 * r << " h"
        << -0.6 * r << " v" << 0.6 * r << " h" << -0.8 * r << " v" << -0.6 * r << " h" << -0.6 * r
        << "Z";
  }
  s << "\"/>\n";
  return s.str();
}

std::string power_label(int k) {
  return "10<tspan dy=\"-6\" font-size=\"9\">" + std::to_string(k) + "</tspan>";
}

}  // namespace

int CsvTable::column(const std::string& c) const {
  const auto it = std::find(header.begin(), header.end(), c);
  return it == header.end() ? -1 : int(it - header.begin());
}

CsvTable parse_csv(std::istream& in, const std::string& name) {
  CsvTable t;
  t.name = name;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = split_csv_line(line);
    if (t.header.empty()) {
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size())
      throw Error(ErrorCode::parse, name + ":" + std::to_string(number) + ": " +
                                        std::to_string(fields.size()) + " fields, the header has " +
                                        std::to_string(t.header.size()));
    t.rows.push_back(std::move(fields));
  }
  if (t.header.empty()) throw Error(ErrorCode::parse, name + ": empty file, no CSV header");
  return t;
}

CsvTable read_csv_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::io, path + ": cannot open for reading");
  CsvTable t = parse_csv(in, path);
  if (in.bad()) throw Error(ErrorCode::io, path + ": read failed");
  return t;
}

const std::vector<PlotStage>& known_plot_stages() {
  static const std::vector<PlotStage> stages{
      {"repair", "repair", {"repair"}},
      {"preprocessing", "preprocessing (dual graph)", {"dual_graph"}},
      {"voronoi", "Voronoi", {"voronoi"}},
      {"refine", "refinement", {"refine"}},
      {"merge", "merging", {"merge"}},
      {"smooth", "seam straightening", {"smooth"}},
      {"cut_prepare", "cut preparation", {"cut_prepare"}},
      {"cut", "cut (cut graph + cut)", {"cut_graph", "cut"}},
      {"validate", "validation", {"validate"}},
      {"parameterize", "unwrapping (parameterize)", {"parameterize"}},
      {"optimize", "optimization (slim)", {"optimize"}},
      {"pack", "packing", {"pack"}},
      {"read", "read", {"read"}},
      {"write", "write", {"write"}},
      {"io", "io (read + write)", {"read", "write"}},
      {"total", "total", {"total"}},
  };
  return stages;
}

std::vector<PlotStage> parse_plot_stages(const std::string& list) {
  std::vector<PlotStage> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    if (name.empty()) continue;
    const auto& known = known_plot_stages();
    const auto it = std::find_if(known.begin(), known.end(),
                                 [&](const PlotStage& s) { return s.name == name; });
    if (it == known.end()) {
      std::string names;
      for (const auto& s : known) names += (names.empty() ? "" : ", ") + s.name;
      throw Error(ErrorCode::invalid_option,
                  "--stages: unknown stage '" + name + "' (known: " + names + ")");
    }
    out.push_back(*it);
  }
  if (out.empty()) throw Error(ErrorCode::invalid_option, "--stages: no stage given");
  return out;
}

PlotData collect_plot_data(const std::vector<CsvTable>& tables, const PlotDataOptions& options) {
  const char* const cut_columns[] = {"cut_prepare", "cut_graph", "cut", "validate"};
  PlotData data;
  // Pass 1: which rows are used, and whether any comes from the cut pipeline.
  struct Row {
    const CsvTable* table;
    const std::vector<std::string>* fields;
    bool cut;
  };
  std::vector<Row> used;
  for (const CsvTable& t : tables) {
    for (const char* c : {"mesh", "triangles", "status"})
      if (t.column(c) < 0)
        throw Error(ErrorCode::parse, t.name + ": missing column '" + std::string(c) + "'");
    for (const auto& fields : t.rows) {
      bool cut = false;
      for (const char* c : cut_columns) {
        const int i = t.column(c);
        if (i >= 0 && parse_number(fields[std::size_t(i)]) > 0) cut = true;
      }
      const double tri = parse_number(fields[std::size_t(t.column("triangles"))]);
      if (fields[std::size_t(t.column("status"))] != "ok" || !(tri > 0)) {
        ++data.skipped_rows;
        continue;
      }
      if ((options.pipeline == PlotPipeline::segment && cut) ||
          (options.pipeline == PlotPipeline::cut && !cut)) {
        ++data.other_pipeline_rows;
        continue;
      }
      data.cut_pipeline = data.cut_pipeline || cut;
      used.push_back({&t, &fields, cut});
    }
  }
  std::vector<PlotStage> stages = options.stages;
  if (stages.empty()) {
    // CSVs written before the seam straightening and the optimization stages existed have no
    // "smooth" or "optimize" column: those stages are drawn only when every CSV has them.
    auto every_table_has = [&](const char* column) {
      for (const CsvTable& t : tables)
        if (t.column(column) < 0) return false;
      return true;
    };
    std::string names = "preprocessing,voronoi,refine,merge,";
    if (every_table_has("smooth")) names += "smooth,";
    if (data.cut_pipeline || options.pipeline == PlotPipeline::cut) names += "cut,";
    names += "parameterize,";
    if (every_table_has("optimize")) names += "optimize,";
    stages = parse_plot_stages(names + "pack,io,total");
  }
  for (const CsvTable& t : tables)
    for (const PlotStage& s : stages)
      for (const std::string& c : s.columns)
        if (t.column(c) < 0)
          throw Error(ErrorCode::parse,
                      t.name + ": missing column '" + c + "' (needed by stage '" + s.name + "')");

  // Group labels: the mesh, with preset and method only when the rows differ in them.
  auto field = [](const Row& r, const char* c) {
    const int i = r.table->column(c);
    return i < 0 ? std::string() : (*r.fields)[std::size_t(i)];
  };
  std::set<std::string> configurations;
  for (const Row& r : used) configurations.insert(field(r, "preset") + ", " + field(r, "method"));
  auto group_of = [&](const Row& r) {
    std::string g = field(r, "mesh");
    if (configurations.size() > 1) g += " (" + field(r, "preset") + ", " + field(r, "method") + ")";
    return g;
  };

  data.rows = used.size();
  for (const PlotStage& s : stages) {
    PlotSeries series{s, {}};
    for (const Row& r : used) {
      double sum = 0.0;
      bool missing = false;
      for (const std::string& c : s.columns) {
        const double v = parse_number((*r.fields)[std::size_t(r.table->column(c))]);
        if (std::isnan(v))
          missing = true;
        else
          sum += v;
      }
      if (missing || !(sum > 0) || !std::isfinite(sum)) {
        ++data.skipped_values;
        continue;
      }
      const std::string g = group_of(r);
      if (std::find(data.groups.begin(), data.groups.end(), g) == data.groups.end())
        data.groups.push_back(g);
      series.points.push_back({parse_number(field(r, "triangles")), sum, g});
    }
    if (series.points.empty())
      data.empty_stages.push_back(s.name);
    else
      data.series.push_back(std::move(series));
  }
  if (data.series.empty())
    throw Error(ErrorCode::invalid_input,
                "nothing to plot: no row with status ok and positive seconds (" +
                    std::to_string(data.skipped_rows) + " rows whose status is not ok, " +
                    std::to_string(data.other_pipeline_rows) + " of the other pipeline)");
  return data;
}

std::vector<int> decade_range(double lo, double hi) {
  if (!(lo > 0) || !(hi >= lo) || !std::isfinite(hi))
    throw Error(ErrorCode::invalid_input, "decade_range: need 0 < lo <= hi");
  const int a = floor_decade(lo);
  int b = floor_decade(hi);
  if (std::pow(10.0, b) < hi) ++b;
  if (b == a) ++b;
  std::vector<int> k;
  for (int i = a; i <= b; ++i) k.push_back(i);
  return k;
}

double loglog_slope(const std::vector<PlotPoint>& points) {
  std::map<std::string, std::vector<std::pair<double, double>>> by_group;
  bool any_pair = false;
  for (const auto& p : points) {
    auto& g = by_group[p.group];
    g.emplace_back(std::log10(p.triangles), std::log10(p.seconds));
    any_pair = any_pair || g.size() > 1;
  }
  if (!any_pair) {  // a scatter: one intercept
    by_group.clear();
    for (const auto& p : points)
      by_group[""].emplace_back(std::log10(p.triangles), std::log10(p.seconds));
  }
  double sxy = 0, sxx = 0;
  for (const auto& [name, g] : by_group) {
    double mx = 0, my = 0;
    for (const auto& [x, y] : g) {
      mx += x;
      my += y;
    }
    mx /= double(g.size());
    my /= double(g.size());
    for (const auto& [x, y] : g) {
      sxy += (x - mx) * (y - my);
      sxx += (x - mx) * (x - mx);
    }
  }
  return sxx > 1e-12 ? sxy / sxx : std::nan("");
}

PlotFrame make_frame(const PlotData& data, const SvgOptions& options) {
  if (options.width < 300 || options.height < 200)
    throw Error(ErrorCode::invalid_option, "the plot needs at least 300 x 200 pixels");
  PlotFrame f;
  double xmin = INFINITY, xmax = 0, ymin = INFINITY, ymax = 0;
  for (const auto& s : data.series)
    for (const auto& p : s.points) {
      xmin = std::min(xmin, p.triangles);
      xmax = std::max(xmax, p.triangles);
      ymin = std::min(ymin, p.seconds);
      ymax = std::max(ymax, p.seconds);
    }
  if (!(xmax > 0)) throw Error(ErrorCode::invalid_input, "nothing to plot");
  f.x_decades = decade_range(xmin, xmax);
  f.y_decades = decade_range(ymin, ymax);
  f.width = options.width;
  f.height = options.height;
  f.right = f.width - 230;  // the legend's column
  f.bottom = f.height - 55;
  // O(n) reference: the median seconds per triangle of the last series (total when drawn).
  std::vector<double> per_triangle;
  for (const auto& p : data.series.back().points) per_triangle.push_back(p.seconds / p.triangles);
  std::nth_element(per_triangle.begin(), per_triangle.begin() + per_triangle.size() / 2,
                   per_triangle.end());
  f.reference = per_triangle[per_triangle.size() / 2];
  return f;
}

double PlotFrame::px(double x) const {
  const double lo = x_decades.front(), hi = x_decades.back();
  return left + (std::log10(x) - lo) / (hi - lo) * (right - left);
}

double PlotFrame::py(double y) const {
  const double lo = y_decades.front(), hi = y_decades.back();
  return bottom - (std::log10(y) - lo) / (hi - lo) * (bottom - top);
}

std::string series_color(const PlotData& data, std::size_t i) {
  if (data.series[i].stage.name == "total") return "#000000";
  return kColors[i % (sizeof kColors / sizeof *kColors)];
}

SvgPlot render_svg(const PlotData& data, const SvgOptions& options) {
  const PlotFrame f = make_frame(data, options);
  SvgPlot plot;
  plot.x_decades = f.x_decades;
  plot.y_decades = f.y_decades;
  const double W = f.width, H = f.height, left = f.left, right = f.right, top = f.top,
               bottom = f.bottom;
  auto px = [&](double x) { return f.px(x); };
  auto py = [&](double y) { return f.py(y); };

  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << options.width << "\" height=\""
    << options.height << "\" viewBox=\"0 0 " << options.width << " " << options.height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<clipPath id=\"area\"><rect x=\"" << fmt(left) << "\" y=\"" << fmt(top) << "\" width=\""
    << fmt(right - left) << "\" height=\"" << fmt(bottom - top) << "\"/></clipPath>\n";
  if (!options.title.empty())
    s << "<text x=\"" << fmt(W / 2) << "\" y=\"28\" text-anchor=\"middle\" font-size=\"15\">"
      << html_escape(options.title) << "</text>\n";

  // Grid: decades solid, 2..9 within each decade fainter; ticks and labels on the decades.
  s << "<g class=\"grid\" stroke-width=\"1\">\n";
  for (std::size_t i = 0; i + 1 < plot.x_decades.size(); ++i)
    for (int m = 2; m <= 9; ++m) {
      const double x = px(m * std::pow(10.0, plot.x_decades[i]));
      s << "<line x1=\"" << fmt(x) << "\" y1=\"" << fmt(top) << "\" x2=\"" << fmt(x) << "\" y2=\""
        << fmt(bottom) << "\" stroke=\"#eeeeee\"/>\n";
    }
  for (std::size_t i = 0; i + 1 < plot.y_decades.size(); ++i)
    for (int m = 2; m <= 9; ++m) {
      const double y = py(m * std::pow(10.0, plot.y_decades[i]));
      s << "<line x1=\"" << fmt(left) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(right)
        << "\" y2=\"" << fmt(y) << "\" stroke=\"#eeeeee\"/>\n";
    }
  for (int k : plot.x_decades) {
    const double x = px(std::pow(10.0, k));
    s << "<line x1=\"" << fmt(x) << "\" y1=\"" << fmt(top) << "\" x2=\"" << fmt(x) << "\" y2=\""
      << fmt(bottom + 5) << "\" stroke=\"#cccccc\"/>\n"
      << "<text class=\"xtick\" data-decade=\"" << k << "\" x=\"" << fmt(x) << "\" y=\""
      << fmt(bottom + 20) << "\" text-anchor=\"middle\" stroke=\"none\">" << power_label(k)
      << "</text>\n";
  }
  for (int k : plot.y_decades) {
    const double y = py(std::pow(10.0, k));
    s << "<line x1=\"" << fmt(left - 5) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(right)
      << "\" y2=\"" << fmt(y) << "\" stroke=\"#cccccc\"/>\n"
      << "<text class=\"ytick\" data-decade=\"" << k << "\" x=\"" << fmt(left - 8) << "\" y=\""
      << fmt(y + 4) << "\" text-anchor=\"end\" stroke=\"none\">" << power_label(k) << "</text>\n";
  }
  s << "</g>\n"
    << "<rect x=\"" << fmt(left) << "\" y=\"" << fmt(top) << "\" width=\"" << fmt(right - left)
    << "\" height=\"" << fmt(bottom - top) << "\" fill=\"none\" stroke=\"#333\"/>\n"
    << "<text x=\"" << fmt((left + right) / 2) << "\" y=\"" << fmt(H - 12)
    << "\" text-anchor=\"middle\">triangles</text>\n"
    << "<text transform=\"translate(18," << fmt((top + bottom) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">seconds</text>\n";

  // O(n) reference over the whole x range.
  const PlotSeries& ref = data.series.back();
  const double c = f.reference, xlo = f.x_decades.front(), xhi = f.x_decades.back();
  const double rx0 = std::pow(10.0, xlo), rx1 = std::pow(10.0, xhi);
  s << "<line class=\"reference\" clip-path=\"url(#area)\" x1=\"" << fmt(px(rx0)) << "\" y1=\""
    << fmt(py(c * rx0)) << "\" x2=\"" << fmt(px(rx1)) << "\" y2=\"" << fmt(py(c * rx1))
    << "\" stroke=\"#555\" stroke-width=\"1.2\" stroke-dasharray=\"6,4\"/>\n";

  // Data: per series, a line per group with two or more points, then the markers.
  const bool shapes = data.groups.size() <= 12;
  auto shape_of = [&](const std::string& g) {
    if (!shapes) return 0;
    return int(std::find(data.groups.begin(), data.groups.end(), g) - data.groups.begin());
  };
  for (std::size_t si = 0; si < data.series.size(); ++si) {
    const PlotSeries& series = data.series[si];
    const std::string color = series_color(data, si);
    s << "<g class=\"series\" data-stage=\"" << html_escape(series.stage.name) << "\">\n";
    std::map<std::string, std::vector<PlotPoint>> by_group;
    for (const auto& p : series.points) by_group[p.group].push_back(p);
    for (auto& [group, points] : by_group) {
      if (points.size() < 2) continue;
      std::sort(points.begin(), points.end(),
                [](const PlotPoint& a, const PlotPoint& b) { return a.triangles < b.triangles; });
      s << "<polyline class=\"data\" fill=\"none\" stroke=\"" << color
        << "\" stroke-width=\"1.5\" points=\"";
      for (const auto& p : points) s << fmt(px(p.triangles)) << "," << fmt(py(p.seconds)) << " ";
      s << "\"/>\n";
      ++plot.polylines;
    }
    for (const auto& p : series.points) {
      s << marker(shape_of(p.group), px(p.triangles), py(p.seconds), color);
      ++plot.markers;
    }
    s << "</g>\n";
  }

  // Legend: series (colour), groups (marker shape, if few enough), the reference line.
  double ly = top + 6;
  const double lx = right + 18;
  s << "<g class=\"legend\">\n";
  for (std::size_t si = 0; si < data.series.size(); ++si) {
    const std::string color = series_color(data, si);
    s << "<line x1=\"" << fmt(lx) << "\" y1=\"" << fmt(ly) << "\" x2=\"" << fmt(lx + 22)
      << "\" y2=\"" << fmt(ly) << "\" stroke=\"" << color << "\" stroke-width=\"2\"/>\n"
      << marker(0, lx + 11, ly, color) << "<text x=\"" << fmt(lx + 30) << "\" y=\"" << fmt(ly + 4)
      << "\">" << html_escape(data.series[si].stage.label) << "</text>\n";
    ly += 18;
  }
  if (shapes && data.groups.size() > 1) {
    ly += 8;
    for (std::size_t g = 0; g < data.groups.size(); ++g) {
      s << marker(int(g), lx + 11, ly, "#ffffff") << "<text x=\"" << fmt(lx + 30) << "\" y=\""
        << fmt(ly + 4) << "\">" << html_escape(data.groups[g]) << "</text>\n";
      ly += 18;
    }
  } else if (!shapes) {
    ly += 8;
    s << "<text x=\"" << fmt(lx) << "\" y=\"" << fmt(ly + 4) << "\">" << data.groups.size()
      << " meshes, one point each per stage</text>\n";
    ly += 18;
  }
  ly += 8;
  char ref_label[96];
  std::snprintf(ref_label, sizeof ref_label, "O(n): %.3g µs per triangle", c * 1e6);
  s << "<line x1=\"" << fmt(lx) << "\" y1=\"" << fmt(ly) << "\" x2=\"" << fmt(lx + 22) << "\" y2=\""
    << fmt(ly) << "\" stroke=\"#555\" stroke-width=\"1.2\" "
    << "stroke-dasharray=\"6,4\"/>\n<text x=\"" << fmt(lx + 30) << "\" y=\"" << fmt(ly + 4) << "\">"
    << ref_label << "</text>\n";
  ly += 14;
  s << "<text x=\"" << fmt(lx + 30) << "\" y=\"" << fmt(ly + 4) << "\" font-size=\"10\">(median of "
    << html_escape(ref.stage.name) << ")</text>\n";
  s << "</g>\n</svg>\n";
  plot.svg = s.str();
  return plot;
}

}  // namespace tools
