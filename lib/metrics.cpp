// Benchmark metrics of a UV mesh (shared/reference/metrics.md). The definitions and the
// treatment of degenerate faces are documented in include/diskify/metrics.hpp.
#include "diskify/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

#include "diskify/error.hpp"

namespace diskify {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t pair_key(int a, int b) {
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

std::uint64_t edge_key(int a, int b) {
  return a < b ? pair_key(a, b) : pair_key(b, a);
}

double triangle_area(const UvMesh& m, const std::array<int, 3>& t) {
  const Vec3 a = m.points[t[0]], b = m.points[t[1]], c = m.points[t[2]];
  return 0.5 * ((b - a) % (c - a)).norm();
}

/// Twice the signed area of a UV triangle (positive when counter-clockwise).
double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), std::size_t(0));
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

/// A triangle that takes part in charts: three distinct, present UV indices.
bool chart_triangle(const std::array<int, 3>& t) {
  return t[0] >= 0 && t[1] >= 0 && t[2] >= 0 && t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

/// Chart label per triangle (components of triangles sharing a UV edge), -1 for triangles that
/// are not chart triangles; labels are numbered in order of their first triangle.
struct Charts {
  std::vector<int> label;
  std::size_t count = 0;
};

Charts label_charts(const UvMesh& m) {
  const std::size_t n = m.triangles.size();
  UnionFind sets(n);
  std::unordered_map<std::uint64_t, std::size_t> first;
  first.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = m.uv_triangles[i];
    if (!chart_triangle(t)) continue;
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = first.emplace(edge_key(t[k], t[(k + 1) % 3]), i);
      if (!inserted) sets.unite(i, it->second);
    }
  }
  Charts c;
  c.label.assign(n, -1);
  std::vector<int> label_of_root(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!chart_triangle(m.uv_triangles[i])) continue;
    int& l = label_of_root[sets.find(i)];
    if (l < 0) l = static_cast<int>(c.count++);
    c.label[i] = l;
  }
  return c;
}

/// How many charts are disks, counted on the UV mesh itself (vertices = uv indices): a chart is
/// a disk iff every UV edge lies in at most two of its triangles, V - E + F = 1 and its boundary
/// edges (in one triangle) form exactly one connected loop.
///
/// Why that suffices: with every edge in at most two triangles, giving each vertex one copy per
/// fan (triangles around it, connected through edges at it) turns the chart into a connected
/// manifold M with boundary, and every vertex with f > 1 fans adds f - 1 to chi(M), so
/// chi(chart) <= chi(M). chi(M) = 2 only for the sphere, which has no boundary; a pinched chart
/// with chi = 1 therefore comes from a sphere and has no boundary loop. Otherwise the chart is
/// M itself, and a surface with chi = 1 and a boundary is the disk (chi = 2 - 2g - b
/// orientable, 2 - k - b non-orientable).
std::size_t count_disk_charts(const UvMesh& m, const Charts& charts) {
  const std::size_t n = m.triangles.size(), k = charts.count;
  struct EdgeUse {
    int uses = 0;
    int triangle = -1, slot = -1;  // the first triangle and which of its edges this is
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(3 * n);
  // Vertices per chart: one node per distinct (chart, vertex); two charts may share a vt.
  std::unordered_map<std::uint64_t, std::size_t> node;
  node.reserve(3 * n);
  std::vector<long long> v_count(k, 0), e_count(k, 0), f_count(k, 0), loops(k, 0);
  std::vector<char> non_manifold(k, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = charts.label[i];
    if (c < 0) continue;
    ++f_count[std::size_t(c)];
    const auto& t = m.uv_triangles[i];
    for (int s = 0; s < 3; ++s) {
      EdgeUse& e = edges[edge_key(t[s], t[(s + 1) % 3])];
      if (e.uses++ == 0) e.triangle = static_cast<int>(i), e.slot = s;
      if (node.emplace(pair_key(c, t[s]), node.size()).second) ++v_count[std::size_t(c)];
    }
  }
  UnionFind boundary(node.size());
  std::vector<std::size_t> boundary_nodes;
  for (const auto& [key, e] : edges) {
    const int c = charts.label[std::size_t(e.triangle)];
    ++e_count[std::size_t(c)];
    if (e.uses > 2) non_manifold[std::size_t(c)] = 1;
    if (e.uses != 1) continue;
    const auto& t = m.uv_triangles[std::size_t(e.triangle)];
    const std::size_t a = node.at(pair_key(c, t[e.slot]));
    boundary.unite(a, node.at(pair_key(c, t[(e.slot + 1) % 3])));
    boundary_nodes.push_back(a);
  }
  // One loop per boundary component; a node belongs to one chart, so roots do too.
  std::vector<int> chart_of_node(node.size(), -1);
  for (const auto& [key, id] : node) chart_of_node[id] = static_cast<int>(key >> 32);
  std::vector<char> counted(node.size(), 0);
  for (std::size_t a : boundary_nodes) {
    const std::size_t root = boundary.find(a);
    if (counted[root]) continue;
    counted[root] = 1;
    ++loops[std::size_t(chart_of_node[root])];
  }
  std::size_t disks = 0;
  for (std::size_t c = 0; c < k; ++c)
    if (!non_manifold[c] && v_count[c] - e_count[c] + f_count[c] == 1 && loops[c] == 1) ++disks;
  return disks;
}

/// The three corner angles of a triangle with side lengths a, b, c opposite corners 0, 1, 2,
/// by the law of cosines with the cosine clamped to [-1, 1]. All sides must be non-zero.
std::array<double, 3> corner_angles(double a, double b, double c) {
  auto angle = [](double opposite, double s, double t) {
    const double cosine = (s * s + t * t - opposite * opposite) / (2.0 * s * t);
    return std::acos(std::clamp(cosine, -1.0, 1.0));
  };
  return {angle(a, b, c), angle(b, c, a), angle(c, a, b)};
}

/// floor(a / b) for b > 0.
long long floor_div(long long a, long long b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/// Rasterized overlap (see evaluate() in metrics.hpp): pixels covered twice / pixels covered.
/// Bounding box of the UVs the triangles use.
struct UvBox {
  double umin = kInf, vmin = kInf, umax = -kInf, vmax = -kInf;
};

UvBox uv_box(const UvMesh& m) {
  UvBox b;
  for (const auto& t : m.uv_triangles)
    for (int c : t) {
      const Vec2& p = m.uvs[std::size_t(c)];
      b.umin = std::min(b.umin, p[0]), b.umax = std::max(b.umax, p[0]);
      b.vmin = std::min(b.vmin, p[1]), b.vmax = std::max(b.vmax, p[1]);
    }
  return b;
}

double raster_overlap(const UvMesh& m, const UvBox& box, int resolution) {
  const double umin = box.umin, vmin = box.vmin, umax = box.umax, vmax = box.vmax;
  const double longer = std::max(umax - umin, vmax - vmin);
  if (!(longer > 0.0)) return 0.0;
  const double pixel = longer / resolution;
  auto cells = [&](double extent) {
    return std::clamp(static_cast<long long>(std::ceil(extent / pixel)), 1LL,
                      static_cast<long long>(resolution));
  };
  const long long width = cells(umax - umin), height = cells(vmax - vmin);
  constexpr long long kSub = 1LL << 16;  // fixed-point steps per pixel
  auto fixed = [&](double x, double origin) {
    return static_cast<long long>(std::llround((x - origin) / pixel * double(kSub)));
  };
  std::vector<std::uint8_t> count(static_cast<std::size_t>(width * height), 0);
  for (const auto& t : m.uv_triangles) {
    long long x[3], y[3];
    for (int k = 0; k < 3; ++k) {
      x[k] = fixed(m.uvs[std::size_t(t[k])][0], umin);
      y[k] = fixed(m.uvs[std::size_t(t[k])][1], vmin);
    }
    // |coordinates| <= 16384 * 2^16 = 2^30, so every product below fits in 62 bits.
    const long long area2 = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area2 == 0) continue;
    if (area2 < 0) std::swap(x[1], x[2]), std::swap(y[1], y[2]);  // counter-clockwise
    // Pixel (i, j) has its center at ((i + 1/2) kSub, (j + 1/2) kSub).
    auto first_cell = [&](long long lo) {
      return std::max(0LL, (lo - kSub / 2 + kSub - 1) / kSub);  // lo >= 0
    };
    auto last_cell = [&](long long hi, long long n) {
      return hi < kSub / 2 ? -1 : std::min(n - 1, (hi - kSub / 2) / kSub);
    };
    const long long i0 = first_cell(std::min({x[0], x[1], x[2]}));
    const long long i1 = last_cell(std::max({x[0], x[1], x[2]}), width);
    const long long j0 = first_cell(std::min({y[0], y[1], y[2]}));
    const long long j1 = last_cell(std::max({y[0], y[1], y[2]}), height);
    long long dx[3], dy[3];
    bool owns[3];
    for (int k = 0; k < 3; ++k) {
      dx[k] = x[(k + 1) % 3] - x[k];
      dy[k] = y[(k + 1) % 3] - y[k];
      // Tie rule for centers exactly on an edge: the edge pointing up (or left, if horizontal)
      // owns them. The reversed edge of a neighbour does not, so shared edges count once.
      owns[k] = dy[k] > 0 || (dy[k] == 0 && dx[k] < 0);
    }
    // Row by row, each edge test w(i) = A - dy kSub i (> 0, or = 0 if the edge owns ties) is
    // linear in the column i, so it bounds the row's span exactly in integers.
    for (long long j = j0; j <= j1; ++j) {
      const long long cy = j * kSub + kSub / 2;
      long long lo = i0, hi = i1;
      for (int k = 0; k < 3 && lo <= hi; ++k) {
        const long long a = dx[k] * (cy - y[k]) - dy[k] * (kSub / 2 - x[k]);
        if (dy[k] == 0) {
          if (!(a > 0 || (a == 0 && owns[k]))) hi = lo - 1;
        } else if (dy[k] > 0) {
          const long long step = dy[k] * kSub;  // w decreases by step per column
          hi = std::min(hi, owns[k] ? floor_div(a, step) : floor_div(a - 1, step));
        } else {
          const long long step = -dy[k] * kSub;  // w increases by step per column
          lo = std::max(lo, owns[k] ? -floor_div(a, step) : floor_div(-a, step) + 1);
        }
      }
      for (long long i = lo; i <= hi; ++i) {
        std::uint8_t& c = count[static_cast<std::size_t>(j * width + i)];
        if (c < 2) ++c;
      }
    }
  }
  std::size_t covered = 0, twice = 0;
  for (std::uint8_t c : count) {
    covered += c > 0 ? 1 : 0;
    twice += c > 1 ? 1 : 0;
  }
  return covered ? double(twice) / double(covered) : 0.0;
}

/// metrics.md's "Remeshed": the output must keep the input's v (positions within 1e-5) and f
/// (the same fan triangles, in order). Returns the first difference, or "".
std::string remeshed_reason(const Soup& input, const UvMesh& m) {
  if (input.n_vertices() != m.points.size())
    return std::to_string(m.points.size()) + " vertices, the input has " +
           std::to_string(input.n_vertices());
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const Vec3 d = m.points[v] - input.points[v];
    const double moved = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
    if (moved > 1e-5) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "vertex %zu moved by %.3g (> 1e-5)", v + 1, moved);
      return buf;
    }
  }
  std::size_t t = 0;
  auto corners = [](const std::array<int, 3>& c) {
    return std::to_string(c[0] + 1) + " " + std::to_string(c[1] + 1) + " " +
           std::to_string(c[2] + 1);
  };
  for (std::size_t f = 0; f < input.n_faces(); ++f) {
    const int* v = input.face(f);
    for (int i = 1; i + 1 < input.degree(f); ++i, ++t) {
      if (t >= m.triangles.size()) break;
      const std::array<int, 3> expect{v[0], v[i], v[i + 1]};
      if (m.triangles[t] != expect)
        return "triangle " + std::to_string(t + 1) + " is f " + corners(m.triangles[t]) +
               ", the input's is f " + corners(expect);
    }
  }
  std::size_t expected = 0;
  for (std::size_t f = 0; f < input.n_faces(); ++f)
    expected += std::size_t(std::max(0, input.degree(f) - 2));
  if (expected != m.triangles.size())
    return std::to_string(m.triangles.size()) + " triangles, the input has " +
           std::to_string(expected);
  return "";
}

void check_consistent(const UvMesh& m) {
  auto bad = [](const std::string& what) {
    throw Error(ErrorCode::invalid_input, "UV mesh: " + what);
  };
  if (m.uv_triangles.size() != m.triangles.size())
    bad(std::to_string(m.triangles.size()) + " triangles but " +
        std::to_string(m.uv_triangles.size()) + " UV triangles");
  const long long nv = static_cast<long long>(m.points.size());
  const long long nt = static_cast<long long>(m.uvs.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (m.triangles[i][k] < 0 || m.triangles[i][k] >= nv)
        bad("triangle " + std::to_string(i) + " has vertex index " +
            std::to_string(m.triangles[i][k]) + " of " + std::to_string(nv));
      if (m.uv_triangles[i][k] < -1 || m.uv_triangles[i][k] >= nt)
        bad("triangle " + std::to_string(i) + " has uv index " +
            std::to_string(m.uv_triangles[i][k]) + " of " + std::to_string(nt));
    }
}

void set_not_computed(Metrics& r) {
  for (double* x : {&r.area_discrepancy, &r.angle_discrepancy, &r.flipped, &r.max_area_distortion,
                    &r.max_angle_distortion, &r.symmetric_dirichlet, &r.cut_length, &r.overlap,
                    &r.utilization, &r.bbox_utilization})
    *x = kNaN;
}

}  // namespace

double benchmark_cut_length(const UvMesh& m) {
  double area = 0.0;
  for (const auto& t : m.triangles) area += triangle_area(m, t);
  if (!(area > 0.0)) return 0.0;
  std::unordered_map<std::uint64_t, int> edges3d, edges_uv;
  edges3d.reserve(3 * m.triangles.size());
  edges_uv.reserve(3 * m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ++edges3d[edge_key(m.triangles[i][k], m.triangles[i][(k + 1) % 3])];
      ++edges_uv[edge_key(m.uv_triangles[i][k], m.uv_triangles[i][(k + 1) % 3])];
    }
  double length = 0.0;
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[i][k], b = m.triangles[i][(k + 1) % 3];
      if (edges_uv[edge_key(m.uv_triangles[i][k], m.uv_triangles[i][(k + 1) % 3])] != 1) continue;
      if (edges3d[edge_key(a, b)] == 1) continue;  // a boundary of the input itself
      length += (m.points[a] - m.points[b]).norm();
    }
  return 0.5 * length / std::sqrt(area);
}

std::size_t count_charts(const UvMesh& m) {
  return label_charts(m).count;
}

const char* to_string(EvalFailure failure) {
  switch (failure) {
    case EvalFailure::none:
      return "none";
    case EvalFailure::missing_output:
      return "missing output";
    case EvalFailure::no_faces:
      return "no faces";
    case EvalFailure::missing_uvs:
      return "missing UVs";
    case EvalFailure::non_finite_uv:
      return "non-finite UV";
    case EvalFailure::zero_uv_area:
      return "zero UV area";
    case EvalFailure::zero_mesh_area:
      return "zero 3D area";
  }
  return "unknown";
}

Metrics evaluate(const Soup& input, const UvMesh& m, const EvaluateOptions& options) {
  if (options.overlap_resolution < 0 || options.overlap_resolution > 16384)
    throw Error(ErrorCode::invalid_option, "overlap resolution must be in 0 .. 16384 (got " +
                                               std::to_string(options.overlap_resolution) + ")");
  check_consistent(m);
  Metrics r;
  r.vertices = m.points.size();
  r.uvs = m.uvs.size();
  r.triangles = m.triangles.size();
  r.remeshed_reason = remeshed_reason(input, m);
  r.remeshed = !r.remeshed_reason.empty();
  auto fail = [&](EvalFailure failure, std::string why) {
    r.failed = true;
    r.failure = failure;
    r.failure_reason = std::string(to_string(failure)) + ": " + why;
    set_not_computed(r);
    return r;
  };

  // Failures, in the order of metrics.md (plus missing UVs before anything reads them).
  if (m.triangles.empty()) return fail(EvalFailure::no_faces, "the UV mesh has no faces");
  {
    std::size_t missing = 0, first = 0;
    for (std::size_t i = 0; i < m.uv_triangles.size(); ++i)
      for (int c : m.uv_triangles[i])
        if (c < 0 && missing++ == 0) first = i;
    if (missing)
      return fail(EvalFailure::missing_uvs, std::to_string(missing) +
                                                " face corners have no texture coordinate (first "
                                                "in triangle " +
                                                std::to_string(first + 1) + ")");
  }
  for (std::size_t t = 0; t < m.uvs.size(); ++t)
    if (!std::isfinite(m.uvs[t][0]) || !std::isfinite(m.uvs[t][1])) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "vt %zu is (%g, %g)", t + 1, m.uvs[t][0], m.uvs[t][1]);
      return fail(EvalFailure::non_finite_uv, buf);
    }
  const std::size_t n = m.triangles.size();
  std::vector<double> area3(n), area2_uv(n);
  double total3 = 0.0, total_uv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& u = m.uv_triangles[i];
    area3[i] = triangle_area(m, m.triangles[i]);
    area2_uv[i] =
        signed_area2(m.uvs[std::size_t(u[0])], m.uvs[std::size_t(u[1])], m.uvs[std::size_t(u[2])]);
    total3 += area3[i];
    total_uv += 0.5 * std::abs(area2_uv[i]);
  }
  if (!(total_uv >= 1e-8)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "total UV area %.3g < 1e-8", total_uv);
    return fail(EvalFailure::zero_uv_area, buf);
  }
  if (!(total3 > 0.0)) return fail(EvalFailure::zero_mesh_area, "every face has zero 3D area");

  // Per face, on the normalized mesh and UVs. J is computed from the raw coordinates in the
  // face's frame, then scaled by sqrt(A3 / Auv) (3D scaled by 1/sqrt(A3), UV by 1/sqrt(Auv)).
  const double jacobian_scale = std::sqrt(total3 / total_uv);
  constexpr double kTwoPi = 6.283185307179586476925;
  double area_sum = 0.0, angle_sum = 0.0, dirichlet = 0.0, max_area = 0.0, max_angle = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& tv = m.triangles[i];
    const auto& tu = m.uv_triangles[i];
    const Vec3 p[3] = {m.points[std::size_t(tv[0])], m.points[std::size_t(tv[1])],
                       m.points[std::size_t(tv[2])]};
    const Vec2 q[3] = {m.uvs[std::size_t(tu[0])], m.uvs[std::size_t(tu[1])],
                       m.uvs[std::size_t(tu[2])]};
    const double a3 = area3[i] / total3;
    const double auv = 0.5 * std::abs(area2_uv[i]) / total_uv;
    area_sum += std::abs(auv - a3);

    // Angle discrepancy: side k is opposite corner k.
    const double s3[3] = {(p[1] - p[2]).norm(), (p[2] - p[0]).norm(), (p[0] - p[1]).norm()};
    const double suv[3] = {(q[1] - q[2]).norm(), (q[2] - q[0]).norm(), (q[0] - q[1]).norm()};
    double angle_error = 0.0;
    if (std::min({s3[0], s3[1], s3[2], suv[0], suv[1], suv[2]}) == 0.0) {
      angle_error = 3.0 * kTwoPi;  // a zero-length side: 2 pi for each corner
    } else {
      const auto t3 = corner_angles(s3[0], s3[1], s3[2]);
      const auto tuv = corner_angles(suv[0], suv[1], suv[2]);
      for (int k = 0; k < 3; ++k) angle_error += std::abs(t3[k] - tuv[k]);
    }
    angle_sum += a3 * angle_error;

    if (a3 == 0.0) {
      ++r.degenerate_faces;
      continue;
    }
    // Max area distortion: auv/a3 + a3/auv - 2 = (auv - a3)^2 / (auv a3).
    if (auv == 0.0) {
      ++r.zero_uv_faces;
      max_area = kInf;
    } else {
      max_area = std::max(max_area, (auv - a3) * (auv - a3) / (auv * a3));
    }
    // Jacobian in the frame (b1 along p1 - p0, b2 towards p2): corners (0,0), (l,0), (x2,y2).
    const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double l = e1.norm();
    const double x2 = (e2 | e1) / l, y2 = 2.0 * area3[i] / l;
    const Vec2 d1 = q[1] - q[0], d2 = q[2] - q[0];
    const double j00 = d1[0] / l, j10 = d1[1] / l;
    const double j01 = (d2[0] - j00 * x2) / y2, j11 = (d2[1] - j10 * x2) / y2;
    const double a = jacobian_scale * j00, b = jacobian_scale * j01;
    const double c = jacobian_scale * j10, d = jacobian_scale * j11;
    // det J = (signed normalized UV area) / a3: exactly 0 when the UV area is, and its sign is
    // the UV winding (the frame of the 3D face is counter-clockwise by construction).
    const double det = std::copysign(auv, area2_uv[i]) / a3;
    if (det < 0.0) ++r.flipped_faces;
    // Singular values: sigma1 = Q + R, sigma2 = |Q - R| with Q = |conformal part|, R =
    // |anti-conformal part|; sigma1 sigma2 = |det|. Hence
    // sigma1/sigma2 + sigma2/sigma1 - 2 = (sigma1 - sigma2)^2 / |det| = 4 min(Q, R)^2 / |det|
    // and sigma1^-2 + sigma2^-2 = (sigma1^2 + sigma2^2) / det^2 with sigma1^2 + sigma2^2 = |J|_F^2.
    const double conformal = std::hypot(0.5 * (a + d), 0.5 * (c - b));
    const double anti = std::hypot(0.5 * (a - d), 0.5 * (c + b));
    const double frobenius2 = a * a + b * b + c * c + d * d;
    const double abs_det = std::abs(det);
    if (abs_det == 0.0) {
      max_angle = kInf;
      dirichlet = kInf;
    } else {
      const double small = std::min(conformal, anti);
      max_angle = std::max(max_angle, 4.0 * small * small / abs_det);
      dirichlet += 0.5 * a3 * (frobenius2 + frobenius2 / abs_det / abs_det);
    }
  }
  r.area_discrepancy = area_sum;
  r.angle_discrepancy = angle_sum;
  r.max_area_distortion = max_area;
  r.max_angle_distortion = max_angle;
  r.symmetric_dirichlet = dirichlet;
  const std::size_t with_area = n - r.degenerate_faces;
  const double p = with_area ? double(r.flipped_faces) / double(with_area) : 0.0;
  r.flipped = std::min(p, 1.0 - p);
  r.cut_length = benchmark_cut_length(m);

  const Charts charts = label_charts(m);
  r.charts = charts.count;
  r.disk_charts = count_disk_charts(m, charts);

  const UvBox box = uv_box(m);
  r.utilization = total_uv;  // the unit square has area 1
  r.bbox_utilization = total_uv / ((box.umax - box.umin) * (box.vmax - box.vmin));
  r.overlap =
      options.overlap_resolution > 0 ? raster_overlap(m, box, options.overlap_resolution) : kNaN;
  return r;
}

Metrics evaluate_obj(const Soup& input, const std::string& uv_obj_path,
                     const EvaluateOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(uv_obj_path, ec)) {
    Metrics r;
    r.failed = true;
    r.failure = EvalFailure::missing_output;
    r.failure_reason = std::string(to_string(r.failure)) + ": " + uv_obj_path + " does not exist";
    set_not_computed(r);
    return r;
  }
  return evaluate(input, read_uv_obj(uv_obj_path), options);
}

std::string summary_line(const Metrics& r) {
  if (r.failed) {
    std::string s = "FAILED (" + r.failure_reason + ")";
    if (r.failure != EvalFailure::missing_output)
      s += r.remeshed ? ", remeshed: " + r.remeshed_reason : ", v/f preserved";
    return s;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "charts %zu (%zu disks) area %.4g angle %.4g flipped %.3g%% max-area %.4g "
                "max-angle %.4g sym-dirichlet %.4g cut %.4g overlap %.3g%% utilization %.3g%% "
                "(bbox %.3g%%)",
                r.charts, r.disk_charts, r.area_discrepancy, r.angle_discrepancy, 100.0 * r.flipped,
                r.max_area_distortion, r.max_angle_distortion, r.symmetric_dirichlet, r.cut_length,
                100.0 * r.overlap, 100.0 * r.utilization, 100.0 * r.bbox_utilization);
  std::string s = buf;
  s += r.remeshed ? " remeshed (" + r.remeshed_reason + ")" : " v/f preserved";
  return s;
}

}  // namespace diskify
