// Tests of the parameterization methods of parameterize() (tutte, mvc, harmonic, lscm, arap) and
// of the boundary shapes. Charts are real disks: fixtures repaired and segmented, the disks of
// cut_to_disk, or hand-made region rules. Every count the library reports is recounted here from
// the UVs it wrote; exact answers are checked on planar disks.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "diskify/cut.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/mesh.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "fixtures.hpp"

namespace {

using checks::expect_error;
using checks::region_count;

using diskify::BoundaryShape;
using diskify::ErrorCode;
using diskify::Mesh;
using diskify::ParameterizeOptions;
using diskify::ParameterizeResult;
using diskify::ParamMethod;
using diskify::Soup;
using diskify::Vec2;
using diskify::Vec3;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

constexpr double kPi = 3.14159265358979323846;
const ParamMethod kAllMethods[] = {ParamMethod::tutte, ParamMethod::mvc,  ParamMethod::harmonic,
                                   ParamMethod::lscm,  ParamMethod::arap, ParamMethod::slim};

/// Deterministic generator for the jittered test meshes.
struct Lcg {
  std::uint64_t state;
  double next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / static_cast<double>(1ULL << 53);
  }
  double symmetric() { return 2.0 * next() - 1.0; }
};

Mesh repaired(const Soup& soup) {
  return diskify::repair(soup).mesh;
}

Mesh segmented(const Soup& soup) {
  Mesh mesh = repaired(soup);
  diskify::segment(mesh);
  return mesh;
}

void set_regions(Mesh& mesh, const std::function<int(int)>& rule) {
  auto region = diskify::face_region(mesh);
  for (FaceHandle f : mesh.faces()) region[f] = rule(f.idx());
}

ParameterizeOptions with(ParamMethod method, BoundaryShape boundary = BoundaryShape::circle) {
  ParameterizeOptions options;
  options.method = method;
  options.boundary = boundary;
  return options;
}

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

double face_uv_area(Mesh& mesh, FaceHandle f) {
  auto uv = diskify::halfedge_uv(mesh);
  const HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  return signed_area(uv[h0], uv[h1], uv[h2]);
}

/// The UV of (vertex, region) read from the corners, and the number of corners that disagree.
std::map<std::pair<int, int>, Vec2> chart_uvs(Mesh& mesh, int& inconsistent) {
  auto region = diskify::face_region(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  std::map<std::pair<int, int>, Vec2> out;
  inconsistent = 0;
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      auto [it, inserted] =
          out.emplace(std::make_pair(mesh.to_vertex_handle(h).idx(), region[f]), uv[h]);
      if (!inserted && !(it->second == uv[h])) ++inconsistent;
    }
  return out;
}

/// Independent recount of what parameterize() reports, from the UVs it wrote.
struct Recount {
  std::size_t flipped = 0, degenerate = 0, non_finite = 0;
  int inconsistent = 0;
  std::vector<std::size_t> flipped_per_region;
};

Recount recount(Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  Recount r;
  const int k = region_count(mesh);
  std::vector<double> total(static_cast<std::size_t>(k), 0.0);
  r.flipped_per_region.assign(static_cast<std::size_t>(k), 0);
  for (FaceHandle f : mesh.faces()) {
    total[region[f]] += std::abs(face_uv_area(mesh, f));
    for (HalfedgeHandle h : mesh.fh_range(f))
      if (!std::isfinite(uv[h][0]) || !std::isfinite(uv[h][1])) ++r.non_finite;
  }
  for (FaceHandle f : mesh.faces()) {
    const double a = face_uv_area(mesh, f);
    if (a < 0) {
      ++r.flipped;
      ++r.flipped_per_region[region[f]];
    }
    if (std::abs(a) <= 1e-14 * total[region[f]]) ++r.degenerate;
  }
  chart_uvs(mesh, r.inconsistent);
  return r;
}

/// The reported counts equal the recount; every UV is finite and every vertex has one UV per
/// chart. Returns the recount.
Recount check_truthful(Mesh& mesh, const ParameterizeResult& result) {
  const Recount r = recount(mesh);
  CHECK(result.charts == static_cast<std::size_t>(region_count(mesh)));
  CHECK(result.flipped_triangles == r.flipped);
  CHECK(result.degenerate_triangles == r.degenerate);
  CHECK(r.non_finite == 0);
  CHECK(r.inconsistent == 0);
  CHECK(result.fallbacks == result.fallbacks_to_mvc + result.fallbacks_to_tutte);
  return r;
}

/// Is v strictly inside its chart (mesh-interior, all faces in region r)?
bool chart_interior(Mesh& mesh, VertexHandle v, int r) {
  if (mesh.is_boundary(v)) return false;
  auto region = diskify::face_region(mesh);
  for (FaceHandle f : mesh.vf_range(v))
    if (region[f] != r) return false;
  return true;
}

double angle_between(const Vec3& a, const Vec3& b) {
  const double c = (a | b) / (a.norm() * b.norm());
  return std::acos(std::max(-1.0, std::min(1.0, c)));
}

/// Largest |sum_j w_ij (u_j - u_i)| / sum_j |w_ij| over the chart-interior vertices, with the
/// weights computed here from the 3D mesh: mean value (Floater) or cotangent.
double weighted_mean_residual(Mesh& mesh, bool mean_value) {
  int inconsistent = 0;
  const auto uvs = chart_uvs(mesh, inconsistent);
  double worst = 0.0;
  for (const auto& [key, ui] : uvs) {
    const VertexHandle v(key.first);
    const int r = key.second;
    if (!chart_interior(mesh, v, r)) continue;
    const Vec3 xi = mesh.point(v);
    Vec2 sum(0, 0);
    double norm = 0.0;
    for (HalfedgeHandle h : mesh.voh_range(v)) {
      const VertexHandle j = mesh.to_vertex_handle(h);
      const VertexHandle k = mesh.to_vertex_handle(mesh.next_halfedge_handle(h));
      const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
      const VertexHandle l = mesh.to_vertex_handle(mesh.next_halfedge_handle(o));
      double w;
      if (mean_value) {
        const double alpha = angle_between(mesh.point(j) - xi, mesh.point(k) - xi);
        const double beta = angle_between(mesh.point(j) - xi, mesh.point(l) - xi);
        w = (std::tan(alpha / 2) + std::tan(beta / 2)) / (mesh.point(j) - xi).norm();
      } else {
        const double gamma = angle_between(xi - mesh.point(k), mesh.point(j) - mesh.point(k));
        const double delta = angle_between(xi - mesh.point(l), mesh.point(j) - mesh.point(l));
        w = 0.5 * (1 / std::tan(gamma) + 1 / std::tan(delta));
      }
      sum += w * (uvs.at({j.idx(), r}) - ui);
      norm += std::abs(w);
    }
    worst = std::max(worst, sum.norm() / norm);
  }
  return worst;
}

/// Largest | |uv| - 1 | over chart-boundary vertices.
double circle_error(Mesh& mesh) {
  int inconsistent = 0;
  double worst = 0.0;
  for (const auto& [key, p] : chart_uvs(mesh, inconsistent))
    if (!chart_interior(mesh, VertexHandle(key.first), key.second))
      worst = std::max(worst, std::abs(p.norm() - 1.0));
  return worst;
}

/// The fixture categories, made into charts by repair + segment.
std::vector<std::pair<std::string, Soup>> chart_fixtures() {
  return {{"icosphere", fixtures::icosphere(3)},
          {"torus", fixtures::torus()},
          {"voxel torus (flat CAD faces)", fixtures::voxel_torus()},
          {"double torus", fixtures::double_torus()},
          {"pair of pants", fixtures::pair_of_pants()},
          {"open cylinder", fixtures::open_cylinder()},
          {"moebius", fixtures::moebius()},
          {"disk", fixtures::disk(10)},
          {"several components", fixtures::several_components()}};
}

/// Fit q ~ s R p + t (rotation R, no reflection; s = 1 when !similarity) by least squares and
/// return the largest residual divided by s (in the units of p), and the fitted s.
std::pair<double, double> procrustes(const std::vector<Vec2>& p, const std::vector<Vec2>& q,
                                     bool similarity) {
  Vec2 cp(0, 0), cq(0, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    cp += p[i];
    cq += q[i];
  }
  cp /= static_cast<double>(p.size());
  cq /= static_cast<double>(q.size());
  double a = 0, b = 0, pp = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 x = p[i] - cp, y = q[i] - cq;
    a += x[0] * y[0] + x[1] * y[1];
    b += x[0] * y[1] - x[1] * y[0];
    pp += x.sqrnorm();
  }
  const double s = similarity ? std::hypot(a, b) / pp : 1.0, t = std::atan2(b, a);
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 x = p[i] - cp;
    const Vec2 y(s * (std::cos(t) * x[0] - std::sin(t) * x[1]),
                 s * (std::sin(t) * x[0] + std::cos(t) * x[1]));
    worst = std::max(worst, (y + cq - q[i]).norm());
  }
  return {worst / s, s};
}

/// A planar disk in the plane z = 0 (xy per soup point), moved into a generic plane of 3D by a
/// rotation and a translation; the soup keeps the planar positions in `planar`.
Soup into_generic_plane(const Soup& flat) {
  Soup s = flat;
  // Rows of a rotation matrix (orthonormal: 0.36 0.48 -0.8 / -0.8 0.6 0 / 0.48 0.64 0.6).
  for (Vec3& p : s.points) {
    const Vec3 q = p;
    p = Vec3(0.36 * q[0] - 0.8 * q[1] + 0.48 * q[2] + 1.0,
             0.48 * q[0] + 0.6 * q[1] + 0.64 * q[2] - 2.0, -0.8 * q[0] + 0.6 * q[2] + 0.5);
  }
  return s;
}

/// Mesh vertex -> (planar position, UV), for a mesh built by repair from `flat` in one region.
void planar_and_uv(Mesh& mesh, const Soup& flat, std::vector<Vec2>& p, std::vector<Vec2>& q) {
  auto origin = diskify::vertex_origin(mesh);
  int inconsistent = 0;
  const auto uvs = chart_uvs(mesh, inconsistent);
  REQUIRE(inconsistent == 0);
  p.clear();
  q.clear();
  for (const auto& [key, uv] : uvs) {
    const Vec3 x = flat.points[origin[VertexHandle(key.first)]];
    p.push_back(Vec2(x[0], x[1]));
    q.push_back(uv);
  }
}

/// Rings 0..K around the origin: ring k has 6k points at radius k / K, the outer ring is the
/// regular 6K-gon on the unit circle (so arc-length placement on the circle puts every boundary
/// point at its own position, up to a rotation); inner points are jittered by up to
/// `jitter` / K. Consecutive rings are zipped by angle into counter-clockwise triangles.
Soup ring_disk(int rings, double jitter, std::uint64_t seed) {
  Soup s;
  Lcg rng{seed};
  std::vector<std::vector<int>> ring(static_cast<std::size_t>(rings) + 1);
  s.points.push_back(Vec3(0, 0, 0));
  ring[0] = {0};
  for (int k = 1; k <= rings; ++k)
    for (int j = 0; j < 6 * k; ++j) {
      const double a = 2 * kPi * j / (6 * k), radius = static_cast<double>(k) / rings;
      double dx = 0, dy = 0;
      if (k < rings) {
        dx = jitter / rings * rng.symmetric();
        dy = jitter / rings * rng.symmetric();
      }
      ring[k].push_back(static_cast<int>(s.points.size()));
      s.points.push_back(Vec3(radius * std::cos(a) + dx, radius * std::sin(a) + dy, 0));
    }
  for (int j = 0; j < 6; ++j) s.add_face({0, ring[1][j], ring[1][(j + 1) % 6]});
  for (int k = 2; k <= rings; ++k) {
    const int m0 = 6 * (k - 1), m1 = 6 * k;
    int a = 0, b = 0;
    while (a < m0 || b < m1) {
      const double next_inner = static_cast<double>(a + 1) / m0;
      const double next_outer = static_cast<double>(b + 1) / m1;
      if (b < m1 && (a >= m0 || next_outer <= next_inner)) {
        s.add_face({ring[k - 1][a % m0], ring[k][b % m1], ring[k][(b + 1) % m1]});
        ++b;
      } else {
        s.add_face({ring[k - 1][a % m0], ring[k][b % m1], ring[k - 1][(a + 1) % m0]});
        ++a;
      }
    }
  }
  return s;
}

/// An n x n grid, x stretched by 3, interior points jittered by up to 0.3: a planar disk that is
/// far from a circle.
Soup stretched_grid(int n, std::uint64_t seed) {
  Lcg rng{seed};
  return fixtures::grid(n, n, false, false, [&](int i, int j) {
    const bool boundary = i == 0 || j == 0 || i == n || j == n;
    const double dx = boundary ? 0 : 0.3 * rng.symmetric();
    const double dy = boundary ? 0 : 0.3 * rng.symmetric();
    return Vec3(3.0 * (i + dx), j + dy, 0.0);
  });
}

/// Every soup face has positive area in the xy plane.
bool planar_positive(const Soup& s) {
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    const int* v = s.face(f);
    const Vec3 &a = s.points[v[0]], &b = s.points[v[1]], &c = s.points[v[2]];
    if (!((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0)) return false;
  }
  return true;
}

/// A tube 24 around and `rings` deep, capped at the top: mean-value and Tutte maps squeeze the
/// deep rings geometrically toward the cap.
Soup finger(int rings) {
  Soup s = fixtures::open_cylinder(24, rings);
  const int apex = static_cast<int>(s.points.size());
  s.points.push_back(Vec3(0, 0, 0.25 * rings + 0.1));
  for (int i = 0; i < 24; ++i)
    s.add_face({i * (rings + 1) + rings, ((i + 1) % 24) * (rings + 1) + rings, apex});
  return s;
}

}  // namespace

TEST_CASE("methods: names round-trip, unknown names and bad options throw") {
  for (ParamMethod m : kAllMethods) CHECK(diskify::parse_param_method(diskify::to_string(m)) == m);
  CHECK(std::string(diskify::to_string(ParamMethod::mvc)) == "mvc");
  CHECK(std::string(diskify::to_string(ParamMethod::arap)) == "arap");
  for (BoundaryShape b : {BoundaryShape::circle, BoundaryShape::square, BoundaryShape::ellipse,
                          BoundaryShape::rounded})
    CHECK(diskify::parse_boundary_shape(diskify::to_string(b)) == b);
  CHECK(std::string(diskify::to_string(BoundaryShape::rounded)) == "rounded");
  CHECK(ParameterizeOptions{}.boundary == BoundaryShape::rounded);
  CHECK(std::string(diskify::to_string(BoundaryShape::square)) == "square");
  CHECK(std::string(diskify::to_string(BoundaryShape::ellipse)) == "ellipse");
  expect_error([] { diskify::parse_param_method("cotan"); }, ErrorCode::invalid_option, "'cotan'");
  expect_error([] { diskify::parse_param_method("MVC"); }, ErrorCode::invalid_option, "'MVC'");
  expect_error([] { diskify::parse_boundary_shape("disk"); }, ErrorCode::invalid_option, "'disk'");

  Mesh mesh = repaired(fixtures::disk(3));
  set_regions(mesh, [](int) { return 0; });
  ParameterizeOptions o = with(ParamMethod::arap);
  o.arap_iterations = -1;
  expect_error([&] { diskify::parameterize(mesh, o); }, ErrorCode::invalid_option,
               "arap_iterations");
  for (double tol :
       {-1e-3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    o = with(ParamMethod::arap);
    o.arap_tolerance = tol;
    expect_error([&] { diskify::parameterize(mesh, o); }, ErrorCode::invalid_option,
                 "arap_tolerance");
  }
  o = with(ParamMethod::tutte);
  o.method = static_cast<ParamMethod>(17);
  expect_error([&] { diskify::parameterize(mesh, o); }, ErrorCode::invalid_option, "method");
  o = with(ParamMethod::tutte);
  o.boundary = static_cast<BoundaryShape>(5);
  expect_error([&] { diskify::parameterize(mesh, o); }, ErrorCode::invalid_option, "boundary");
}

TEST_CASE("methods: tutte and mvc have no flipped or degenerate triangles on segmented fixtures") {
  for (const auto& [name, soup] : chart_fixtures()) {
    Mesh mesh = segmented(soup);
    for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc}) {
      INFO(name << ", " << diskify::to_string(m));
      const ParameterizeResult result = diskify::parameterize(mesh, with(m));
      check_truthful(mesh, result);
      CHECK(result.flipped_triangles == 0);
      CHECK(result.degenerate_triangles == 0);
      CHECK(result.fallbacks == 0);
      double min_area = std::numeric_limits<double>::infinity();
      for (FaceHandle f : mesh.faces()) min_area = std::min(min_area, face_uv_area(mesh, f));
      CHECK(min_area > 0.0);
      CHECK(circle_error(mesh) <= 1e-12);
      if (m == ParamMethod::mvc) CHECK(weighted_mean_residual(mesh, true) <= 1e-9);
    }
  }
}

TEST_CASE("methods: harmonic, lscm and arap report flips truthfully and never give NaN") {
  for (const auto& [name, soup] : chart_fixtures()) {
    Mesh mesh = segmented(soup);
    INFO(name);
    ParameterizeOptions raw = with(ParamMethod::harmonic);
    raw.harmonic_fallback = false;
    const ParameterizeResult harmonic = diskify::parameterize(mesh, raw);
    check_truthful(mesh, harmonic);
    CHECK(harmonic.fallbacks == 0);
    CHECK(weighted_mean_residual(mesh, false) <= 1e-9);  // really the cotangent Laplacian
    CHECK(circle_error(mesh) <= 1e-12);

    const ParameterizeResult safe = diskify::parameterize(mesh, with(ParamMethod::harmonic));
    check_truthful(mesh, safe);
    CHECK(safe.flipped_triangles == 0);  // flipped charts are redone with mvc
    CHECK(safe.harmonic_flips_replaced == harmonic.flipped_triangles);
    CHECK(safe.fallbacks_to_mvc <= safe.charts);

    const ParameterizeResult lscm = diskify::parameterize(mesh, with(ParamMethod::lscm));
    check_truthful(mesh, lscm);
    CHECK(lscm.fallbacks == 0);

    const ParameterizeResult arap = diskify::parameterize(mesh, with(ParamMethod::arap));
    check_truthful(mesh, arap);
    CHECK(arap.flipped_triangles == 0);  // from a bijective start, steps never invert
    CHECK(arap.fallbacks == 0);
    CHECK(arap.arap_iterations + arap.arap_rejected_steps > 0);
  }
}

TEST_CASE("methods: harmonic flips on an obtuse lifted grid; the fallback redoes it with mvc") {
  // A 5x5 grid with jittered, lifted interior points (seed 3790 of the test's generator): its
  // cotangent weights include negative ones and the harmonic map folds one triangle over
  // (by about 16% of the mean UV triangle area, far from rounding).
  Lcg rng{3790};
  const int n = 5;
  const Soup soup = fixtures::grid(n, n, false, false, [&](int i, int j) {
    const bool boundary = i == 0 || j == 0 || i == n || j == n;
    const double dx = boundary ? 0 : 0.4 * rng.symmetric();
    const double dy = boundary ? 0 : 0.4 * rng.symmetric();
    const double z = boundary ? 0 : 1.5 * rng.next();
    return Vec3(i + dx, j + dy, z);
  });
  Mesh mesh = repaired(soup);
  set_regions(mesh, [](int) { return 0; });
  ParameterizeOptions raw = with(ParamMethod::harmonic);
  raw.harmonic_fallback = false;
  const ParameterizeResult harmonic = diskify::parameterize(mesh, raw);
  const Recount r = check_truthful(mesh, harmonic);
  REQUIRE(harmonic.flipped_triangles > 0);
  CHECK(harmonic.fallbacks == 0);
  double min_area = 0, total = 0;
  for (FaceHandle f : mesh.faces()) {
    min_area = std::min(min_area, face_uv_area(mesh, f));
    total += std::abs(face_uv_area(mesh, f));
  }
  CHECK(min_area < -0.05 * total / static_cast<double>(mesh.n_faces()));
  CHECK(weighted_mean_residual(mesh, false) <= 1e-9);

  const ParameterizeResult safe = diskify::parameterize(mesh, with(ParamMethod::harmonic));
  check_truthful(mesh, safe);
  CHECK(safe.flipped_triangles == 0);
  CHECK(safe.degenerate_triangles == 0);
  CHECK(safe.fallbacks == 1);
  CHECK(safe.fallbacks_to_mvc == 1);
  CHECK(safe.harmonic_flips_replaced == r.flipped);
  // The replacement is exactly the mvc map, at every corner (a boundary halfedge has no face,
  // hence no corner: its UV is never written, and comparing that memory could see NaN != NaN).
  auto uv = diskify::halfedge_uv(mesh);
  std::vector<Vec2> after_fallback;
  for (HalfedgeHandle h : mesh.halfedges()) after_fallback.push_back(uv[h]);
  diskify::parameterize(mesh, with(ParamMethod::mvc));
  std::size_t different = 0, corners = 0;
  for (HalfedgeHandle h : mesh.halfedges()) {
    if (mesh.is_boundary(h)) continue;
    ++corners;
    if (!(uv[h] == after_fallback[h.idx()])) ++different;
  }
  CHECK(corners == 3 * mesh.n_faces());
  CHECK(different == 0);
}

TEST_CASE("methods: mvc and harmonic reproduce a planar disk exactly (linear precision)") {
  // The boundary is the regular 48-gon on the unit circle, so the circle by arc length puts it
  // at its own positions (up to a rotation); mean-value and cotangent weights both reproduce
  // affine functions, so the interior comes back at its own jittered positions. Uniform
  // (Tutte) weights do not: the test can tell them apart.
  const Soup flat = ring_disk(8, 0.35, 7);
  REQUIRE(planar_positive(flat));
  Mesh mesh = repaired(into_generic_plane(flat));
  set_regions(mesh, [](int) { return 0; });
  std::vector<Vec2> p, q;
  for (ParamMethod m : {ParamMethod::mvc, ParamMethod::harmonic, ParamMethod::tutte}) {
    INFO(diskify::to_string(m));
    const ParameterizeResult result = diskify::parameterize(mesh, with(m));
    check_truthful(mesh, result);
    CHECK(result.flipped_triangles == 0);
    CHECK(result.fallbacks == 0);
    planar_and_uv(mesh, flat, p, q);
    REQUIRE(p.size() == 1 + 6 * 8 * 9 / 2);
    const double residual = procrustes(p, q, false).first;
    if (m == ParamMethod::tutte)
      CHECK(residual > 1e-2);
    else
      CHECK(residual < 1e-12);
  }
}

TEST_CASE("methods: lscm reproduces a planar disk up to a similarity") {
  for (std::uint64_t seed : {11u, 12u}) {
    const Soup flat = stretched_grid(8, seed);
    REQUIRE(planar_positive(flat));
    Mesh mesh = repaired(into_generic_plane(flat));
    set_regions(mesh, [](int) { return 0; });
    const ParameterizeResult result = diskify::parameterize(mesh, with(ParamMethod::lscm));
    check_truthful(mesh, result);
    CHECK(result.flipped_triangles == 0);
    CHECK(result.fallbacks == 0);
    std::vector<Vec2> p, q;
    planar_and_uv(mesh, flat, p, q);
    const auto [residual, scale] = procrustes(p, q, true);
    CHECK(residual < 1e-8);
    CHECK(std::abs(scale - 1.0) < 1e-8);  // pinned at their 3D distance: the mesh's own units
    // The fixed-boundary maps are far from a similarity on this chart.
    diskify::parameterize(mesh, with(ParamMethod::mvc));
    planar_and_uv(mesh, flat, p, q);
    CHECK(procrustes(p, q, true).first > 1e-1);
  }
}

TEST_CASE("methods: arap reproduces a planar disk up to a rigid motion") {
  const Soup flat = stretched_grid(8, 11);
  Mesh mesh = repaired(into_generic_plane(flat));
  set_regions(mesh, [](int) { return 0; });
  std::vector<Vec2> p, q;
  double previous = std::numeric_limits<double>::infinity();
  for (int iterations : {0, 10, 50, 300}) {
    INFO("iterations " << iterations);
    ParameterizeOptions o = with(ParamMethod::arap);
    o.arap_iterations = iterations;
    const ParameterizeResult result = diskify::parameterize(mesh, o);
    check_truthful(mesh, result);
    CHECK(result.flipped_triangles == 0);
    CHECK(result.arap_iterations == static_cast<std::size_t>(iterations));
    CHECK(result.arap_rejected_steps == 0);
    planar_and_uv(mesh, flat, p, q);
    const double residual = procrustes(p, q, false).first;
    CHECK(residual < previous);  // local/global steps keep improving
    previous = residual;
    if (iterations == 300) CHECK(residual < 1e-6);
    if (iterations == 0) CHECK(residual > 1.0);  // the mvc start is far from rigid
  }
}

TEST_CASE("methods: arap tolerance stops early; 0 runs the fixed count") {
  Mesh mesh = segmented(fixtures::icosphere(3));
  const std::size_t charts = static_cast<std::size_t>(region_count(mesh));
  ParameterizeOptions o = with(ParamMethod::arap);
  o.arap_iterations = 200;
  const ParameterizeResult fixed = diskify::parameterize(mesh, o);
  check_truthful(mesh, fixed);
  CHECK(fixed.arap_iterations == 200 * charts);
  o.arap_tolerance = 1e-3;
  const ParameterizeResult early = diskify::parameterize(mesh, o);
  check_truthful(mesh, early);
  CHECK(early.arap_iterations >= charts);
  CHECK(early.arap_iterations < 200 * charts);
  CHECK(early.flipped_triangles == 0);
}

TEST_CASE("methods: arap halves steps that would invert triangles instead of flipping them") {
  // The mean-value start squeezes the 30 rings of the finger toward the cap; the first ARAP
  // steps would fold the small triangles, so they are halved (and finally rejected).
  Mesh mesh = repaired(finger(30));
  set_regions(mesh, [](int) { return 0; });
  const ParameterizeResult result = diskify::parameterize(mesh, with(ParamMethod::arap));
  check_truthful(mesh, result);
  CHECK(result.arap_step_halvings > 0);
  CHECK(result.flipped_triangles == 0);
  CHECK(result.degenerate_triangles == 0);
  CHECK(result.fallbacks == 0);
}

TEST_CASE("methods: square boundary puts the boundary on the unit square's perimeter") {
  for (const auto& [name, soup] : chart_fixtures()) {
    Mesh mesh = segmented(soup);
    for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc, ParamMethod::harmonic}) {
      INFO(name << ", " << diskify::to_string(m));
      const ParameterizeResult result = diskify::parameterize(mesh, with(m, BoundaryShape::square));
      check_truthful(mesh, result);
      if (m != ParamMethod::harmonic) CHECK(result.flipped_triangles == 0);
      int inconsistent = 0;
      std::map<int, std::vector<int>> corners_hit;  // region -> which of the 4 corners are hit
      std::map<int, int> boundary_vertices;         // region -> vertices on its boundary
      std::size_t off_perimeter = 0, outside = 0;
      for (const auto& [key, p] : chart_uvs(mesh, inconsistent)) {
        if (!(p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1)) ++outside;
        if (chart_interior(mesh, VertexHandle(key.first), key.second)) continue;
        ++boundary_vertices[key.second];
        if (!(p[0] == 0 || p[0] == 1 || p[1] == 0 || p[1] == 1)) ++off_perimeter;
        const Vec2 corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int c = 0; c < 4; ++c)
          if (p == corners[c]) corners_hit[key.second].push_back(c);
      }
      CHECK(off_perimeter == 0);
      CHECK(outside == 0);
      // Every chart uses all four corners (the first three if it has only 3 boundary vertices).
      for (int r = 0; r < region_count(mesh); ++r) {
        std::vector<int> hit = corners_hit[r];
        std::sort(hit.begin(), hit.end());
        CHECK(hit == (boundary_vertices[r] >= 4 ? std::vector<int>{0, 1, 2, 3}
                                                : std::vector<int>{0, 1, 2}));
      }
    }
  }
}

TEST_CASE("methods: square boundary collapses triangles with all corners on one side") {
  // A 1 x 8 strip: every vertex is on the boundary. On the square, triangles whose corners all
  // land on one side get zero area and are counted as degenerate; the circle has none.
  Mesh mesh =
      repaired(fixtures::grid(8, 1, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }));
  set_regions(mesh, [](int) { return 0; });
  for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc, ParamMethod::harmonic}) {
    INFO(diskify::to_string(m));
    const ParameterizeResult square = diskify::parameterize(mesh, with(m, BoundaryShape::square));
    check_truthful(mesh, square);
    auto uv = diskify::halfedge_uv(mesh);
    std::size_t collapsed = 0;
    for (FaceHandle f : mesh.faces()) {
      std::vector<Vec2> c;
      for (HalfedgeHandle h : mesh.fh_range(f)) c.push_back(uv[h]);
      for (int axis = 0; axis < 2; ++axis)
        for (double side : {0.0, 1.0})
          if (c[0][axis] == side && c[1][axis] == side && c[2][axis] == side) ++collapsed;
    }
    CHECK(collapsed > 0);
    CHECK(square.degenerate_triangles == collapsed);
    CHECK(square.flipped_triangles == 0);
    const ParameterizeResult circle = diskify::parameterize(mesh, with(m));
    check_truthful(mesh, circle);
    CHECK(circle.degenerate_triangles == 0);
    CHECK(circle.flipped_triangles == 0);
  }
}

/// The one chart's boundary UVs, and sum over faces of |ln(UV area share / 3D area share)|
/// weighted by the 3D share: 0 for a map that keeps relative areas.
double area_spread(Mesh& mesh) {
  double total_uv = 0, total3 = 0;
  for (FaceHandle f : mesh.faces()) {
    total_uv += face_uv_area(mesh, f);
    total3 += mesh.calc_face_area(f);
  }
  double spread = 0;
  for (FaceHandle f : mesh.faces()) {
    const double share3 = mesh.calc_face_area(f) / total3;
    spread += share3 * std::abs(std::log((face_uv_area(mesh, f) / total_uv) / share3));
  }
  return spread;
}

/// Boundary UVs of a one-region mesh (one chart), counter-clockwise by polar angle (both fitted
/// boundaries are star-shaped around the origin).
std::vector<Vec2> boundary_by_angle(Mesh& mesh) {
  int inconsistent = 0;
  std::vector<Vec2> points;
  for (const auto& [key, p] : chart_uvs(mesh, inconsistent))
    if (!chart_interior(mesh, VertexHandle(key.first), key.second)) points.push_back(p);
  CHECK(inconsistent == 0);
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return std::atan2(a[1], a[0]) < std::atan2(b[1], b[0]);
  });
  return points;
}

/// Area of the polygon through `points` (in order) over the area of their bounding box.
double box_fill(const std::vector<Vec2>& points) {
  double area = 0.0, x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 &a = points[i], &b = points[(i + 1) % points.size()];
    area += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    x0 = std::min(x0, a[0]);
    x1 = std::max(x1, a[0]);
    y0 = std::min(y0, a[1]);
    y1 = std::max(y1, a[1]);
  }
  return area / ((x1 - x0) * (y1 - y0));
}

/// b^2 of the axis-aligned fitted curve (x in [-1, 1], y in [-b, b]) through a boundary point p
/// with |x| < 1. Ellipse x^2 + (y / b)^2 = 1: b^2 = y^2 / (1 - x^2). Rounded x^4 + (y / b)^4 +
/// 0.1 (x^2 + (y / b)^2) = 1.1: Y = (y / b)^2 solves Y^2 + 0.1 Y = 1.1 - x^4 - 0.1 x^2, and
/// b^2 = y^2 / Y.
double fitted_b2(BoundaryShape shape, const Vec2& p) {
  const double x2 = p[0] * p[0];
  if (shape == BoundaryShape::ellipse) return p[1] * p[1] / (1.0 - x2);
  const double rhs = 1.1 - x2 * x2 - 0.1 * x2;
  return p[1] * p[1] / (0.5 * (-0.1 + std::sqrt(0.01 + 4.0 * rhs)));
}

TEST_CASE("methods: fitted boundaries (ellipse, rounded) fit the chart's shape, strictly convex") {
  // Every boundary point lies on one axis-aligned fitted curve with a single b (fitted_b2); a
  // long strip gets a long curve, a round disk almost a circle or a square one; consecutive
  // boundary points always turn left (no three collinear), and the rounded curve fills more of
  // its box than the ellipse.
  struct Case {
    std::string name;
    Soup soup;
    double min_aspect, max_aspect;
  };
  const Case cases[] = {
      {"24 x 4 strip",
       fixtures::grid(24, 4, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }), 2.5, 7.0},
      {"round disk", ring_disk(8, 0.0, 1), 1.0, 1.15},
      {"capped tube", finger(2), 1.0, 2.0}};
  const BoundaryShape shapes[] = {BoundaryShape::ellipse, BoundaryShape::rounded};
  for (const Case& c : cases) {
    Mesh mesh = repaired(c.soup);
    set_regions(mesh, [](int) { return 0; });
    for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc}) {
      double fill[2] = {0.0, 0.0};  // box_fill per entry of `shapes`
      for (int s = 0; s < 2; ++s) {
        INFO(c.name << ", " << std::string(diskify::to_string(m)) << ", "
                    << diskify::to_string(shapes[s]));
        const ParameterizeResult result = diskify::parameterize(mesh, with(m, shapes[s]));
        const Recount r = check_truthful(mesh, result);
        CHECK(r.flipped == 0);
        CHECK(r.degenerate == 0);
        const std::vector<Vec2> boundary = boundary_by_angle(mesh);
        REQUIRE(boundary.size() >= 8);
        double b2_min = std::numeric_limits<double>::infinity(), b2_max = 0, x_max = 0;
        double min_turn = std::numeric_limits<double>::infinity();
        bool major_end = false;
        for (std::size_t i = 0; i < boundary.size(); ++i) {
          const Vec2& p = boundary[i];
          const Vec2& q = boundary[(i + 1) % boundary.size()];
          const Vec2& t = boundary[(i + 2) % boundary.size()];
          min_turn = std::min(min_turn, signed_area(p, q, t));
          x_max = std::max(x_max, std::abs(p[0]));
          if (p == Vec2(1.0, 0.0)) major_end = true;
          if (std::abs(p[0]) > 0.9) continue;  // b^2 from these is ill-conditioned
          const double b2 = fitted_b2(shapes[s], p);
          b2_min = std::min(b2_min, b2);
          b2_max = std::max(b2_max, b2);
        }
        CHECK(major_end);
        CHECK(x_max <= 1.0 + 1e-12);
        CHECK(min_turn > 0.0);
        REQUIRE(b2_max > 0);
        CHECK(b2_max - b2_min <= 1e-9 * b2_max);
        const double aspect = 1.0 / std::sqrt(b2_max);
        INFO("aspect " << aspect);
        CHECK(aspect >= c.min_aspect * (1.0 - 1e-9));
        CHECK(aspect <= c.max_aspect);
        fill[s] = box_fill(boundary);
      }
      INFO(c.name << ", " << std::string(diskify::to_string(m)) << ", box fill: ellipse " << fill[0]
                  << ", rounded " << fill[1]);
      CHECK(fill[0] <= 0.25 * 3.14159265358979 + 1e-9);  // inscribed in its ellipse
      CHECK(fill[1] > fill[0] + 0.05);
      CHECK(fill[1] <= 0.93);  // the curve itself fills 91.8%
    }
  }
}

TEST_CASE("methods: arap starts from the ellipse when the boundary is rounded (the default)") {
  // ARAP moves the boundary freely: the rounded curve's corners do not survive it, and from the
  // ellipse start it ends with lower angle distortion. So rounded and ellipse give the same arap
  // map, and the circle (also asked for with the square) another one.
  Mesh mesh = repaired(finger(3));
  set_regions(mesh, [](int) { return 0; });
  auto uvs = [&](BoundaryShape b) {
    check_truthful(mesh, diskify::parameterize(mesh, with(ParamMethod::arap, b)));
    int inconsistent = 0;
    auto out = chart_uvs(mesh, inconsistent);
    CHECK(inconsistent == 0);
    return out;
  };
  const auto ellipse = uvs(BoundaryShape::ellipse);
  CHECK(uvs(BoundaryShape::rounded) == ellipse);
  const auto circle = uvs(BoundaryShape::circle);
  CHECK(circle != ellipse);
  CHECK(uvs(BoundaryShape::square) == circle);
}

TEST_CASE("methods: fitted boundaries spread a long chart's area more evenly than the circle") {
  Mesh mesh =
      repaired(fixtures::grid(24, 4, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }));
  set_regions(mesh, [](int) { return 0; });
  for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc})
    for (BoundaryShape fitted : {BoundaryShape::ellipse, BoundaryShape::rounded}) {
      INFO(std::string(diskify::to_string(m)) << ", " << diskify::to_string(fitted));
      check_truthful(mesh, diskify::parameterize(mesh, with(m, BoundaryShape::circle)));
      const double circle = area_spread(mesh);
      const ParameterizeResult result = diskify::parameterize(mesh, with(m, fitted));
      CHECK(check_truthful(mesh, result).flipped == 0);
      const double spread = area_spread(mesh);
      INFO("circle " << circle << ", fitted " << spread);
      CHECK(spread < 0.5 * circle);
    }
}

TEST_CASE("methods: degenerate triangles give finite UVs with every method") {
  std::vector<std::pair<std::string, Mesh>> cases;
  cases.emplace_back("fixtures::degenerate, segmented", segmented(fixtures::degenerate()));
  {
    Soup s;  // one triangle with all corners at one point
    s.points = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
    s.add_face({0, 1, 2});
    cases.emplace_back("triangle collapsed to a point", repaired(s));
  }
  {
    Soup s = fixtures::disk(3);  // interior (1,1) moved onto interior (2,1): zero-length edge
    s.points[1 * 4 + 1] = s.points[2 * 4 + 1];
    cases.emplace_back("zero-length interior edge", repaired(s));
  }
  {
    Soup s = fixtures::disk(2);  // center on the segment (1,0)-(2,1): an angle of pi
    s.points[4] = Vec3(1.5, 0.5, 0);
    cases.emplace_back("interior vertex on its neighbours' segment", repaired(s));
  }
  {
    Soup s = fixtures::disk(3);  // every point at the origin
    for (Vec3& p : s.points) p = Vec3(0, 0, 0);
    cases.emplace_back("whole chart at one point", repaired(s));
  }
  {
    Soup s = fixtures::disk(4);  // every point on the x axis: every triangle has zero area
    for (Vec3& p : s.points) p[1] = 0;
    cases.emplace_back("whole chart on a line", repaired(s));
  }
  for (auto& [name, mesh] : cases) {
    if (name.find("segmented") == std::string::npos) set_regions(mesh, [](int) { return 0; });
    for (ParamMethod m : kAllMethods)
      for (BoundaryShape b : {BoundaryShape::circle, BoundaryShape::square}) {
        INFO(name << ", " << diskify::to_string(m) << ", " << diskify::to_string(b));
        ParameterizeResult result;
        CHECK_NOTHROW(result = diskify::parameterize(mesh, with(m, b)));
        check_truthful(mesh, result);
        if (m == ParamMethod::tutte) CHECK(result.flipped_triangles == 0);
        if (m == ParamMethod::mvc && b == BoundaryShape::circle && name.find("line") == name.npos &&
            name.find("one point") == name.npos)
          CHECK(result.flipped_triangles == 0);
      }
  }
}

TEST_CASE("methods: every face its own chart") {
  Mesh mesh = repaired(stretched_grid(3, 5));
  set_regions(mesh, [](int f) { return f; });
  for (ParamMethod m : kAllMethods) {
    INFO(diskify::to_string(m));
    ParameterizeOptions o = with(m);
    o.arap_iterations = 50;
    const ParameterizeResult result = diskify::parameterize(mesh, o);
    check_truthful(mesh, result);
    CHECK(result.flipped_triangles == 0);
    CHECK(result.degenerate_triangles == 0);
    CHECK(result.fallbacks == 0);
    if (m != ParamMethod::lscm && m != ParamMethod::arap) continue;
    // One triangle: LSCM maps it by a similarity, ARAP by a rigid motion (its own shape).
    auto uv = diskify::halfedge_uv(mesh);
    double worst = 0.0;
    for (FaceHandle f : mesh.faces()) {
      std::vector<Vec2> p, q;
      const HalfedgeHandle h0 = mesh.halfedge_handle(f);
      const Vec3 a = mesh.point(mesh.to_vertex_handle(h0));
      const Vec3 b = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)));
      const Vec3 c = mesh.point(mesh.from_vertex_handle(h0));
      // The triangle's own isometric frame.
      const double ab = (b - a).norm(), x = ((b - a) | (c - a)) / ab;
      p = {Vec2(0, 0), Vec2(ab, 0), Vec2(x, std::sqrt(std::max(0.0, (c - a).sqrnorm() - x * x)))};
      q = {uv[h0], uv[mesh.next_halfedge_handle(h0)],
           uv[mesh.next_halfedge_handle(mesh.next_halfedge_handle(h0))]};
      worst = std::max(worst, procrustes(p, q, m == ParamMethod::lscm).first);
    }
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("methods: method tutte is parameterize_tutte, bit for bit") {
  Mesh mesh = segmented(fixtures::torus());
  auto uv = diskify::halfedge_uv(mesh);
  for (BoundaryShape b : {BoundaryShape::circle, BoundaryShape::square}) {
    const ParameterizeResult a = diskify::parameterize(mesh, with(ParamMethod::tutte, b));
    std::vector<Vec2> first;
    for (HalfedgeHandle h : mesh.halfedges()) first.push_back(uv[h]);
    ParameterizeOptions o = with(ParamMethod::arap, b);  // method is ignored
    const ParameterizeResult t = diskify::parameterize_tutte(mesh, o);
    CHECK(a.flipped_triangles == t.flipped_triangles);
    CHECK(a.degenerate_triangles == t.degenerate_triangles);
    CHECK(t.arap_iterations == 0);
    std::size_t different = 0;
    for (HalfedgeHandle h : mesh.halfedges())
      if (!(uv[h] == first[h.idx()])) ++different;
    CHECK(different == 0);
  }
}

TEST_CASE("methods: the disks of cut_to_disk and many small charts") {
  std::vector<std::pair<std::string, Mesh>> cases;
  for (const auto& [name, soup] :
       {std::make_pair(std::string("torus"), fixtures::torus()),
        std::make_pair(std::string("double torus"), fixtures::double_torus()),
        std::make_pair(std::string("several components"), fixtures::several_components())}) {
    Mesh mesh = repaired(soup);
    const diskify::CutResult cut = diskify::cut_to_disk(mesh);
    REQUIRE(static_cast<std::size_t>(region_count(mesh)) == cut.components);
    cases.emplace_back(name + " cut to disks", std::move(mesh));
  }
  {
    Mesh mesh = repaired(fixtures::icosphere(4));  // 320 regions of 16 faces
    set_regions(mesh, [](int f) { return f / 16; });
    cases.emplace_back("icosphere in 320 patches", std::move(mesh));
  }
  for (auto& [name, mesh] : cases)
    for (ParamMethod m : kAllMethods) {
      INFO(name << ", " << diskify::to_string(m));
      const ParameterizeResult result = diskify::parameterize(mesh, with(m));
      check_truthful(mesh, result);
      CHECK(result.fallbacks == 0);
      if (m == ParamMethod::tutte || m == ParamMethod::mvc) {
        CHECK(result.flipped_triangles == 0);
        CHECK(result.degenerate_triangles == 0);
      }
      if (m == ParamMethod::arap || m == ParamMethod::slim) CHECK(result.flipped_triangles == 0);
    }
}

TEST_CASE("methods: every shared mesh, every method (when DISKIFY_SHARED_MESHES is set)") {
  const std::vector<std::string> files = checks::shared_mesh_files();
  if (files.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping the shared-mesh sweep");
    return;
  }
  int meshes = 0;
  for (const std::string& path : files) {
    CAPTURE(path);
    Mesh mesh = diskify::repair(diskify::read_soup(path)).mesh;
    diskify::segment(mesh);
    // Charts without a (nearly) degenerate 3D triangle must get bijective tutte / mvc maps.
    auto region = diskify::face_region(mesh);
    std::vector<char> degenerate_chart(static_cast<std::size_t>(region_count(mesh)), 0);
    for (FaceHandle f : mesh.faces()) {
      std::vector<Vec3> p;
      for (VertexHandle v : mesh.fv_range(f)) p.push_back(mesh.point(v));
      const double longest =
          std::max({(p[1] - p[0]).sqrnorm(), (p[2] - p[1]).sqrnorm(), (p[0] - p[2]).sqrnorm()});
      if (!(((p[1] - p[0]) % (p[2] - p[0])).norm() > 1e-8 * longest))
        degenerate_chart[region[f]] = 1;
    }
    for (ParamMethod m : kAllMethods) {
      INFO(diskify::to_string(m));
      const ParameterizeResult result = diskify::parameterize(mesh, with(m));
      const Recount r = check_truthful(mesh, result);
      if (m == ParamMethod::tutte || m == ParamMethod::mvc || m == ParamMethod::arap ||
          m == ParamMethod::slim)
        for (std::size_t c = 0; c < degenerate_chart.size(); ++c)
          if (!degenerate_chart[c]) CHECK(r.flipped_per_region[c] == 0);
    }
    ++meshes;
  }
  CHECK(meshes >= 20);
}
