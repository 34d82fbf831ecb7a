/// \file parameterize/parameterize.cpp
/// Per-chart parameterization of every disk region (paper section 4.3): Tutte (uniform weights),
/// Floater's mean-value coordinates and harmonic (cotangent) maps with a fixed boundary, LSCM with
/// a free boundary, and ARAP local/global refinement.
///
/// Cost: faces are grouped by region with one counting sort; every per-region step (local
/// numbering, boundary walk, connectivity check, assembly, solve, UV write) touches only the
/// region's own faces, vertices and halfedges. Scratch arrays of mesh size are stamped with the
/// region id instead of being cleared, and per-chart buffers and solvers are reused, so many small
/// regions cost O(F) in total (plus the sparse factorizations, which are near-linear for these
/// planar systems). ARAP factors its Laplacian once per chart; an iteration is O(chart) plus one
/// pair of triangular solves.

#include "diskify/parameterize.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "detail/regions.hpp"
#include "detail/threads.hpp"
#include "diskify/error.hpp"
#include "methods.hpp"

namespace diskify {

using detail::FacesByRegion;
using detail::group_faces_by_region;
using param::ArapStats;
using param::Chart;
using param::kDegenerateRelArea;
using param::not_a_disk;
using param::place_boundary;
using param::signed_area;
using param::solve_fixed_boundary;
using param::Weights;
using param::Workspace;

// ------------------------------------------------------------------------------------------------
// Names

namespace {

// Every value of each option enum, in the order the error messages list them.
constexpr ParamMethod kMethods[] = {ParamMethod::tutte, ParamMethod::mvc,  ParamMethod::harmonic,
                                    ParamMethod::lscm,  ParamMethod::arap, ParamMethod::slim};
constexpr BoundaryShape kShapes[] = {BoundaryShape::rounded, BoundaryShape::ellipse,
                                     BoundaryShape::circle, BoundaryShape::square};
constexpr SlimProxy kProxies[] = {SlimProxy::isotropic, SlimProxy::full};
constexpr SlimSolver kSolvers[] = {SlimSolver::automatic, SlimSolver::direct, SlimSolver::amg};

/// The value of `values` that to_string names `name`; else Error(invalid_option): "unknown
/// <what> '<name>' (expected a, b or c)".
template <class E, std::size_t N>
E parse_name(const std::string& name, const E (&values)[N], const char* what) {
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == to_string(values[i])) return values[i];
    expected += i == 0 ? "" : (i + 1 == N ? " or " : ", ");
    expected += to_string(values[i]);
  }
  throw Error(ErrorCode::invalid_option,
              std::string("unknown ") + what + " '" + name + "' (expected " + expected + ")");
}

/// Error(invalid_option) "unknown <what> (value <v>)" unless v is one of `values` (an enum
/// option set from outside the names, e.g. by a cast).
template <class E, std::size_t N>
void check_known(E v, const E (&values)[N], const char* what) {
  for (E known : values)
    if (v == known) return;
  throw Error(ErrorCode::invalid_option, std::string("unknown ") + what + " (value " +
                                             std::to_string(static_cast<int>(v)) + ")");
}

}  // namespace

const char* to_string(ParamMethod method) {
  switch (method) {
    case ParamMethod::tutte:
      return "tutte";
    case ParamMethod::mvc:
      return "mvc";
    case ParamMethod::harmonic:
      return "harmonic";
    case ParamMethod::lscm:
      return "lscm";
    case ParamMethod::arap:
      return "arap";
    case ParamMethod::slim:
      return "slim";
  }
  return "unknown";
}

ParamMethod parse_param_method(const std::string& name) {
  return parse_name(name, kMethods, "parameterization method");
}

const char* to_string(BoundaryShape shape) {
  switch (shape) {
    case BoundaryShape::circle:
      return "circle";
    case BoundaryShape::square:
      return "square";
    case BoundaryShape::ellipse:
      return "ellipse";
    case BoundaryShape::rounded:
      return "rounded";
  }
  return "unknown";
}

BoundaryShape parse_boundary_shape(const std::string& name) {
  return parse_name(name, kShapes, "boundary shape");
}

const char* to_string(SlimProxy proxy) {
  switch (proxy) {
    case SlimProxy::isotropic:
      return "isotropic";
    case SlimProxy::full:
      return "full";
  }
  return "unknown";
}

SlimProxy parse_slim_proxy(const std::string& name) {
  return parse_name(name, kProxies, "slim proxy");
}

const char* to_string(SlimSolver solver) {
  switch (solver) {
    case SlimSolver::automatic:
      return "auto";
    case SlimSolver::direct:
      return "direct";
    case SlimSolver::amg:
      return "amg";
  }
  return "unknown";
}

SlimSolver parse_slim_solver(const std::string& name) {
  return parse_name(name, kSolvers, "slim solver");
}

// ------------------------------------------------------------------------------------------------
// Driver

namespace {

/// A chart's UVs beyond this magnitude (or non-finite) are a failed map: areas and lengths of
/// such coordinates overflow.
constexpr double kMaxUv = 0x1p500;

/// slim: a start whose solve built at least this many triplets (16 MB; a chart of about 87k
/// triangles) frees its solver's buffers before the optimization (release_fixed_boundary).
constexpr std::size_t kReleaseTriplets = std::size_t(1) << 20;
/// A chart of at least this many faces, with two thirds of all the charts' faces, is unwrapped
/// alone with the solver's passes on every thread (smaller ones gain nothing from them).
constexpr long long kAloneMinFaces = 20000;

/// One thread's buffers: vertex stamps of mesh size and the per-chart buffers and solvers,
/// reused from chart to chart.
struct ChartWorker {
  explicit ChartWorker(std::size_t n_vertices)
      : v_stamp(n_vertices, -1), v_bstamp(n_vertices, -1), v_local(n_vertices, -1) {}
  std::vector<int> v_stamp, v_bstamp, v_local;
  std::vector<OpenMesh::VertexHandle> region_vertices, boundary;
  std::vector<OpenMesh::HalfedgeHandle> boundary_halfedges;
  std::vector<int> stack;
  std::vector<double> areas;
  std::vector<Vec2> local_uv;
  Chart chart;
  Workspace ws;
  std::string why;
};

/// What one chart adds to the result.
struct ChartOutcome {
  ParameterizeResult counts;
  param::SlimStats slim;
  double seconds = 0.0, optimize_seconds = 0.0;
  std::exception_ptr error;
};

/// parameterize() on every region (only == nullptr) or on the listed ones.
ParameterizeResult parameterize_charts(Mesh& mesh, const ParameterizeOptions& options,
                                       const std::vector<int>* only) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  using OpenMesh::VertexHandle;

  check_known(options.method, kMethods, "parameterization method");
  check_known(options.boundary, kShapes, "boundary shape");
  if (options.arap_iterations < 0)
    throw Error(ErrorCode::invalid_option, "arap_iterations must be >= 0 (got " +
                                               std::to_string(options.arap_iterations) + ")");
  if (!(options.arap_tolerance >= 0.0) || !std::isfinite(options.arap_tolerance))
    throw Error(ErrorCode::invalid_option, "arap_tolerance must be finite and >= 0 (got " +
                                               std::to_string(options.arap_tolerance) + ")");
  if (options.slim_refresh < 1)
    throw Error(ErrorCode::invalid_option,
                "slim_refresh must be >= 1 (got " + std::to_string(options.slim_refresh) + ")");
  if (options.slim_memory < 0)
    throw Error(ErrorCode::invalid_option,
                "slim_memory must be >= 0 (got " + std::to_string(options.slim_memory) + ")");
  check_known(options.slim_proxy, kProxies, "slim proxy");
  check_known(options.slim_solver, kSolvers, "slim solver");
  if (!(options.slim_cg_tolerance > 0.0 && options.slim_cg_tolerance < 1.0))
    throw Error(ErrorCode::invalid_option, "slim_cg_tolerance must be in (0, 1) (got " +
                                               std::to_string(options.slim_cg_tolerance) + ")");
  if (options.slim_amg_min_vertices < 0 || options.slim_amg_start_min_vertices < 0)
    throw Error(ErrorCode::invalid_option,
                "slim_amg_min_vertices and slim_amg_start_min_vertices must be >= 0 (got " +
                    std::to_string(options.slim_amg_min_vertices) + " and " +
                    std::to_string(options.slim_amg_start_min_vertices) + ")");
  if (options.threads < 0)
    throw Error(ErrorCode::invalid_option,
                "threads must be >= 0 (got " + std::to_string(options.threads) + ")");
  if (options.slim_iterations < 0)
    throw Error(ErrorCode::invalid_option, "slim_iterations must be >= 0 (got " +
                                               std::to_string(options.slim_iterations) + ")");
  if (!(options.slim_full_proxy_from >= 0.0))
    throw Error(ErrorCode::invalid_option, "slim_full_proxy_from must be >= 0 (got " +
                                               std::to_string(options.slim_full_proxy_from) + ")");
  if (!(options.slim_give_up >= 0.0) || options.slim_give_up_min_vertices < 0)
    throw Error(ErrorCode::invalid_option,
                "slim_give_up and slim_give_up_min_vertices must be >= 0 (got " +
                    std::to_string(options.slim_give_up) + " and " +
                    std::to_string(options.slim_give_up_min_vertices) + ")");
  if (!(options.slim_tolerance >= 0.0) || !std::isfinite(options.slim_tolerance))
    throw Error(ErrorCode::invalid_option, "slim_tolerance must be finite and >= 0 (got " +
                                               std::to_string(options.slim_tolerance) + ")");

  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const FacesByRegion groups = group_faces_by_region(mesh, region);
  const int k = groups.regions();

  ParameterizeResult result;
  result.charts = static_cast<std::size_t>(k);
  if (k == 0) return result;

  const int count = only ? static_cast<int>(only->size()) : k;
  if (only) {
    result.charts = only->size();
    for (int r : *only)
      if (r < 0 || r >= k)
        throw Error(ErrorCode::invalid_option, "parameterize_regions: region " + std::to_string(r) +
                                                   " is not in 0.." + std::to_string(k - 1));
  }

  // Scratch of mesh size, stamped with the region id (never cleared). A face and a boundary
  // halfedge belong to one region, so the threads share these; vertices are shared between
  // regions, so each thread stamps its own (ChartWorker).
  std::vector<int> h_stamp(mesh.n_halfedges(), -1);  // boundary halfedge already walked
  std::vector<int> f_stamp(mesh.n_faces(), -1);      // face reached by the connectivity search
  const std::size_t step_limit = mesh.n_halfedges() + 1;
  auto in_region = [&](HalfedgeHandle h, int r) {
    return !mesh.is_boundary(h) && region[mesh.face_handle(h)] == r;
  };

  // One chart, from the region's faces to its corners' UVs. Touches only the region's own faces,
  // halfedges and UVs, and the worker's buffers: charts run on any thread in any order, and each
  // one's UVs and counts do not depend on which.
  auto unwrap = [&](int r, ChartWorker& w, ChartOutcome& out) {
    std::vector<int>& v_stamp = w.v_stamp;    // vertex belongs to the current region
    std::vector<int>& v_bstamp = w.v_bstamp;  // vertex is on the current boundary loop
    std::vector<int>& v_local = w.v_local;    // local index (valid when v_stamp == r)
    Chart& chart = w.chart;
    Workspace& ws = w.ws;
    std::vector<Vec2>& local_uv = w.local_uv;
    ParameterizeResult& res = out.counts;
    auto count_flips = [&](const std::vector<Vec2>& q) {
      std::size_t flips = 0;
      for (const auto& t : chart.triangles)
        if (signed_area(q[t[0]], q[t[1]], q[t[2]]) < 0.0) ++flips;
      return flips;
    };
    auto usable_map = [&](const std::vector<Vec2>& q) {
      double area = 0.0;
      for (const Vec2& p : q)
        if (!(std::abs(p[0]) < kMaxUv) || !(std::abs(p[1]) < kMaxUv)) return false;
      for (const auto& t : chart.triangles)
        area += std::abs(signed_area(q[t[0]], q[t[1]], q[t[2]]));
      return area > 0.0 && std::isfinite(area);
    };
    auto fall_back_to_tutte = [&](BoundaryShape shape) {
      param::tutte(chart, shape, ws, local_uv);
      ++res.fallbacks;
      ++res.fallbacks_to_tutte;
    };
    const auto chart_begin = std::chrono::steady_clock::now();
    const int* faces = groups.faces.data() + groups.start[r];
    const int nf = groups.start[r + 1] - groups.start[r];

    // 1. Vertices and boundary halfedges of the region.
    w.region_vertices.clear();
    w.boundary_halfedges.clear();
    for (int i = 0; i < nf; ++i) {
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
        const VertexHandle v = mesh.to_vertex_handle(h);
        if (v_stamp[v.idx()] != r) {
          v_stamp[v.idx()] = r;
          w.region_vertices.push_back(v);
        }
        if (!in_region(mesh.opposite_halfedge_handle(h), r)) w.boundary_halfedges.push_back(h);
      }
    }
    if (w.boundary_halfedges.empty()) not_a_disk(r, "no boundary: closed surface");

    // 2. Walk the boundary loops. Loop order: vertex i is from_vertex of the i-th halfedge; the
    // region's faces lie to the left, so increasing angle on the circle is counter-clockwise.
    w.boundary.clear();
    chart.boundary_length.clear();
    int loops = 0;
    for (HalfedgeHandle h0 : w.boundary_halfedges) {
      if (h_stamp[h0.idx()] == r) continue;
      ++loops;
      HalfedgeHandle h = h0;
      std::size_t steps = 0;
      do {
        if (h_stamp[h.idx()] == r || ++steps > step_limit)
          throw Error(ErrorCode::topology,
                      "region " + std::to_string(r) +
                          ": boundary walk does not close (non-manifold mesh?)");
        h_stamp[h.idx()] = r;
        const VertexHandle v = mesh.from_vertex_handle(h);
        if (v_bstamp[v.idx()] == r)
          not_a_disk(r, "boundary vertex " + std::to_string(v.idx()) + " is visited twice");
        v_bstamp[v.idx()] = r;
        if (loops == 1) {
          v_local[v.idx()] = static_cast<int>(w.boundary.size());
          w.boundary.push_back(v);
          chart.boundary_length.push_back(mesh.calc_edge_length(h));
        }
        // Next boundary halfedge out of to_vertex(h): rotate inside the region around it.
        HalfedgeHandle next = mesh.next_halfedge_handle(h);
        while (in_region(mesh.opposite_halfedge_handle(next), r)) {
          next = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(next));
          if (++steps > step_limit)
            throw Error(ErrorCode::topology,
                        "region " + std::to_string(r) + ": boundary walk does not close");
        }
        h = next;
      } while (h != h0);
    }
    if (loops != 1) not_a_disk(r, std::to_string(loops) + " boundary loops");

    // 3. Edge-connected, Euler characteristic 1.
    w.stack.assign(1, faces[0]);
    f_stamp[faces[0]] = r;
    int reached = 0;
    while (!w.stack.empty()) {
      const int f = w.stack.back();
      w.stack.pop_back();
      ++reached;
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) {
        const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
        if (!in_region(o, r)) continue;
        const int g = mesh.face_handle(o).idx();
        if (f_stamp[g] != r) {
          f_stamp[g] = r;
          w.stack.push_back(g);
        }
      }
    }
    if (reached != nf) not_a_disk(r, "not edge-connected");
    const long long n_edges = (3LL * nf + static_cast<long long>(w.boundary_halfedges.size())) / 2;
    const long long chi = static_cast<long long>(w.region_vertices.size()) - n_edges + nf;
    if (chi != 1) not_a_disk(r, "Euler characteristic " + std::to_string(chi));

    // 4. The chart in local numbering: boundary 0..nb-1 in loop order, then interior vertices.
    chart.region = r;
    chart.nb = static_cast<int>(w.boundary.size());
    chart.points.clear();
    for (VertexHandle v : w.boundary) chart.points.push_back(mesh.point(v));
    for (VertexHandle v : w.region_vertices) {
      if (v_bstamp[v.idx()] == r) continue;
      v_local[v.idx()] = static_cast<int>(chart.points.size());
      chart.points.push_back(mesh.point(v));
    }
    chart.triangles.resize(static_cast<std::size_t>(nf));
    for (int i = 0; i < nf; ++i) {
      const HalfedgeHandle h0 = mesh.halfedge_handle(FaceHandle(faces[i]));
      const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
      const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
      chart.triangles[i] = {v_local[mesh.to_vertex_handle(h0).idx()],
                            v_local[mesh.to_vertex_handle(h1).idx()],
                            v_local[mesh.to_vertex_handle(h2).idx()]};
    }
    local_uv.assign(chart.points.size(), Vec2(0, 0));

    // 5. The chart's UVs by the requested method; failures fall back (and are counted).
    std::string& why = w.why;
    switch (options.method) {
      case ParamMethod::tutte:
        param::tutte(chart, options.boundary, ws, local_uv);
        break;
      case ParamMethod::mvc:
        place_boundary(chart, options.boundary, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why))
          fall_back_to_tutte(options.boundary);
        break;
      case ParamMethod::harmonic: {
        place_boundary(chart, options.boundary, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::cotangent, ws, local_uv, why)) {
          fall_back_to_tutte(options.boundary);
          break;
        }
        const std::size_t flips = count_flips(local_uv);
        if (flips == 0 || !options.harmonic_fallback) break;
        res.harmonic_flips_replaced += flips;
        if (solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why)) {
          ++res.fallbacks;
          ++res.fallbacks_to_mvc;
        } else {
          fall_back_to_tutte(options.boundary);
        }
        break;
      }
      case ParamMethod::lscm:
        if (!param::solve_lscm(chart, ws, local_uv)) fall_back_to_tutte(BoundaryShape::circle);
        break;
      case ParamMethod::arap: {
        // Bijective start: mean value on the circle (Tutte if that fails), scaled to the chart's
        // 3D area so that the rigid energy compares like with like.
        // The ellipse start when a fitted boundary is asked for (closer to the chart's shape;
        // from the rounded start, whose corners ARAP's free boundary does not keep, it ends
        // with higher angle distortion), else the circle: never the square (its collapsed
        // triangles could not unfold without a flip).
        const BoundaryShape start =
            options.boundary == BoundaryShape::ellipse || options.boundary == BoundaryShape::rounded
                ? BoundaryShape::ellipse
                : BoundaryShape::circle;
        place_boundary(chart, start, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why))
          param::tutte(chart, start, ws, local_uv);
        double area3 = 0.0, area_uv = 0.0;
        for (const auto& t : chart.triangles) {
          area3 += 0.5 * OpenMesh::cross(chart.points[t[1]] - chart.points[t[0]],
                                         chart.points[t[2]] - chart.points[t[0]])
                             .norm();
          area_uv += signed_area(local_uv[t[0]], local_uv[t[1]], local_uv[t[2]]);
        }
        const double scale = std::sqrt(area3 / area_uv);
        if (area3 > 0.0 && area_uv > 0.0 && std::isfinite(scale))
          for (Vec2& q : local_uv) q *= scale;
        ArapStats stats;
        const bool ok = param::run_arap(chart, options, ws, local_uv, stats);
        res.arap_iterations += stats.iterations;
        res.arap_step_halvings += stats.halvings;
        res.arap_rejected_steps += stats.rejected;
        if (!ok) fall_back_to_tutte(BoundaryShape::circle);
        break;
      }
      case ParamMethod::slim: {
        // Bijective start: mean value on the ellipse (Tutte if that fails); run_slim scales it.
        const BoundaryShape start =
            options.boundary == BoundaryShape::square
                ? BoundaryShape::circle
                : (options.boundary == BoundaryShape::rounded ? BoundaryShape::ellipse
                                                              : options.boundary);
        bool warm = false;
        if (options.warm_start) {
          for (int i = 0; i < nf; ++i) {
            HalfedgeHandle h = mesh.halfedge_handle(FaceHandle(faces[i]));
            for (int c = 0; c < 3; ++c, h = mesh.next_halfedge_handle(h))
              local_uv[chart.triangles[i][c]] = uv[h];
          }
          warm = true;
          for (const auto& t : chart.triangles)
            if (!(signed_area(local_uv[t[0]], local_uv[t[1]], local_uv[t[2]]) > 0.0)) {
              warm = false;
              break;
            }
        }
        if (!warm) {
          place_boundary(chart, start, ws, local_uv);
          const int amg_min = options.slim_solver == SlimSolver::amg ? 0
                              : options.slim_solver == SlimSolver::direct
                                  ? param::kNoAmg
                                  : options.slim_amg_start_min_vertices;
          if (!solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why, amg_min))
            param::tutte(chart, start, ws, local_uv);
          param::release_fixed_boundary(ws, kReleaseTriplets);
        }
        const auto begin = std::chrono::steady_clock::now();
        const bool ok = param::run_slim(chart, options, ws, local_uv, out.slim);
        out.optimize_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        if (!ok) fall_back_to_tutte(BoundaryShape::circle);
        break;
      }
    }

    // 5b. Whatever the method returned must be a usable map: finite UVs, well inside double's
    // range, with a positive finite UV area (a collapsed chart cannot be packed at one texel
    // density). Otherwise: mean value on the same boundary, then Tutte on the circle (which
    // throws only for non-finite input).
    if (!usable_map(local_uv)) {
      place_boundary(chart, options.boundary, ws, local_uv);
      if (options.method != ParamMethod::mvc &&
          solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why) &&
          usable_map(local_uv)) {
        ++res.fallbacks;
        ++res.fallbacks_to_mvc;
      } else {
        fall_back_to_tutte(BoundaryShape::circle);
      }
    }

    // 6. Write the corners, classify the triangles.
    w.areas.resize(static_cast<std::size_t>(nf));
    double chart_area = 0.0;
    for (int i = 0; i < nf; ++i) {
      const HalfedgeHandle h0 = mesh.halfedge_handle(FaceHandle(faces[i]));
      const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
      const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
      const std::array<int, 3>& t = chart.triangles[i];
      const Vec2 a = local_uv[t[0]], b = local_uv[t[1]], c = local_uv[t[2]];
      uv[h0] = a;
      uv[h1] = b;
      uv[h2] = c;
      w.areas[i] = signed_area(a, b, c);
      chart_area += std::abs(w.areas[i]);
    }
    const double threshold = kDegenerateRelArea * chart_area;
    for (int i = 0; i < nf; ++i) {
      if (w.areas[i] < 0.0) ++res.flipped_triangles;
      if (std::abs(w.areas[i]) <= threshold) ++res.degenerate_triangles;
    }
    out.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - chart_begin).count();
  };

  // Largest charts first, so that no thread is left with a big one at the end; the order does
  // not change any chart's result.
  std::vector<int> order(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) order[i] = i;
  auto chart_faces = [&](int i) {
    const int r = only ? (*only)[i] : i;
    return groups.start[r + 1] - groups.start[r];
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return chart_faces(a) > chart_faces(b); });
  std::vector<ChartOutcome> outcomes(static_cast<std::size_t>(count));
  auto run = [&](int i, ChartWorker& w) {
    const int slot = order[i];
    try {
      unwrap(only ? (*only)[slot] : slot, w, outcomes[slot]);
    } catch (...) {
      outcomes[slot].error = std::current_exception();
    }
  };
  const int threads = detail::thread_count(options.threads, count);
  const int pool = detail::thread_count(options.threads, std::numeric_limits<int>::max());
  // A chart with most of the faces runs first and alone, its solver's passes on every thread
  // (amg.hpp; the bits do not depend on the threads): over charts, one thread would carry it
  // while the others finish the small ones and wait.
  int alone = 0;
  if (pool > 1 && count > 0) {
    long long total = 0;
    for (int i = 0; i < count; ++i) total += chart_faces(i);
    const long long largest = chart_faces(order[0]);
    if (count == 1 || (largest >= kAloneMinFaces && 3 * largest >= 2 * total)) alone = 1;
  }
  const auto loop_begin = std::chrono::steady_clock::now();
  if (threads == 1 || alone == 1) {  // no OpenMP team over charts for the first one(s)
    ChartWorker w(mesh.n_vertices());
    w.ws.set_threads(alone == 1 ? pool : 1);
    for (int i = 0; i < (threads == 1 ? count : alone); ++i) run(i, w);
  }
  if (threads > 1 && alone < count) {
#pragma omp parallel num_threads(threads)
    {
      ChartWorker w(mesh.n_vertices());
#pragma omp for schedule(dynamic, 1)
      for (int i = alone; i < count; ++i) run(i, w);
    }
  }
  const double loop_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_begin).count();

  // Counts in chart order (the energies are floating-point sums): the same for any thread count.
  // The first failed chart's error, as a serial loop would have thrown it.
  param::SlimStats slim_stats;
  double chart_seconds = 0.0, optimize_seconds = 0.0;
  for (int slot = 0; slot < count; ++slot) {
    ChartOutcome& out = outcomes[static_cast<std::size_t>(slot)];
    if (out.error) std::rethrow_exception(out.error);
    if (out.slim.given_up > 0) result.slim_given_up.push_back(only ? (*only)[slot] : slot);
    accumulate(result, out.counts);  // out.counts.charts is 0: result.charts stays
    slim_stats += out.slim;
    chart_seconds += out.seconds;
    optimize_seconds += out.optimize_seconds;
  }
  // The optimization's share of the loop's wall time (the charts' own seconds add up to more
  // than the wall time when threads run them at once).
  result.optimize_seconds =
      chart_seconds > 0.0 ? loop_seconds * std::min(1.0, optimize_seconds / chart_seconds) : 0.0;
  result.slim_iterations = slim_stats.iterations;
  result.slim_halvings = slim_stats.halvings;
  result.slim_factorizations = slim_stats.factorizations;
  result.slim_guarded = slim_stats.guarded;
  result.slim_full_proxy = slim_stats.full_proxy;
  result.slim_amg_charts = slim_stats.amg_charts;
  result.slim_cg_iterations = slim_stats.cg_iterations;
  result.slim_amg_fallbacks = slim_stats.amg_fallbacks;
  result.slim_skipped = slim_stats.skipped;
  if (slim_stats.area > 0.0) {
    result.slim_energy_start = slim_stats.energy_start / slim_stats.area;
    result.slim_energy_end = slim_stats.energy_end / slim_stats.area;
  }
  return result;
}

}  // namespace

ParameterizeResult parameterize(Mesh& mesh, const ParameterizeOptions& options) {
  return parameterize_charts(mesh, options, nullptr);
}

void count_uv_triangles(Mesh& mesh, ParameterizeResult& result) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const FacesByRegion groups = group_faces_by_region(mesh, region);
  result.flipped_triangles = 0;
  result.degenerate_triangles = 0;
  std::vector<double> areas;
  for (int r = 0; r < groups.regions(); ++r) {
    const int* faces = groups.faces.data() + groups.start[r];
    const int nf = groups.start[r + 1] - groups.start[r];
    areas.resize(static_cast<std::size_t>(nf));
    double chart_area = 0.0;
    for (int i = 0; i < nf; ++i) {
      const auto h0 = mesh.halfedge_handle(OpenMesh::FaceHandle(faces[i]));
      const auto h1 = mesh.next_halfedge_handle(h0);
      const auto h2 = mesh.next_halfedge_handle(h1);
      areas[i] = signed_area(uv[h0], uv[h1], uv[h2]);
      chart_area += std::abs(areas[i]);
    }
    const double threshold = kDegenerateRelArea * chart_area;
    for (int i = 0; i < nf; ++i) {
      if (areas[i] < 0.0) ++result.flipped_triangles;
      if (std::abs(areas[i]) <= threshold) ++result.degenerate_triangles;
    }
  }
}

void accumulate(ParameterizeResult& total, const ParameterizeResult& r) {
  total.charts += r.charts;
  total.flipped_triangles += r.flipped_triangles;
  total.degenerate_triangles += r.degenerate_triangles;
  total.fallbacks += r.fallbacks;
  total.fallbacks_to_mvc += r.fallbacks_to_mvc;
  total.fallbacks_to_tutte += r.fallbacks_to_tutte;
  total.harmonic_flips_replaced += r.harmonic_flips_replaced;
  total.arap_iterations += r.arap_iterations;
  total.arap_step_halvings += r.arap_step_halvings;
  total.arap_rejected_steps += r.arap_rejected_steps;
  total.slim_iterations += r.slim_iterations;
  total.slim_halvings += r.slim_halvings;
  total.slim_factorizations += r.slim_factorizations;
  total.slim_guarded += r.slim_guarded;
  total.slim_full_proxy += r.slim_full_proxy;
  total.slim_amg_charts += r.slim_amg_charts;
  total.slim_cg_iterations += r.slim_cg_iterations;
  total.slim_amg_fallbacks += r.slim_amg_fallbacks;
  total.slim_skipped += r.slim_skipped;
  total.optimize_seconds += r.optimize_seconds;
}

ParameterizeResult parameterize_regions(Mesh& mesh, const ParameterizeOptions& options,
                                        const std::vector<int>& regions) {
  return parameterize_charts(mesh, options, &regions);
}

ParameterizeResult parameterize_tutte(Mesh& mesh, const ParameterizeOptions& options) {
  ParameterizeOptions tutte_options = options;
  tutte_options.method = ParamMethod::tutte;
  return parameterize(mesh, tutte_options);
}
}  // namespace diskify
