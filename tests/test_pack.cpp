// Tests of pack() (skyline and horizon): charts inside [0,1]^2, never closer than the padding
// (checked by conservative rasterization), one texel density for all charts, tight rotation,
// determinism, speed on many charts, option errors. Meshes are built directly with OpenMesh.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/mesh.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "fixtures.hpp"

namespace {

using checks::build_mesh;
using checks::centroid;
using checks::expect_error;
using checks::region_count;
using checks::set_regions;

using diskify::Mesh;
using diskify::PackMethod;
using diskify::Vec2;
using diskify::Vec3;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

constexpr double kPi = 3.14159265358979323846;

std::array<Vec2, 3> face_uvs(Mesh& mesh, FaceHandle f) {
  auto uv = diskify::halfedge_uv(mesh);
  const HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  return {uv[h0], uv[h1], uv[h2]};
}

double signed_area(const std::array<Vec2, 3>& t) {
  return 0.5 *
         ((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]));
}

double area3(const Mesh& mesh, FaceHandle f) {
  std::vector<Vec3> p;
  for (VertexHandle v : mesh.fv_range(f)) p.push_back(mesh.point(v));
  return 0.5 * ((p[1] - p[0]) % (p[2] - p[0])).norm();
}

/// Does the closed triangle meet the closed axis-aligned box [x0,x1] x [y0,y1]? Separating axis
/// test: the box's two axes and the triangle's three edge normals.
bool triangle_meets_box(const std::array<Vec2, 3>& t, double x0, double y0, double x1, double y1) {
  double tx0 = t[0][0], tx1 = t[0][0], ty0 = t[0][1], ty1 = t[0][1];
  for (const Vec2& p : t) {
    tx0 = std::min(tx0, p[0]);
    tx1 = std::max(tx1, p[0]);
    ty0 = std::min(ty0, p[1]);
    ty1 = std::max(ty1, p[1]);
  }
  if (tx1 < x0 || tx0 > x1 || ty1 < y0 || ty0 > y1) return false;
  const Vec2 corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int e = 0; e < 3; ++e) {
    const Vec2 a = t[e], b = t[(e + 1) % 3];
    const Vec2 n(a[1] - b[1], b[0] - a[0]);
    double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
    for (const Vec2& p : t) {
      const double d = n[0] * p[0] + n[1] * p[1];
      tmin = std::min(tmin, d);
      tmax = std::max(tmax, d);
    }
    double bmin = std::numeric_limits<double>::infinity(), bmax = -bmin;
    for (const Vec2& p : corners) {
      const double d = n[0] * p[0] + n[1] * p[1];
      bmin = std::min(bmin, d);
      bmax = std::max(bmax, d);
    }
    if (bmax < tmin || bmin > tmax) return false;
  }
  return true;
}

/// Conservatively rasterizes every chart at `resolution` (a texel belongs to a chart if one of
/// its triangles meets the closed texel square) and counts (1) texels two charts meet and (2)
/// texel pairs of different charts within Chebyshev index distance `reach` (two points in
/// texels i and j with |i - j|_inf <= reach are closer than reach + 1 texels in the max norm).
struct RasterCheck {
  long long shared = 0;
  long long too_close = 0;
  long long covered = 0;
};

RasterCheck rasterize(Mesh& mesh, int resolution, int reach) {
  auto region = diskify::face_region(mesh);
  const int n = resolution;
  std::vector<int> owner(static_cast<std::size_t>(n) * n, -1);
  RasterCheck check;
  for (FaceHandle f : mesh.faces()) {
    const int r = region[f];
    std::array<Vec2, 3> t = face_uvs(mesh, f);
    for (Vec2& p : t) p *= n;
    double x0 = t[0][0], x1 = x0, y0 = t[0][1], y1 = y0;
    for (const Vec2& p : t) {
      x0 = std::min(x0, p[0]);
      x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]);
      y1 = std::max(y1, p[1]);
    }
    const int i0 = std::max(0, static_cast<int>(std::floor(x0)) - 1);
    const int i1 = std::min(n - 1, static_cast<int>(std::floor(x1)) + 1);
    const int j0 = std::max(0, static_cast<int>(std::floor(y0)) - 1);
    const int j1 = std::min(n - 1, static_cast<int>(std::floor(y1)) + 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        if (!triangle_meets_box(t, i, j, i + 1, j + 1)) continue;
        int& o = owner[static_cast<std::size_t>(j) * n + i];
        if (o < 0) {
          o = r;
          ++check.covered;
        } else if (o != r) {
          ++check.shared;
        }
      }
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int o = owner[static_cast<std::size_t>(j) * n + i];
      if (o < 0) continue;
      for (int dj = -reach; dj <= reach; ++dj)
        for (int di = -reach; di <= reach; ++di) {
          const int ii = i + di, jj = j + dj;
          if (ii < 0 || jj < 0 || ii >= n || jj >= n) continue;
          const int p = owner[static_cast<std::size_t>(jj) * n + ii];
          if (p >= 0 && p != o) ++check.too_close;
        }
    }
  return check;
}

/// Every invariant of a skyline / horizon packing; returns the total UV area.
double check_packing(Mesh& mesh, const diskify::PackResult& result,
                     const diskify::PackOptions& options) {
  const int k = region_count(mesh);
  CHECK(result.method == options.method);
  CHECK(result.charts == static_cast<std::size_t>(k));
  CHECK(result.grid_side == 0);
  CHECK(result.attempts >= 1);
  CHECK(result.scale > 0.0);
  auto uv = diskify::halfedge_uv(mesh);
  int outside = 0;
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      const Vec2 q = uv[h];
      if (!(q[0] >= 0 && q[0] <= 1 && q[1] >= 0 && q[1] <= 1)) ++outside;
    }
  CHECK(outside == 0);
  double area = 0.0;
  for (FaceHandle f : mesh.faces()) area += std::abs(signed_area(face_uvs(mesh, f)));
  CHECK(result.utilization == doctest::Approx(area).epsilon(1e-12));
  CHECK(result.utilization > 0.0);
  CHECK(result.utilization < 1.0);
  // Texels at the packing's own resolution: charts `padding` texels apart never share a
  // conservatively rasterized texel, nor come within floor(padding) - 1 texels.
  const int reach = std::max(0, static_cast<int>(std::floor(options.padding)) - 1);
  const RasterCheck raster = rasterize(mesh, options.resolution, reach);
  CHECK(raster.covered > 0);
  CHECK(raster.shared == 0);
  CHECK(raster.too_close == 0);
  return area;
}

/// The per-face UV / 3D area ratio: every chart with area must have ratio scale^2.
void check_density(Mesh& mesh, const diskify::PackResult& result) {
  auto region = diskify::face_region(mesh);
  const int k = region_count(mesh);
  std::vector<double> a_uv(static_cast<std::size_t>(k), 0.0), a3(a_uv);
  for (FaceHandle f : mesh.faces()) {
    a_uv[region[f]] += std::abs(signed_area(face_uvs(mesh, f)));
    a3[region[f]] += area3(mesh, f);
  }
  const double expected = result.scale * result.scale;
  for (int c = 0; c < k; ++c) {
    INFO("chart " << c);
    REQUIRE(a3[c] > 0.0);
    CHECK(std::abs(a_uv[c] / a3[c] - expected) <= 1e-9 * expected);
  }
}

Mesh icosphere_octants(int levels) {
  Mesh mesh = build_mesh(fixtures::icosphere(levels));
  set_regions(mesh, [](int, const Vec3& c) {
    return (c[0] >= 0 ? 1 : 0) + (c[1] >= 0 ? 2 : 0) + (c[2] >= 0 ? 4 : 0);
  });
  return mesh;
}

/// Region = ancestor face at subdivision level `at` (faces of icosphere(L) come 4 per parent).
Mesh icosphere_patches(int levels, int at) {
  Mesh mesh = build_mesh(fixtures::icosphere(levels));
  int per = 1;
  for (int l = at; l < levels; ++l) per *= 4;
  set_regions(mesh, [per](int f, const Vec3&) { return f / per; });
  return mesh;
}

/// Open cylinder cut into sectors of different widths (1, 2, 3, ... parts of 2 pi).
Mesh cylinder_uneven_sectors() {
  Mesh mesh = build_mesh(fixtures::open_cylinder(60, 8));
  set_regions(mesh, [](int, const Vec3& c) {
    double a = std::atan2(c[1], c[0]);
    if (a < 0) a += 2 * kPi;
    const double t = a / (2 * kPi) * 15.0;  // sectors [0,1), [1,3), [3,6), [6,10), [10,15)
    return t < 1 ? 0 : t < 3 ? 1 : t < 6 ? 2 : t < 10 ? 3 : 4;
  });
  return mesh;
}

Mesh torus_quadrants() {
  Mesh mesh = build_mesh(fixtures::torus(24, 12));
  set_regions(mesh, [](int, const Vec3& c) {
    const double u = std::atan2(c[1], c[0]);
    const double v = std::atan2(c[2], std::hypot(c[0], c[1]) - 2.0);
    return (u >= 0 ? 1 : 0) + (v >= 0 ? 2 : 0);
  });
  return mesh;
}

/// Sets every chart's UVs to its own 3D (x, y), rotated by `angle` (flat meshes only).
void planar_uvs(Mesh& mesh, double angle) {
  auto uv = diskify::halfedge_uv(mesh);
  const double c = std::cos(angle), s = std::sin(angle);
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      const Vec3 p = mesh.point(mesh.to_vertex_handle(h));
      uv[h] = Vec2(c * p[0] - s * p[1], s * p[0] + c * p[1]);
    }
}

diskify::PackOptions options_for(PackMethod method, int resolution = 256, double padding = 4) {
  diskify::PackOptions o;
  o.method = method;
  o.resolution = resolution;
  o.padding = padding;
  return o;
}

/// Corners whose UVs differ, bit for bit, between two copies of one mesh.
int differing_uvs(Mesh& a, Mesh& b) {
  auto ua = diskify::halfedge_uv(a);
  auto ub = diskify::halfedge_uv(b);
  int differ = 0;
  for (FaceHandle f : a.faces())
    for (HalfedgeHandle h : a.fh_range(f))
      if (std::memcmp(ua[h].data(), ub[h].data(), 2 * sizeof(double)) != 0) ++differ;
  return differ;
}

/// The segmentation pipeline on the bundled mesh, up to Tutte.
Mesh spot_charts() {
  const diskify::Soup soup = diskify::read_soup(DISKIFY_SOURCE_DIR "/data/spot.obj");
  diskify::RepairResult r = diskify::repair(soup);
  diskify::segment(r.mesh);
  diskify::parameterize_tutte(r.mesh);
  return r.mesh;
}

}  // namespace

TEST_CASE("pack: method names") {
  for (PackMethod m : {PackMethod::grid, PackMethod::skyline, PackMethod::horizon})
    CHECK(diskify::parse_pack_method(diskify::to_string(m)) == m);
  CHECK(std::string(diskify::to_string(diskify::PackOptions{}.method)) == "horizon");
  expect_error([] { diskify::parse_pack_method("maxrects"); }, diskify::ErrorCode::invalid_option,
               "maxrects");
}

TEST_CASE("pack: charts stay in the unit square, padding texels apart") {
  // Each case packs a copy with both methods.
  auto both = [](const Mesh& mesh, diskify::PackOptions o) {
    for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
      INFO("method " << diskify::to_string(method));
      Mesh copy = mesh;
      o.method = method;
      check_packing(copy, diskify::pack(copy, o), o);
    }
  };
  SUBCASE("icosphere octants") {
    Mesh mesh = icosphere_octants(3);
    diskify::parameterize_tutte(mesh);
    both(mesh, options_for(PackMethod::horizon));
  }
  SUBCASE("320 icosphere patches, padding 2 at 512") {
    Mesh mesh = icosphere_patches(4, 2);
    diskify::parameterize_tutte(mesh);
    both(mesh, options_for(PackMethod::horizon, 512, 2));
  }
  SUBCASE("uneven cylinder sectors, padding 7.5, one orientation") {
    Mesh mesh = cylinder_uneven_sectors();
    diskify::parameterize_tutte(mesh);
    auto o = options_for(PackMethod::horizon, 300, 7.5);
    o.orientations = 1;
    both(mesh, o);
  }
  SUBCASE("torus quadrants at the default resolution and padding") {
    Mesh mesh = torus_quadrants();
    diskify::parameterize_tutte(mesh);
    both(mesh, diskify::PackOptions{});
  }
  SUBCASE("segmented spot, two orientations") {
    auto o = options_for(PackMethod::horizon, 512, 4);
    o.orientations = 2;
    both(spot_charts(), o);
  }
  SUBCASE("resolution above the column cap (4096): padding still holds") {
    Mesh mesh = icosphere_patches(3, 1);
    diskify::parameterize_tutte(mesh);
    for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
      INFO("method " << diskify::to_string(method));
      Mesh copy = mesh;
      const auto o = options_for(method, 4096, 16);
      const auto result = diskify::pack(copy, o);
      // Rasterized at 1024 (4 texels of 4096 per texel): 16 texels = 4 coarse texels apart.
      auto coarse = o;
      coarse.resolution = 1024;
      coarse.padding = 4;
      check_packing(copy, result, coarse);
    }
  }
}

TEST_CASE("pack: padding 0 still never overlaps charts") {
  // Charts may touch: sample points strictly inside the triangles of two charts are overlaps.
  Mesh mesh = icosphere_octants(3);
  diskify::parameterize_tutte(mesh);
  const auto o = options_for(PackMethod::horizon, 128, 0);
  const auto result = diskify::pack(mesh, o);
  CHECK(result.utilization > 0.5);
  auto region = diskify::face_region(mesh);
  const int n = 1024;
  std::vector<int> owner(static_cast<std::size_t>(n) * n, -1);
  long long overlaps = 0, samples = 0;
  for (FaceHandle f : mesh.faces()) {
    const auto t = face_uvs(mesh, f);
    REQUIRE(signed_area(t) > 0);
    double x0 = 1, x1 = 0, y0 = 1, y1 = 0;
    for (const Vec2& p : t) {
      x0 = std::min(x0, p[0]);
      x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]);
      y1 = std::max(y1, p[1]);
    }
    for (int j = std::max(0, static_cast<int>(y0 * n) - 1);
         j <= std::min(n - 1, static_cast<int>(y1 * n) + 1); ++j)
      for (int i = std::max(0, static_cast<int>(x0 * n) - 1);
           i <= std::min(n - 1, static_cast<int>(x1 * n) + 1); ++i) {
        const Vec2 p((i + 0.5) / n, (j + 0.5) / n);
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const Vec2 u = t[e], v = t[(e + 1) % 3];
          inside = (v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0]) > 0;
        }
        if (!inside) continue;
        ++samples;
        int& w = owner[static_cast<std::size_t>(j) * n + i];
        if (w >= 0 && w != region[f]) ++overlaps;
        w = region[f];
      }
  }
  CHECK(samples > n * n / 4);
  CHECK(overlaps == 0);
}

TEST_CASE("pack: one texel density for every chart") {
  for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
    INFO("method " << diskify::to_string(method));
    Mesh mesh = cylinder_uneven_sectors();
    diskify::parameterize_tutte(mesh);
    const auto result = diskify::pack(mesh, options_for(method));
    check_density(mesh, result);
    // The charts' UV areas are then in the ratio of their 3D areas (1 : 2 : 3 : 4 : 5).
    auto region = diskify::face_region(mesh);
    std::vector<double> a(5, 0.0);
    for (FaceHandle f : mesh.faces()) a[region[f]] += std::abs(signed_area(face_uvs(mesh, f)));
    for (int c = 1; c < 5; ++c) CHECK(a[c] / a[0] == doctest::Approx(c + 1.0).epsilon(1e-6));
  }
  // Spot: Tutte charts of different sizes.
  Mesh mesh = spot_charts();
  check_density(mesh, diskify::pack(mesh));
}

TEST_CASE("pack: utilization above the grid's on multi-chart meshes") {
  {
    Mesh grid = spot_charts();
    Mesh horizon = grid, skyline = grid;
    const double u_grid = diskify::pack_grid(grid).utilization;
    const double u_horizon = diskify::pack(horizon).utilization;
    const double u_skyline =
        diskify::pack(skyline, options_for(PackMethod::skyline, 1024)).utilization;
    INFO("grid " << u_grid << ", skyline " << u_skyline << ", horizon " << u_horizon);
    CHECK(u_horizon > u_grid);
    CHECK(u_skyline > u_grid);
    CHECK(u_horizon > u_skyline);
  }
  {
    Mesh grid = cylinder_uneven_sectors();
    diskify::parameterize_tutte(grid);
    Mesh horizon = grid;
    const double u_grid = diskify::pack_grid(grid).utilization;
    const double u_horizon = diskify::pack(horizon).utilization;
    INFO("grid " << u_grid << ", horizon " << u_horizon);
    CHECK(u_horizon > u_grid);
  }
}

TEST_CASE("pack: rectangles are turned to their tight bounding box") {
  // A 10 x 1 strip whose UVs are its own shape turned by 30 degrees: the minimum-area
  // rectangle is the strip itself, so after packing its UV bounding box has the strip's area.
  for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
    for (int orientations : {1, 2, 4}) {
      INFO(diskify::to_string(method) << ", orientations " << orientations);
      Mesh mesh = build_mesh(
          fixtures::grid(10, 1, false, false, [](int i, int j) { return Vec3(i, j, 0); }));
      set_regions(mesh, [](int, const Vec3&) { return 0; });
      planar_uvs(mesh, kPi / 6);
      auto o = options_for(method, 1024, 4);
      o.orientations = orientations;
      o.angles = 1;  // only the minimum-area rectangle (further rotations: the test below)
      const auto result = diskify::pack(mesh, o);
      check_packing(mesh, result, o);
      auto uv = diskify::halfedge_uv(mesh);
      double x0 = 1, y0 = 1, x1 = 0, y1 = 0;
      for (FaceHandle f : mesh.faces())
        for (HalfedgeHandle h : mesh.fh_range(f)) {
          x0 = std::min(x0, uv[h][0]);
          x1 = std::max(x1, uv[h][0]);
          y0 = std::min(y0, uv[h][1]);
          y1 = std::max(y1, uv[h][1]);
        }
      CHECK((x1 - x0) * (y1 - y0) == doctest::Approx(result.utilization).epsilon(1e-9));
      // The long side spans nearly the whole square (axis-aligned, it is the only way it fits).
      const double side = std::max(x1 - x0, y1 - y0);
      CHECK(side > 0.98);
      CHECK(result.scale * 10 == doctest::Approx(side).epsilon(1e-9));
      check_density(mesh, result);
    }
  }
}

TEST_CASE("pack: a long chart is turned diagonally when that packs it larger") {
  // The same 10 x 1 strip: axis-aligned, its long side limits the scale to about 1 / 10; turned
  // by 45 degrees its bounding square has side (10 + 1) / sqrt(2) times the scale, so it packs
  // about 1.29 times larger, and utilization grows by that squared.
  for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
    INFO(diskify::to_string(method));
    Mesh straight =
        build_mesh(fixtures::grid(10, 1, false, false, [](int i, int j) { return Vec3(i, j, 0); }));
    set_regions(straight, [](int, const Vec3&) { return 0; });
    planar_uvs(straight, kPi / 6);
    Mesh turned = straight;
    auto o = options_for(method, 1024, 4);
    o.angles = 1;
    const auto r1 = diskify::pack(straight, o);
    o.angles = 6;  // 0, 15, ..., 75 degrees, each in four quarter turns
    const auto r6 = diskify::pack(turned, o);
    check_packing(turned, r6, o);
    check_density(turned, r6);
    const double free_side = 1.0 - 4.0 / 1024;
    CHECK(r1.scale < free_side / 10 * 1.001);
    CHECK(r6.scale > 0.99 * free_side * std::sqrt(2.0) / 11);
    CHECK(r6.scale < 1.001 * free_side * std::sqrt(2.0) / 11);
    CHECK(r6.utilization > 1.6 * r1.utilization);
    // The strip's long edges now run along a diagonal.
    auto uv = diskify::halfedge_uv(turned);
    Vec2 a(0, 0), b(0, 0);  // the UVs of the corners (0, 0) and (10, 0)
    for (HalfedgeHandle h : turned.halfedges()) {
      if (turned.is_boundary(h)) continue;
      const Vec3 p = turned.point(turned.to_vertex_handle(h));
      if (p == Vec3(0, 0, 0)) a = uv[h];
      if (p == Vec3(10, 0, 0)) b = uv[h];
    }
    const Vec2 d = b - a;
    CHECK(std::abs(std::abs(d[0]) - std::abs(d[1])) < 1e-9 * d.norm() + 1e-12);
  }
}

TEST_CASE("pack: charts too short to set the scale are not turned further") {
  // Eight equal octants: none is long next to the atlas, so more angles change nothing.
  Mesh a = icosphere_octants(3);
  diskify::parameterize_tutte(a);
  Mesh b = a;
  auto o = options_for(PackMethod::horizon, 1024);
  o.angles = 1;
  const auto ra = diskify::pack(a, o);
  o.angles = 6;
  const auto rb = diskify::pack(b, o);
  CHECK(ra.attempts == rb.attempts);
  CHECK(std::memcmp(&ra.scale, &rb.scale, sizeof(double)) == 0);
  CHECK(differing_uvs(a, b) == 0);
}

TEST_CASE("pack: orientation is kept (no mirrored charts)") {
  Mesh mesh = icosphere_patches(4, 2);
  diskify::parameterize_tutte(mesh);
  std::vector<double> before;
  for (FaceHandle f : mesh.faces()) before.push_back(signed_area(face_uvs(mesh, f)));
  diskify::pack(mesh, options_for(PackMethod::horizon, 512, 2));
  int changed = 0;
  for (FaceHandle f : mesh.faces())
    if ((signed_area(face_uvs(mesh, f)) > 0) != (before[f.idx()] > 0)) ++changed;
  CHECK(changed == 0);
}

TEST_CASE("pack: deterministic, bit-identical UVs, for every thread count") {
  // One thread against two and eight: the search tries the same scales (the second thread
  // only packs ahead), so the charts land bit for bit in the same places.
  for (PackMethod method : {PackMethod::skyline, PackMethod::horizon})
    for (int threads : {1, 2, 8}) {
      INFO(diskify::to_string(method) << ", threads 1 against " << threads);
      Mesh a = spot_charts();
      Mesh b = a;
      auto oa = options_for(method, 1024);
      auto ob = oa;
      oa.threads = 1;
      ob.threads = threads;
      const auto ra = diskify::pack(a, oa);
      const auto rb = diskify::pack(b, ob);
      CHECK(ra.attempts == rb.attempts);
      CHECK(std::memcmp(&ra.utilization, &rb.utilization, sizeof(double)) == 0);
      CHECK(std::memcmp(&ra.scale, &rb.scale, sizeof(double)) == 0);
      CHECK(differing_uvs(a, b) == 0);
    }
  Mesh mesh = spot_charts();
  auto o = options_for(PackMethod::horizon, 1024);
  o.threads = -1;
  expect_error([&] { diskify::pack(mesh, o); }, diskify::ErrorCode::invalid_option, "threads");
}

TEST_CASE("pack_at_least: no packing below the scale asked for, the UVs untouched") {
  for (PackMethod method : {PackMethod::skyline, PackMethod::horizon}) {
    INFO(diskify::to_string(method));
    Mesh start = spot_charts();
    Mesh plain = start;
    const auto o = options_for(method, 1024);
    const diskify::PackResult full = diskify::pack(plain, o);
    // Above what the search found: at most one packing per order, and nothing written.
    Mesh above = start;
    diskify::PackResult r;
    CHECK_FALSE(diskify::pack_at_least(above, o, 1.5 * full.scale, r));
    CHECK(differing_uvs(above, start) == 0);
    // Below it: a packing at that scale or larger.
    Mesh below = start;
    REQUIRE(diskify::pack_at_least(below, o, 0.8 * full.scale, r));
    CHECK(r.scale >= 0.8 * full.scale);
    CHECK(r.scale > 0.95 * full.scale);
    check_packing(below, r, o);
    check_density(below, r);
    diskify::PackResult again;
    Mesh twice = start;
    REQUIRE(diskify::pack_at_least(twice, o, 0.8 * full.scale, again));
    CHECK(differing_uvs(twice, below) == 0);
    for (const double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
      expect_error([&] { diskify::pack_at_least(twice, o, bad, again); },
                   diskify::ErrorCode::invalid_option, "scale");
  }
  Mesh mesh = spot_charts();
  diskify::PackResult r;
  expect_error([&] { diskify::pack_at_least(mesh, options_for(PackMethod::grid), 0.1, r); },
               diskify::ErrorCode::invalid_option, "grid");
}

TEST_CASE("pack: 1280 charts, fast") {
  Mesh mesh = icosphere_patches(5, 3);
  REQUIRE(region_count(mesh) == 1280);
  diskify::parameterize_tutte(mesh);
  const auto start = std::chrono::steady_clock::now();
  const auto result = diskify::pack(mesh);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("1280 charts packed in " << seconds << " s, utilization " << result.utilization << ", "
                                   << result.attempts << " packings tried");
  // A guard against a blow-up, not a benchmark: ~0.9 s in Release on the project's machine
  // (12 packings of 1280 rounded outlines, searching the holes; above the default hole_charts
  // they now rest on each other, faster); sanitizer builds run several times slower.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  CHECK(seconds < 30.0);
#else
  CHECK(seconds < 10.0);
#endif
  diskify::PackOptions o;
  check_packing(mesh, result, o);
  check_density(mesh, result);
}

TEST_CASE("pack: degenerate charts") {
  // Chart 0: a normal triangle. Chart 1: UVs collapsed to one point. Chart 2: a 3D triangle with
  // zero area (collinear corners) but a proper UV triangle: sized by edge length.
  diskify::Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},  {5, 0, 0}, {6, 0, 0},
              {5, 1, 0}, {9, 0, 0}, {10, 0, 0}, {11, 0, 0}};
  s.add_face({0, 1, 2});
  s.add_face({3, 4, 5});
  s.add_face({6, 7, 8});
  Mesh mesh = build_mesh(s);
  set_regions(mesh, [](int f, const Vec3&) { return f; });
  diskify::parameterize_tutte(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  for (HalfedgeHandle h : mesh.fh_range(FaceHandle(1))) uv[h] = Vec2(3, 3);
  const auto o = options_for(PackMethod::horizon, 256, 4);
  const auto result = diskify::pack(mesh, o);
  int outside = 0;
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f))
      if (!(uv[h][0] >= 0 && uv[h][0] <= 1 && uv[h][1] >= 0 && uv[h][1] <= 1)) ++outside;
  CHECK(outside == 0);
  const auto t1 = face_uvs(mesh, FaceHandle(1));
  CHECK(t1[0] == t1[1]);
  CHECK(t1[1] == t1[2]);
  // Chart 2's UV perimeter equals its 3D perimeter (4) times the common scale.
  const auto t2 = face_uvs(mesh, FaceHandle(2));
  const double perimeter = (t2[1] - t2[0]).norm() + (t2[2] - t2[1]).norm() + (t2[0] - t2[2]).norm();
  CHECK(perimeter == doctest::Approx(4.0 * result.scale).epsilon(1e-9));
  CHECK(signed_area(t2) > 0);
  const RasterCheck raster = rasterize(mesh, 256, 3);
  CHECK(raster.shared == 0);
  CHECK(raster.too_close == 0);
}

TEST_CASE("pack: method grid dispatches to pack_grid") {
  Mesh a = icosphere_octants(2);
  diskify::parameterize_tutte(a);
  Mesh b = a;
  diskify::PackOptions o;
  o.method = PackMethod::grid;
  const auto ra = diskify::pack(a, o);
  const auto rb = diskify::pack_grid(b);
  CHECK(ra.method == PackMethod::grid);
  CHECK(ra.grid_side == 3);
  CHECK(ra.utilization == rb.utilization);
}

TEST_CASE("pack: invalid options") {
  Mesh mesh = icosphere_octants(2);
  diskify::parameterize_tutte(mesh);
  using diskify::ErrorCode;
  for (int resolution : {0, -5, 40000}) {
    auto o = options_for(PackMethod::horizon, resolution);
    expect_error([&] { diskify::pack(mesh, o); }, ErrorCode::invalid_option, "resolution");
  }
  for (double padding : {-1.0, 256.0, std::numeric_limits<double>::quiet_NaN()}) {
    auto o = options_for(PackMethod::skyline, 256, padding);
    expect_error([&] { diskify::pack(mesh, o); }, ErrorCode::invalid_option, "padding");
  }
  auto o = options_for(PackMethod::horizon);
  o.orientations = 3;
  expect_error([&] { diskify::pack(mesh, o); }, ErrorCode::invalid_option, "orientations");
  for (int angles : {0, -1, 91}) {
    auto oa = options_for(PackMethod::horizon);
    oa.angles = angles;
    expect_error([&] { diskify::pack(mesh, oa); }, ErrorCode::invalid_option, "angles");
  }
  SUBCASE("too many charts for the padding") {
    Mesh many = icosphere_patches(4, 3);  // 1280 charts
    diskify::parameterize_tutte(many);
    auto tiny = options_for(PackMethod::horizon, 64, 4);  // room for 16 x 16 padded charts
    expect_error([&] { diskify::pack(many, tiny); }, ErrorCode::invalid_option, "do not fit");
  }
  SUBCASE("non-finite UV") {
    auto uv = diskify::halfedge_uv(mesh);
    uv[mesh.halfedge_handle(FaceHandle(3))] = Vec2(0, std::numeric_limits<double>::infinity());
    expect_error([&] { diskify::pack(mesh); }, ErrorCode::invalid_input, "non-finite UV");
  }
}

/// Flat fans (a centre and `sides` rim points), one region each: a big disk of radius 1 and
/// `small` disks of radius `r`, far apart in 3D. UVs are the fans' own (x, y).
Mesh big_and_small_disks(int small, double r) {
  diskify::Soup soup;
  auto fan = [&soup](double cx, double radius, int sides) {
    const int centre = static_cast<int>(soup.points.size());
    soup.points.push_back(Vec3(cx, 0, 0));
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * kPi * i / sides;
      soup.points.push_back(Vec3(cx + radius * std::cos(a), radius * std::sin(a), 0));
    }
    for (int i = 0; i < sides; ++i)
      soup.add_face({centre, centre + 1 + i, centre + 1 + (i + 1) % sides});
  };
  fan(0.0, 1.0, 96);
  for (int i = 0; i < small; ++i) fan(3.0 + i, r, 12);
  Mesh mesh = build_mesh(soup);
  set_regions(mesh, [](int f, const Vec3&) { return f < 96 ? 0 : 1 + (f - 96) / 12; });
  planar_uvs(mesh, 0.0);
  return mesh;
}

/// Packs big_and_small_disks(40, 0.08) with horizon, padding 2 at 1024, `hole_charts` and
/// `hole_work`; checks the packing and returns how many small disks have their centre under the
/// big disk's lower arc (in a pocket at the floor that no chart dropped from above can reach).
int small_disks_under_the_arc(int hole_charts,
                              double hole_work = diskify::PackOptions{}.hole_work) {
  Mesh mesh = big_and_small_disks(40, 0.08);
  auto o = options_for(PackMethod::horizon, 1024, 2);
  o.hole_charts = hole_charts;
  o.hole_work = hole_work;
  const auto result = diskify::pack(mesh, o);
  check_packing(mesh, result, o);
  auto region = diskify::face_region(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  const int k = region_count(mesh);
  std::vector<Vec2> lo(static_cast<std::size_t>(k), Vec2(1, 1)), hi(lo.size(), Vec2(0, 0));
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f))
      for (int d = 0; d < 2; ++d) {
        lo[region[f]][d] = std::min(lo[region[f]][d], uv[h][d]);
        hi[region[f]][d] = std::max(hi[region[f]][d], uv[h][d]);
      }
  const Vec2 centre = 0.5 * (lo[0] + hi[0]);
  const double radius = 0.5 * (hi[0][0] - lo[0][0]);
  int under = 0;
  for (int c = 1; c < k; ++c) {
    const Vec2 m = 0.5 * (lo[c] + hi[c]);
    const double dx = m[0] - centre[0];
    if (std::abs(dx) < radius && m[1] < centre[1] - std::sqrt(radius * radius - dx * dx)) ++under;
  }
  INFO("hole_charts " << hole_charts << ": small charts under the big one's arc: " << under
                      << ", utilization " << result.utilization);
  return under;
}

TEST_CASE("pack: horizon drops small charts into the holes under a round chart") {
  // The big disk goes first, onto the floor; its lower arc leaves two pockets at the floor.
  // The horizon packer searches the free space, so some small disks land in them.
  CHECK(small_disks_under_the_arc(diskify::PackOptions{}.hole_charts) >= 2);
}

TEST_CASE("pack: above hole_charts charts, horizon outlines rest on the ones below") {
  // The same 41 charts with hole_charts 40: none reaches the pockets, the packing is still
  // valid. (The default, 1000, keeps soups of thousands of one-triangle charts fast.)
  CHECK(small_disks_under_the_arc(41) >= 2);
  CHECK(small_disks_under_the_arc(40) == 0);
  Mesh mesh = big_and_small_disks(2, 0.08);
  auto o = options_for(PackMethod::horizon, 1024, 2);
  o.hole_charts = -1;
  expect_error([&] { diskify::pack(mesh, o); }, diskify::ErrorCode::invalid_option, "hole_charts");
}

TEST_CASE("pack: over the hole search's budget, the remaining outlines rest on the ones below") {
  // With a budget of 0, every chart after the first (the big disk) rests on the columns' tops;
  // the default budget reaches the pockets.
  CHECK(small_disks_under_the_arc(1000, 0.0) == 0);
  CHECK(small_disks_under_the_arc(1000) >= 2);
  Mesh mesh = big_and_small_disks(2, 0.08);
  auto o = options_for(PackMethod::horizon, 1024, 2);
  o.hole_work = -1.0;
  expect_error([&] { diskify::pack(mesh, o); }, diskify::ErrorCode::invalid_option, "hole_work");
}

TEST_CASE("pack: charts with extreme UV scales stay in the unit square") {
  // The UVs a free-boundary map may leave on a tiny or degenerate chart: an area that underflows
  // to a subnormal (a density of +inf), coordinates near overflow, a sliver, far from the origin.
  const std::vector<std::array<Vec2, 3>> cases = {
      {Vec2(0, 0), Vec2(1e-160, 0), Vec2(0, 1e-160)},
      {Vec2(0, 0), Vec2(1e-300, 0), Vec2(0, 1e-300)},
      {Vec2(0, 0), Vec2(1e300, 0), Vec2(0, 1e300)},
      {Vec2(1e200, 1e200), Vec2(1e200 + 1e190, 1e200), Vec2(1e200, 1e200 + 1e190)},
      {Vec2(0, 0), Vec2(1, 0), Vec2(0.5, 1e-300)},
      {Vec2(0, 0), Vec2(1e-300, 0), Vec2(2e-300, 0)},
      {Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)},
  };
  for (PackMethod method : {PackMethod::horizon, PackMethod::skyline, PackMethod::grid})
    for (std::size_t i = 0; i < cases.size(); ++i) {
      CAPTURE(i);
      const std::string name = diskify::to_string(method);
      CAPTURE(name);
      diskify::Soup s;
      s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
      s.add_face({0, 1, 2});
      s.add_face({3, 4, 5});
      Mesh mesh = build_mesh(s);
      set_regions(mesh, [](int f, const Vec3&) { return f; });
      diskify::parameterize_tutte(mesh);
      auto uv = diskify::halfedge_uv(mesh);
      int k = 0;
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(1))) uv[h] = cases[i][k++];
      const auto o = options_for(method, 256, 4);
      CHECK_NOTHROW(diskify::pack(mesh, o));
      int outside = 0;
      for (FaceHandle f : mesh.faces())
        for (HalfedgeHandle h : mesh.fh_range(f))
          if (!(uv[h][0] >= 0 && uv[h][0] <= 1 && uv[h][1] >= 0 && uv[h][1] <= 1)) ++outside;
      CHECK(outside == 0);
      CHECK(signed_area(face_uvs(mesh, FaceHandle(0))) > 0);
    }
}
