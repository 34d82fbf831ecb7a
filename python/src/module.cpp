// _diskify: the compiled half of the Python package `diskify` (python/diskify/__init__.py is the
// other). It runs the tools' own code: the options are parsed by the CLI11 declarations of
// diskify-segment / diskify-cut (tools/common.cpp), the pipeline is make_atlas, and the report is
// the tools' JSON (tools::segment_report / cut_report), so the module follows every option the
// tools gain. Arrays come in and go out without copies beyond the one into the library's Soup;
// the GIL is released for everything between the conversion of the input and that of the result.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common.hpp"
#include "diskify/error.hpp"
#include "gallery.hpp"

namespace py = pybind11;

namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// The Python classes diskify.Error (a ValueError) and diskify.Cancelled, created at import and
/// never released (handles: no reference counting at interpreter exit).
py::handle error_type, cancelled_type;

/// Thrown through the pipeline's progress callback when a Cancel token fires. Not a
/// std::exception, so no library code that catches std::exception can swallow it.
struct Cancelled {};

[[noreturn]] void bad_input(const std::string& message) {
  throw diskify::Error(diskify::ErrorCode::invalid_input, message);
}

[[noreturn]] void bad_option(const std::string& message) {
  throw diskify::Error(diskify::ErrorCode::invalid_option, message);
}

void raise_error(const char* code, const char* message) {
  py::object error = error_type(message);
  error.attr("code") = code;
  PyErr_SetObject(error_type.ptr(), error.ptr());
}

/// A flag another thread sets to stop a running computation at its next stage.
class Cancel {
 public:
  void cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }

 private:
  std::atomic<bool> cancelled_{false};
};

/// How many computations run at once (with the GIL released), and the most so far: lets the
/// tests prove that two threads really run two meshes at the same time.
std::atomic<int> running{0}, running_peak{0};

class RunningGuard {
 public:
  RunningGuard() {
    const int now = ++running;
    int peak = running_peak.load();
    while (now > peak && !running_peak.compare_exchange_weak(peak, now)) {
    }
  }
  ~RunningGuard() { --running; }
  RunningGuard(const RunningGuard&) = delete;
  RunningGuard& operator=(const RunningGuard&) = delete;
};

// ---------------------------------------------------------------------------------------------
// Arrays
// ---------------------------------------------------------------------------------------------

/// A numpy array that owns `values` (moved in, no copy); `shape` in elements of `dtype`.
template <class Vector>
py::array adopt(Vector&& values, py::dtype dtype, std::vector<py::ssize_t> shape) {
  auto* heap = new Vector(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<Vector*>(p); });
  return py::array(dtype, std::move(shape), {}, heap->data(), owner);
}

std::string dtype_name(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

/// `object` as a 2-D numpy array with `columns` columns (0 = any) of a real dtype (integer or
/// float; not bool, complex or object); `name` names it in errors.
py::array real_matrix(py::handle object, const char* name, py::ssize_t columns) {
  py::array a;
  try {
    a = py::array::ensure(object);
  } catch (const py::error_already_set&) {
    a = py::array();
  }
  if (!a) bad_input(std::string(name) + ": expected a numpy array or a nested list of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    bad_input(std::string(name) + ": expected an array of numbers, got dtype " + dtype_name(a));
  if (a.ndim() != 2 || (columns > 0 && a.shape(1) != columns))
    bad_input(
        std::string(name) + ": expected shape (n, " +
        (columns > 0 ? std::to_string(columns) : std::string("k")) + "), got " +
        py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))
            .cast<std::string>());
  return a;
}

/// V: (n, 3) real coordinates, finite.
std::vector<diskify::Vec3> points_from(py::handle object) {
  const py::array a = real_matrix(object, "V", 3);
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  const py::ssize_t n = v.shape(0);
  if (n == 0) bad_input("V: no vertices");
  if (n > INT_MAX) bad_input("V: too many vertices (" + std::to_string(n) + ")");
  std::vector<diskify::Vec3> points(static_cast<std::size_t>(n));
  const double* p = v.data();
  for (py::ssize_t i = 0; i < n; ++i, p += 3) {
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      bad_input("V: vertex " + std::to_string(i) + " has a non-finite coordinate (" +
                std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) +
                ")");
    points[std::size_t(i)] = diskify::Vec3(p[0], p[1], p[2]);
  }
  return points;
}

/// `index` is the index as text (any integer, however large or negative).
[[noreturn]] void bad_index(std::size_t face, const std::string& index, std::size_t n_vertices) {
  if (!index.empty() && index[0] == '-')
    bad_input("F: face " + std::to_string(face) + " has a negative vertex index (" + index + ")");
  bad_input("F: face " + std::to_string(face) + " references vertex " + index + ", but V has " +
            std::to_string(n_vertices) + " vertices");
}

void check_size(std::size_t indices) {
  if (indices > std::size_t(INT_MAX))
    bad_input("F: too many corners (" + std::to_string(indices) + ")");
}

/// F as an (m, k) integer array: m faces of k corners each.
template <class T>
void faces_from_array(const py::array& a, std::size_t n, diskify::Soup& soup) {
  const auto f = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::size_t m = std::size_t(f.shape(0)), k = std::size_t(f.shape(1));
  check_size(m * k);
  soup.face_indices.resize(m * k);
  soup.face_offsets.resize(m + 1);
  const T* p = f.data();
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t c = 0; c < k; ++c, ++p) {
      // Unsigned values compare as unsigned, signed ones are checked for < 0 first: no wrap.
      if constexpr (std::is_signed_v<T>) {
        if (*p < 0 || static_cast<std::uint64_t>(*p) >= n) bad_index(i, std::to_string(*p), n);
      } else if (*p >= n) {
        bad_index(i, std::to_string(*p), n);
      }
      soup.face_indices[i * k + c] = static_cast<int>(*p);
    }
    soup.face_offsets[i + 1] = static_cast<int>((i + 1) * k);
  }
}

/// F as a sequence of polygons, each a sequence of integers (Python ints or numpy integers).
void faces_from_sequence(py::handle object, std::size_t n, diskify::Soup& soup) {
  const py::sequence faces = py::reinterpret_borrow<py::sequence>(object);
  const std::size_t m = std::size_t(py::len(faces));
  soup.face_offsets.reserve(m + 1);
  for (std::size_t i = 0; i < m; ++i) {
    const py::object face = faces[i];
    if (!PySequence_Check(face.ptr()) || PyUnicode_Check(face.ptr()) || PyBytes_Check(face.ptr()))
      bad_input("F: face " + std::to_string(i) + " is not a sequence of vertex indices");
    const py::sequence corners = py::reinterpret_borrow<py::sequence>(face);
    const std::size_t d = std::size_t(py::len(corners));
    for (std::size_t c = 0; c < d; ++c) {
      const py::object corner = corners[c];
      PyObject* index = PyBool_Check(corner.ptr()) ? nullptr : PyNumber_Index(corner.ptr());
      if (!index) {
        PyErr_Clear();
        bad_input("F: face " + std::to_string(i) + " corner " + std::to_string(c) +
                  " is not an integer (" + py::repr(corner).cast<std::string>() + ")");
      }
      int overflow = 0;
      const long long value = PyLong_AsLongLongAndOverflow(index, &overflow);
      const py::object text = py::reinterpret_steal<py::object>(index);
      if (overflow != 0 || value < 0 || static_cast<std::uint64_t>(value) >= n)
        bad_index(i, py::str(text).cast<std::string>(), n);
      soup.face_indices.push_back(static_cast<int>(value));
    }
    check_size(soup.face_indices.size());
    soup.face_offsets.push_back(static_cast<int>(soup.face_indices.size()));
  }
}

/// The soup of V and F, every value checked (the library's reader checks the same on files).
diskify::Soup soup_from(py::handle V, py::handle F) {
  diskify::Soup soup;
  soup.points = points_from(V);
  const std::size_t n = soup.points.size();
  if (py::isinstance<py::array>(F)) {
    const py::array given = py::reinterpret_borrow<py::array>(F);
    const char kind = given.dtype().kind();
    if (kind != 'i' && kind != 'u')
      bad_input("F: expected integer vertex indices, got dtype " + dtype_name(given));
    const py::array a = real_matrix(F, "F", 0);
    if (kind == 'u')
      faces_from_array<std::uint64_t>(a, n, soup);
    else
      faces_from_array<std::int64_t>(a, n, soup);
  } else if (PySequence_Check(F.ptr()) && !PyUnicode_Check(F.ptr()) && !PyBytes_Check(F.ptr())) {
    faces_from_sequence(F, n, soup);
  } else {
    bad_input("F: expected an (m, k) integer array or a list of polygons");
  }
  if (soup.n_faces() == 0) bad_input("F: no faces");
  return soup;
}

// ---------------------------------------------------------------------------------------------
// Results
// ---------------------------------------------------------------------------------------------

static_assert(sizeof(diskify::Vec2) == 2 * sizeof(double), "Vec2 must be two packed doubles");
static_assert(sizeof(diskify::Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(std::array<int, 3>) == 3 * sizeof(int), "int[3] must be packed");

/// Edges of the UV mesh's triangles (over input vertices, lo < hi, sorted) shared by two or
/// more triangles whose corners on the edge differ in UV index or chart: the seams, as a user
/// marks them on the input mesh. Edges inside a polygon (fan diagonals) can be seams too.
/// Triangles without a chart (faces repair skipped) are left out.
std::vector<std::array<int, 2>> seams_of(const diskify::UvMesh& uv) {
  struct Edge {
    int lo, hi, uv_lo, uv_hi, chart;
    bool same_side(const Edge& o) const {
      return uv_lo == o.uv_lo && uv_hi == o.uv_hi && chart == o.chart;
    }
  };
  std::vector<Edge> edges;
  edges.reserve(uv.triangles.size() * 3);
  for (std::size_t t = 0; t < uv.triangles.size(); ++t) {
    if (uv.region[t] < 0) continue;
    for (int k = 0; k < 3; ++k) {
      Edge e{uv.triangles[t][k], uv.triangles[t][(k + 1) % 3], uv.uv_triangles[t][k],
             uv.uv_triangles[t][(k + 1) % 3], uv.region[t]};
      if (e.lo == e.hi) continue;
      if (e.lo > e.hi) {
        std::swap(e.lo, e.hi);
        std::swap(e.uv_lo, e.uv_hi);
      }
      edges.push_back(e);
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
    return std::tie(a.lo, a.hi, a.uv_lo, a.uv_hi, a.chart) <
           std::tie(b.lo, b.hi, b.uv_lo, b.uv_hi, b.chart);
  });
  std::vector<std::array<int, 2>> seams;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    bool differ = false;
    for (; j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi; ++j)
      differ = differ || !edges[j].same_side(edges[i]);
    if (differ) seams.push_back({edges[i].lo, edges[i].hi});
    i = j;
  }
  return seams;
}

/// Everything a run hands back to Python, as plain vectors (built with the GIL released).
struct Output {
  std::string report;                 ///< the JSON report, compact
  std::vector<diskify::Vec3> points;  ///< the vertices read from a file (empty for arrays)
  std::vector<std::array<int, 3>> triangles, uv_index;
  std::vector<int> face, chart;
  std::vector<diskify::Vec2> uvs;
  std::vector<double> uv;  ///< per corner: uvs[uv_index], (m, 3, 2)
  std::vector<std::array<int, 2>> seams;
};

/// Fills `out` from the UvMesh of a result (moving its vectors) and the soup it came from.
void take_result(diskify::UvMesh&& uv, const diskify::Soup& soup, Output& out) {
  out.uv.resize(uv.uv_triangles.size() * 6);
  for (std::size_t t = 0; t < uv.uv_triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const diskify::Vec2& p = uv.uvs[std::size_t(uv.uv_triangles[t][k])];
      out.uv[t * 6 + std::size_t(k) * 2] = p[0];
      out.uv[t * 6 + std::size_t(k) * 2 + 1] = p[1];
    }
  out.seams = seams_of(uv);
  out.face.reserve(uv.triangles.size());
  for (std::size_t f = 0; f < soup.n_faces(); ++f)
    for (int i = 0; i + 2 < soup.degree(f); ++i) out.face.push_back(int(f));
  out.triangles = std::move(uv.triangles);
  out.uv_index = std::move(uv.uv_triangles);
  out.chart = std::move(uv.region);
  out.uvs = std::move(uv.uvs);
}

py::dict to_python(Output&& out) {
  const py::dtype i32 = py::dtype::of<std::int32_t>(), f64 = py::dtype::of<double>();
  const auto m = py::ssize_t(out.triangles.size());
  py::dict d;
  d["report"] = py::str(out.report);
  if (!out.points.empty()) {
    const auto n = py::ssize_t(out.points.size());
    d["vertices"] = adopt(std::move(out.points), f64, {n, 3});
  }
  d["triangles"] = adopt(std::move(out.triangles), i32, {m, 3});
  d["uv_index"] = adopt(std::move(out.uv_index), i32, {m, 3});
  d["face"] = adopt(std::move(out.face), i32, {m});
  d["chart"] = adopt(std::move(out.chart), i32, {m});
  const auto k = py::ssize_t(out.uvs.size());
  d["uvs"] = adopt(std::move(out.uvs), f64, {k, 2});
  d["uv"] = adopt(std::move(out.uv), f64, {m, 3, 2});
  const auto s = py::ssize_t(out.seams.size());
  d["seams"] = adopt(std::move(out.seams), i32, {s, 2});
  return d;
}

// ---------------------------------------------------------------------------------------------
// The tools' options and runs
// ---------------------------------------------------------------------------------------------

/// The options of diskify-segment or diskify-cut, declared by the tools' own code.
struct ToolArgs {
  diskify::Pipeline pipeline = diskify::Pipeline::segment;
  tools::CommonArgs common;
  tools::CutArgs cut;
  CLI::App app{"diskify"};

  explicit ToolArgs(const std::string& tool) : pipeline(diskify::parse_pipeline(tool)) {
    tools::add_common_options(app, common, "none (the module writes files only when asked)");
    if (pipeline == diskify::Pipeline::cut) {
      tools::add_cut_options(app, cut);
      tools::add_cone_options(app, common);
    }
  }
  const char* tool_name() const {
    return pipeline == diskify::Pipeline::cut ? "diskify-cut" : "diskify-segment";
  }

  /// Parses INPUT and `args` (command-line arguments, e.g. {"--param", "mvc"}) as the tool
  /// would; a bad option or value throws Error(invalid_option) with CLI11's message.
  void parse(const std::string& input, const std::vector<std::string>& args) {
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    reversed.push_back(input);
    try {
      app.parse(reversed);
    } catch (const CLI::CallForHelp&) {
      bad_option("--help: not an option of the module (see diskify.options())");
    } catch (const CLI::Error& e) {
      bad_option(e.what());
    }
  }
};

/// segment() / cut(): the tool's pipeline, files and report on a file (`path`) or on arrays.
py::dict run(const std::string& tool, const std::vector<std::string>& args, py::object path,
             py::object V, py::object F, std::shared_ptr<Cancel> cancel) {
  ToolArgs a(tool);
  const bool from_file = !path.is_none();
  a.parse(from_file ? py::str(path).cast<std::string>() : std::string("<arrays>"), args);
  tools::CommonArgs& c = a.common;
  // The options are checked before any work, as the tools do.
  diskify::CutOptions options;
  if (a.pipeline == diskify::Pipeline::cut)
    options = tools::cut_options(c, a.cut);
  else
    options.segment = tools::segment_options(c);
  const tools::AtlasOptions atlas = tools::atlas_options(c);

  tools::Run run;
  run.input = c.input;
  if (!from_file) {
    const auto begin = Clock::now();
    run.soup = soup_from(V, F);
    run.seconds.emplace_back("read", std::chrono::duration<double>(Clock::now() - begin).count());
  }
  Output out;
  {
    py::gil_scoped_release release;
    RunningGuard guard;
    const char* name = a.tool_name();
    auto progress = [&](const std::string& stage) {
      if (cancel && cancel->cancelled()) throw Cancelled{};
      if (!c.quiet) std::fprintf(stderr, "[%s] %s...\n", name, stage.c_str());
    };
    if (from_file) {
      progress("read");
      tools::Stopwatch w(run.seconds, "read");
      run.soup = diskify::read_soup(c.input);
    }
    tools::run_stages(run, a.pipeline, options, atlas, true, progress);
    diskify::UvMesh uv;
    if (!c.output.empty()) {
      progress("write");
      tools::Stopwatch w(run.seconds, "write");
      uv = a.pipeline == diskify::Pipeline::cut ? tools::write_cut_files(run, c, c.output)
                                                : tools::write_segment_files(run, c, c.output);
    } else {
      uv = diskify::atlas_uv_mesh(run.soup, run);
      if (!c.layout.empty() || !c.render.empty() || !c.checker.empty()) {
        progress("write");
        tools::Stopwatch w(run.seconds, "write");
        tools::write_pictures(uv, c);
      }
    }
    nlohmann::json report = a.pipeline == diskify::Pipeline::cut
                                ? tools::cut_report(run, c, a.cut, c.output, uv)
                                : tools::segment_report(run, c, c.output, uv);
    if (!from_file) report["input"] = nullptr;
    const std::string report_path =
        !c.report.empty() ? c.report
                          : (c.output.empty() ? "" : tools::strip_extension(c.output) + ".json");
    if (!report_path.empty()) {
      if (cancel && cancel->cancelled()) throw Cancelled{};
      tools::ensure_parent_folder(report_path);
      diskify::write_file_atomically(report_path,
                                     [&](std::ostream& o) { o << report.dump(2) << "\n"; });
    }
    out.report = report.dump();
    take_result(std::move(uv), run.soup, out);
    if (from_file) out.points = std::move(run.soup.points);
    run = tools::Run();  // free the mesh before taking the GIL back
  }
  return to_python(std::move(out));
}

/// The options of a tool, for the Python layer: name (the long name without dashes), whether it
/// is a flag, its default as the tool prints it ("" = none shown), its help and the values it
/// allows (empty = any).
py::list options(const std::string& tool) {
  ToolArgs a(tool);
  py::list list;
  for (const CLI::Option* o : a.app.get_options()) {
    if (o->get_lnames().empty() || o->get_lnames()[0] == "help") continue;
    py::dict d;
    d["name"] = o->get_lnames()[0];
    d["flag"] = o->get_items_expected_max() == 0;
    d["default"] = o->get_default_str();
    d["help"] = o->get_description();
    // The values an IsMember check allows, from the type name CLI11 shows ("TEXT:{a,b}").
    std::vector<std::string> choices;
    const std::string type = o->get_type_name();
    const auto open = type.find('{'), close = type.find('}');
    if (open != std::string::npos && close != std::string::npos && close > open) {
      std::string item;
      for (const char ch : type.substr(open + 1, close - open - 1) + ",") {
        if (ch != ',') {
          item += ch;
        } else if (!item.empty()) {
          choices.push_back(item);
          item.clear();
        }
      }
    }
    d["choices"] = choices;
    list.append(d);
  }
  return list;
}

py::tuple read_mesh(const std::string& path) {
  diskify::Soup soup;
  {
    py::gil_scoped_release release;
    soup = diskify::read_soup(path);
  }
  const auto n = py::ssize_t(soup.points.size());
  const auto m = py::ssize_t(soup.n_faces());
  bool uniform = m > 0;
  for (py::ssize_t f = 1; f < m && uniform; ++f)
    uniform = soup.degree(std::size_t(f)) == soup.degree(0);
  py::object faces;
  if (uniform) {
    const py::ssize_t k = soup.degree(0);
    faces = adopt(std::move(soup.face_indices), py::dtype::of<std::int32_t>(), {m, k});
  } else {
    py::list list(static_cast<std::size_t>(m));
    for (py::ssize_t f = 0; f < m; ++f) {
      const int* idx = soup.face(std::size_t(f));
      list[std::size_t(f)] = std::vector<int>(idx, idx + soup.degree(std::size_t(f)));
    }
    faces = list;
  }
  return py::make_tuple(adopt(std::move(soup.points), py::dtype::of<double>(), {n, 3}), faces);
}

/// An (m, columns) array of integers as int64, C order.
py::array_t<std::int64_t> integer_matrix(py::handle object, const char* name, py::ssize_t columns) {
  const py::array a = real_matrix(object, name, columns);
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    bad_input(std::string(name) + ": expected integers, got dtype " + dtype_name(a));
  return py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

/// The UvMesh of `points`, `triangles` (input vertex indices, checked), uvs (k, 2) and uv_index
/// (m, 3) into uvs (-1 = a corner without uv, as read_uv_obj gives), and `chart` (m,) or None.
diskify::UvMesh uv_mesh_from(std::vector<diskify::Vec3>&& points,
                             std::vector<std::array<int, 3>>&& triangles, py::handle uvs,
                             py::handle uv_index, py::handle chart) {
  diskify::UvMesh mesh;
  mesh.points = std::move(points);
  mesh.triangles = std::move(triangles);
  const std::size_t m = mesh.triangles.size();
  for (std::size_t t = 0; t < m; ++t)
    for (int v : mesh.triangles[t])
      if (v < 0 || std::size_t(v) >= mesh.points.size())
        bad_input("triangles: triangle " + std::to_string(t) + " references vertex " +
                  std::to_string(v) + ", but V has " + std::to_string(mesh.points.size()) +
                  " vertices");
  const auto uv = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
      real_matrix(uvs, "uvs", 2));
  const auto corners = integer_matrix(uv_index, "uv_index", 3);
  const std::size_t k = std::size_t(uv.shape(0));
  if (std::size_t(corners.shape(0)) != m)
    bad_input("uv_index: " + std::to_string(corners.shape(0)) + " rows for " + std::to_string(m) +
              " triangles");
  mesh.uvs.resize(k);
  for (std::size_t i = 0; i < k; ++i)
    mesh.uvs[i] = diskify::Vec2(uv.data()[2 * i], uv.data()[2 * i + 1]);
  mesh.uv_triangles.resize(m);
  for (std::size_t t = 0; t < m; ++t)
    for (std::size_t c = 0; c < 3; ++c) {
      const std::int64_t u = corners.data()[3 * t + c];
      if (u < -1 || u >= std::int64_t(k))
        bad_input("uv_index: triangle " + std::to_string(t) + " references uv " +
                  std::to_string(u) + ", but uvs has " + std::to_string(k) + " rows");
      mesh.uv_triangles[t][c] = int(u);
    }
  mesh.region.assign(m, -1);
  if (!chart.is_none()) {
    py::array a;
    try {
      a = py::array::ensure(chart);
    } catch (const py::error_already_set&) {
      a = py::array();
    }
    if (!a || a.ndim() != 1 || std::size_t(a.shape(0)) != m ||
        (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
      bad_input("chart: expected one integer per triangle (" + std::to_string(m) + ")");
    const auto r = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    for (std::size_t t = 0; t < m; ++t) {
      if (r.data()[t] < -1 || r.data()[t] > INT_MAX)
        bad_input("chart: triangle " + std::to_string(t) + " has the chart id " +
                  std::to_string(r.data()[t]));
      mesh.region[t] = int(r.data()[t]);
    }
  }
  return mesh;
}

/// The fan triangles of the soup's faces (v0, vi, vi+1), as the library's outputs have them.
std::vector<std::array<int, 3>> fan_triangles(const diskify::Soup& soup) {
  std::vector<std::array<int, 3>> tris;
  tris.reserve(soup.face_indices.size());
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    for (int i = 0; i + 2 < soup.degree(f); ++i) tris.push_back({v[0], v[i + 1], v[i + 2]});
  }
  return tris;
}

std::string evaluate(py::object V, py::object F, py::object uvs, py::object uv_index,
                     int overlap_resolution) {
  const diskify::Soup soup = soup_from(V, F);
  const diskify::UvMesh mesh = uv_mesh_from(std::vector<diskify::Vec3>(soup.points),
                                            fan_triangles(soup), uvs, uv_index, py::none());
  py::gil_scoped_release release;
  RunningGuard guard;
  diskify::EvaluateOptions o;
  o.overlap_resolution = overlap_resolution;
  return tools::metrics_json(diskify::evaluate(soup, mesh, o)).dump();
}

void write_mesh(const std::string& path, py::object V, py::object triangles, py::object uvs,
                py::object uv_index, py::object chart) {
  const auto t = integer_matrix(triangles, "triangles", 3);
  std::vector<std::array<int, 3>> tris(std::size_t(t.shape(0)));
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c) {
      const std::int64_t v = t.data()[3 * i + c];
      tris[i][c] = v < 0 || v > INT_MAX ? -1 : int(v);  // out of range: rejected as -1
    }
  const diskify::UvMesh mesh = uv_mesh_from(points_from(V), std::move(tris), uvs, uv_index, chart);
  for (const auto& corners : mesh.uv_triangles)
    for (int u : corners)
      if (u < 0) bad_input("uv_index: every corner needs a uv to be written");
  py::gil_scoped_release release;
  tools::ensure_parent_folder(path);
  diskify::write_result(path, mesh);
}
}  // namespace

PYBIND11_MODULE(_diskify, m) {
  m.doc() = "Diskify's compiled core; use the package `diskify`.";
  error_type = py::handle(
      PyErr_NewExceptionWithDoc("diskify.Error",
                                "An error of Diskify: bad input or options (it is a ValueError), "
                                "a file that cannot be read or written, or an internal failure. "
                                "`code` names the kind (\"invalid input\", \"parse error\", ...).",
                                PyExc_ValueError, nullptr));
  cancelled_type = py::handle(PyErr_NewExceptionWithDoc(
      "diskify.Cancelled", "The computation was cancelled (diskify.batch's time limit).",
      PyExc_RuntimeError, nullptr));
  if (!error_type || !cancelled_type) throw py::error_already_set();
  m.attr("Error") = error_type;
  m.attr("Cancelled") = cancelled_type;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const diskify::Error& e) {
      raise_error(diskify::to_string(e.code()), e.what());
    } catch (const Cancelled&) {
      PyErr_SetString(cancelled_type.ptr(), "cancelled");
    }
  });

  py::class_<Cancel, std::shared_ptr<Cancel>>(m, "Cancel",
                                              "Stops a running segment/cut at its next stage.")
      .def(py::init<>())
      .def("cancel", &Cancel::cancel)
      .def_property_readonly("cancelled", &Cancel::cancelled);

  m.def("run", &run, py::arg("tool"), py::arg("args"), py::arg("path") = py::none(),
        py::arg("V") = py::none(), py::arg("F") = py::none(), py::arg("cancel") = nullptr,
        "The pipeline of diskify-<tool> on a file (path) or on arrays (V, F); returns a dict.");
  m.def("options", &options, py::arg("tool"), "The options of diskify-<tool>.");
  m.def("read", &read_mesh, py::arg("path"), "(V, F) of a mesh file.");
  m.def("evaluate", &evaluate, py::arg("V"), py::arg("F"), py::arg("uvs"), py::arg("uv_index"),
        py::arg("overlap_resolution") = diskify::EvaluateOptions{}.overlap_resolution,
        "The benchmark's metrics as a JSON string.");
  m.def("write", &write_mesh, py::arg("path"), py::arg("V"), py::arg("triangles"), py::arg("uvs"),
        py::arg("uv_index"), py::arg("chart") = py::none(), "Writes a result by extension.");
  m.def(
      "write_gallery",
      [](const std::string& outdir, const std::vector<std::string>& names) {
        return tools::write_gallery(outdir, names);
      },
      py::arg("outdir"), py::arg("names"), "diskify-batch's index.html of OUTDIR.");
  m.def("collect_mesh_files", &tools::collect_mesh_files, py::arg("inputs"),
        "diskify-batch's inputs: files, folders (their mesh files, sorted) and manifests.");
  m.def(
      "running_peak",
      [](bool reset) {
        const int peak = running_peak.load();
        if (reset) running_peak = running.load();
        return peak;
      },
      py::arg("reset") = false,
      "The most computations that ran at once (GIL released) since the last reset.");
}
