// Tests of parameterize_tutte and pack_grid. Meshes are built directly with OpenMesh from the
// fixtures' (manifold, consistently oriented) soups, so these tests do not depend on repair.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/mesh.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "fixtures.hpp"

namespace {

using checks::build_mesh;
using checks::centroid;
using checks::expect_error;
using checks::region_count;
using checks::set_regions;

using diskify::ErrorCode;
using diskify::Mesh;
using diskify::Vec2;
using diskify::Vec3;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

constexpr double kPi = 3.14159265358979323846;

/// Triangle soup -> OpenMesh mesh, one mesh vertex per soup point; `flip` reverses every face.
/// Soup a followed by soup b (b's indices shifted), no shared vertices.
diskify::Soup concat(const diskify::Soup& a, const diskify::Soup& b, Vec3 shift) {
  diskify::Soup s = a;
  const int base = static_cast<int>(s.points.size());
  for (const Vec3& p : b.points) s.points.push_back(p + shift);
  for (std::size_t f = 0; f < b.n_faces(); ++f) {
    std::vector<int> idx;
    for (int i = 0; i < b.degree(f); ++i) idx.push_back(b.face(f)[i] + base);
    s.add_face(idx);
  }
  return s;
}

/// k disjoint triangles side by side.
diskify::Soup separate_triangles(int k) {
  diskify::Soup s;
  for (int i = 0; i < k; ++i) {
    const double x = 2.0 * i;
    s.points.push_back(Vec3(x, 0, 0));
    s.points.push_back(Vec3(x + 1, 0, 0));
    s.points.push_back(Vec3(x, 1 + 0.1 * i, 0));
    s.add_face({3 * i, 3 * i + 1, 3 * i + 2});
  }
  return s;
}

/// Independent disk test of region r (std::map based, no halfedge walking): "" if the region is
/// a disk, else what is wrong.
std::string disk_problem(Mesh& mesh, int r) {
  auto region = diskify::face_region(mesh);
  std::vector<int> faces;
  for (FaceHandle f : mesh.faces())
    if (region[f] == r) faces.push_back(f.idx());
  if (faces.empty()) return "empty";
  std::set<int> vertices;
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f : faces) {
    std::vector<int> v;
    for (VertexHandle vh : mesh.fv_range(FaceHandle(f))) v.push_back(vh.idx());
    for (int i = 0; i < 3; ++i) {
      vertices.insert(v[i]);
      edge_faces[std::minmax(v[i], v[(i + 1) % 3])].push_back(f);
    }
  }
  const long long chi = static_cast<long long>(vertices.size()) -
                        static_cast<long long>(edge_faces.size()) +
                        static_cast<long long>(faces.size());
  if (chi != 1) return "chi = " + std::to_string(chi);
  std::map<int, std::vector<int>> boundary_adj;
  std::map<int, int> parent;  // union-find over faces
  for (int f : faces) parent[f] = f;
  std::function<int(int)> find = [&](int x) {
    return parent[x] == x ? x : parent[x] = find(parent[x]);
  };
  for (const auto& [edge, fs] : edge_faces) {
    if (fs.size() == 1) {
      boundary_adj[edge.first].push_back(edge.second);
      boundary_adj[edge.second].push_back(edge.first);
    } else if (fs.size() == 2) {
      parent[find(fs[0])] = find(fs[1]);
    } else {
      return "edge with more than two faces";
    }
  }
  std::set<int> roots;
  for (int f : faces) roots.insert(find(f));
  if (roots.size() != 1) return "not edge-connected";
  if (boundary_adj.empty()) return "no boundary";
  for (const auto& [v, adj] : boundary_adj)
    if (adj.size() != 2)
      return "boundary vertex " + std::to_string(v) + " has boundary degree " +
             std::to_string(adj.size());
  const int start = boundary_adj.begin()->first;
  int prev = -1, cur = start;
  std::size_t length = 0;
  do {
    const std::vector<int>& adj = boundary_adj[cur];
    const int next = adj[0] != prev ? adj[0] : adj[1];
    prev = cur;
    cur = next;
    ++length;
  } while (cur != start && length <= boundary_adj.size());
  if (length != boundary_adj.size()) return "more than one boundary loop";
  return "";
}

void require_all_disks(Mesh& mesh) {
  const int k = region_count(mesh);
  for (int r = 0; r < k; ++r) {
    INFO("region " << r);
    REQUIRE(disk_problem(mesh, r) == "");
  }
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

/// UV of (vertex, region) read from the corners; also counts corners that disagree.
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

/// Checks every property Tutte's embedding must have on every region of the mesh, with the
/// boundary on `shape`: the circle puts it on the unit circle, the ellipse inside the unit disk,
/// the rounded curve inside [-1, 1]^2.
void check_tutte(Mesh& mesh, const diskify::ParameterizeResult& result,
                 diskify::BoundaryShape shape) {
  const bool on_circle = shape == diskify::BoundaryShape::circle;
  const bool in_square = shape == diskify::BoundaryShape::rounded;
  auto region = diskify::face_region(mesh);
  CHECK(result.charts == static_cast<std::size_t>(region_count(mesh)));
  CHECK(result.flipped_triangles == 0);
  CHECK(result.degenerate_triangles == 0);
  int nonpositive = 0;
  double min_area = std::numeric_limits<double>::infinity();
  for (FaceHandle f : mesh.faces()) {
    const double a = face_uv_area(mesh, f);
    min_area = std::min(min_area, a);
    if (!(a > 0.0)) ++nonpositive;
  }
  CHECK(nonpositive == 0);
  CHECK(min_area > 0.0);

  int inconsistent = 0;
  const auto charts = chart_uvs(mesh, inconsistent);
  CHECK(inconsistent == 0);
  double circle_error = 0.0, harmonic_error = 0.0, outside = 0.0;
  std::size_t n_boundary = 0;
  for (const auto& [key, p] : charts) {
    const VertexHandle v(key.first);
    const int r = key.second;
    outside =
        std::max(outside, (in_square ? std::max(std::abs(p[0]), std::abs(p[1])) : p.norm()) - 1.0);
    bool interior = !mesh.is_boundary(v);
    for (FaceHandle f : mesh.vf_range(v)) interior = interior && region[f] == r;
    if (!interior) {
      ++n_boundary;
      circle_error = std::max(circle_error, std::abs(p.norm() - 1.0));
      continue;
    }
    Vec2 mean(0, 0);
    int degree = 0;
    for (VertexHandle w : mesh.vv_range(v)) {
      mean += charts.at({w.idx(), r});
      ++degree;
    }
    mean /= degree;
    harmonic_error = std::max(harmonic_error, (p - mean).norm());
  }
  CHECK(n_boundary > 0);
  if (on_circle) CHECK(circle_error <= 1e-12);
  CHECK(harmonic_error <= 1e-9);
  CHECK(outside <= 1e-12);
}

/// UV of mesh vertex v in the chart of its (single) region.
Vec2 uv_of(Mesh& mesh, int v) {
  auto uv = diskify::halfedge_uv(mesh);
  for (HalfedgeHandle h : mesh.vih_range(VertexHandle(v)))
    if (!mesh.is_boundary(h)) return uv[h];
  FAIL("vertex without a face");
  return Vec2(0, 0);
}

/// Angle of q, measured counter-clockwise from the direction of `ref`, in [0, 2pi).
double angle_from(const Vec2& ref, const Vec2& q) {
  double a = std::atan2(q[1], q[0]) - std::atan2(ref[1], ref[0]);
  while (a < 0) a += 2 * kPi;
  while (a >= 2 * kPi) a -= 2 * kPi;
  return a;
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

Mesh cylinder_sectors(int sectors) {
  Mesh mesh = build_mesh(fixtures::open_cylinder(24, 8));
  set_regions(mesh, [sectors](int, const Vec3& c) {
    double a = std::atan2(c[1], c[0]);
    if (a < 0) a += 2 * kPi;
    return std::min(sectors - 1, static_cast<int>(a / (2 * kPi / sectors)));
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

diskify::ParameterizeOptions tutte_on(diskify::BoundaryShape shape) {
  diskify::ParameterizeOptions o;
  o.boundary = shape;
  return o;
}

/// parameterize_tutte with the boundary on the fitted rounded curve (the default), on the
/// fitted ellipse, then on the circle: every check of check_tutte holds for each, and the mesh
/// keeps the circle's UVs.
void check_tutte(Mesh& mesh) {
  using diskify::BoundaryShape;
  INFO("rounded (default)");
  check_tutte(mesh, diskify::parameterize_tutte(mesh), BoundaryShape::rounded);
  INFO("ellipse");
  check_tutte(mesh, diskify::parameterize_tutte(mesh, tutte_on(BoundaryShape::ellipse)),
              BoundaryShape::ellipse);
  INFO("circle");
  check_tutte(mesh, diskify::parameterize_tutte(mesh, tutte_on(BoundaryShape::circle)),
              BoundaryShape::circle);
}
}  // namespace

// ------------------------------------------------------------------------------------------------
// parameterize_tutte

TEST_CASE("parameterize: disk(8) as one region") {
  Mesh mesh = build_mesh(fixtures::disk(8));
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: reversed orientation still gives positive UV areas") {
  Mesh mesh = build_mesh(fixtures::disk(6), /*flip=*/true);
  set_regions(mesh, [](int, const Vec3& c) { return c[0] < 3 ? 0 : 1; });
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: icosphere split into 8 octants") {
  Mesh mesh = icosphere_octants(3);
  REQUIRE(region_count(mesh) == 8);
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: icosphere in 320 small regions (scratch reuse across regions)") {
  Mesh mesh = icosphere_patches(4, 2);
  REQUIRE(region_count(mesh) == 320);
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: open cylinder split into 3 sectors") {
  Mesh mesh = cylinder_sectors(3);
  REQUIRE(region_count(mesh) == 3);
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: torus split into 4 (u, v) quadrants") {
  Mesh mesh = torus_quadrants();
  REQUIRE(region_count(mesh) == 4);
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: every face its own region") {
  Mesh mesh = build_mesh(fixtures::disk(3));
  set_regions(mesh, [](int f, const Vec3&) { return f; });
  require_all_disks(mesh);
  check_tutte(mesh);
}

TEST_CASE("parameterize: single triangle is inscribed in the circle by arc length") {
  diskify::Soup s;
  s.points = {{0, 0, 0}, {3, 0, 0}, {0, 4, 0}};  // edges 3, 5, 4: total 12
  s.add_face({0, 1, 2});
  Mesh mesh = build_mesh(s);
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  const auto result = diskify::parameterize_tutte(mesh, tutte_on(diskify::BoundaryShape::circle));
  check_tutte(mesh, result, diskify::BoundaryShape::circle);
  const Vec2 a = uv_of(mesh, 0), b = uv_of(mesh, 1), c = uv_of(mesh, 2);
  CHECK(std::abs(angle_from(a, b) - 2 * kPi * 3 / 12) <= 1e-12);
  CHECK(std::abs(angle_from(a, c) - 2 * kPi * 8 / 12) <= 1e-12);
  // Points at 0, 90 and 240 degrees: area = (1/2) |(b - a) x (c - a)|, computed by hand.
  const double expected = 0.5 * (1.0 + std::sqrt(3.0) / 2.0 + 0.5);
  CHECK(face_uv_area(mesh, FaceHandle(0)) == doctest::Approx(expected).epsilon(1e-12));
}

TEST_CASE("parameterize: flat 3x3 grid, center maps to the origin") {
  // Boundary: 8 unit edges -> 8 points 45 degrees apart. The center's 6 neighbours miss two
  // diametrically opposite boundary points ((2,0) and (0,2)), so their mean is exactly 0.
  Mesh mesh = build_mesh(fixtures::disk(2));
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  check_tutte(mesh);
  const Vec2 center = uv_of(mesh, 4);  // grid vertex (1,1)
  CHECK(center.norm() <= 1e-15);
}

TEST_CASE("parameterize: exact answer on a 3x3 grid with a lifted corner") {
  // disk(2) with vertex (2,2) lifted to z = sqrt(3): its two boundary edges get length 2, the
  // other six length 1; total 10. Walking counter-clockwise from (0,0), the boundary vertices
  // sit at arc length 0 (0,0), 1 (1,0), 2 (2,0), 3 (2,1), 5 (2,2), 7 (1,2), 8 (0,2), 9 (0,1),
  // i.e. at angles 36 degrees * arc. The center's neighbours are (0,0), (1,0), (2,1), (2,2),
  // (1,2), (0,1): angles 0, 36, 108, 180, 252, 324. Their mean is
  // ((1 + 2 cos 36 + 2 cos 108 - 1) / 6, 0) = ((cos 36 - cos 72) / 3, 0) = (1/6, 0).
  diskify::Soup s = fixtures::disk(2);
  s.points[8] = Vec3(2, 2, std::sqrt(3.0));  // vertex (i,j) has index 3 i + j
  Mesh mesh = build_mesh(s);
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  check_tutte(mesh);
  const Vec2 ref = uv_of(mesh, 0);
  const std::vector<std::pair<int, double>> arc = {{0, 0}, {3, 1}, {6, 2}, {7, 3},
                                                   {8, 5}, {5, 7}, {2, 8}, {1, 9}};
  for (const auto& [v, t] : arc) {
    INFO("vertex " << v);
    CHECK(std::abs(angle_from(ref, uv_of(mesh, v)) - 2 * kPi * t / 10) <= 1e-12);
  }
  // Center in the frame where (0,0) is at angle 0.
  const Vec2 c = uv_of(mesh, 4);
  const double phi = std::atan2(ref[1], ref[0]);
  const Vec2 rel(std::cos(phi) * c[0] + std::sin(phi) * c[1],
                 -std::sin(phi) * c[0] + std::cos(phi) * c[1]);
  CHECK(std::abs(rel[0] - 1.0 / 6.0) <= 1e-12);
  CHECK(std::abs(rel[1]) <= 1e-12);
}

TEST_CASE("parameterize: zero-length boundary edges") {
  SUBCASE("one zero-length edge is floored at 1e-3 x mean edge length") {
    // disk(2) with (1,0) moved onto (0,0): boundary lengths 0, 2, 1 x 6; mean 1; floor 1e-3.
    diskify::Soup s = fixtures::disk(2);
    s.points[3] = s.points[0];
    Mesh mesh = build_mesh(s);
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    check_tutte(mesh);  // ends on the circle: the angles below are the circle's
    const double expected = 2 * kPi * 1e-3 / 8.001;
    CHECK(angle_from(uv_of(mesh, 0), uv_of(mesh, 3)) == doctest::Approx(expected).epsilon(1e-9));
  }
  SUBCASE("a triangle with all corners equal gets uniform spacing") {
    diskify::Soup s;
    s.points = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
    s.add_face({0, 1, 2});
    Mesh mesh = build_mesh(s);
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    check_tutte(mesh);
    CHECK(std::abs(angle_from(uv_of(mesh, 0), uv_of(mesh, 1)) - 2 * kPi / 3) <= 1e-12);
    CHECK(std::abs(angle_from(uv_of(mesh, 0), uv_of(mesh, 2)) - 4 * kPi / 3) <= 1e-12);
    CHECK(face_uv_area(mesh, FaceHandle(0)) == doctest::Approx(3 * std::sqrt(3.0) / 4));
  }
}

TEST_CASE("parameterize: deep finger: exponentially small triangles are counted, never NaN") {
  // A tube 24 around and 100 rings deep, capped at the top, cut at its rim: Tutte shrinks the
  // rings geometrically toward the cap, so the deep triangles fall below the degenerate
  // threshold (1e-14 x the chart's UV area).
  const int nv = 100;
  diskify::Soup s = fixtures::open_cylinder(24, nv);
  const int apex = static_cast<int>(s.points.size());
  s.points.push_back(Vec3(0, 0, 0.25 * nv + 0.1));
  for (int i = 0; i < 24; ++i)
    s.add_face({i * (nv + 1) + nv, ((i + 1) % 24) * (nv + 1) + nv, apex});
  Mesh mesh = build_mesh(s);
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  REQUIRE(disk_problem(mesh, 0) == "");
  const auto result = diskify::parameterize_tutte(mesh, tutte_on(diskify::BoundaryShape::circle));
  std::vector<double> areas;
  double total = 0;
  int non_finite = 0;
  auto uv = diskify::halfedge_uv(mesh);
  for (FaceHandle f : mesh.faces()) {
    for (HalfedgeHandle h : mesh.fh_range(f))
      if (!std::isfinite(uv[h][0]) || !std::isfinite(uv[h][1]) || uv[h].norm() > 1 + 1e-12)
        ++non_finite;
    areas.push_back(face_uv_area(mesh, f));
    total += std::abs(areas.back());
  }
  CHECK(non_finite == 0);
  std::size_t degenerate = 0, negative = 0;
  for (double a : areas) {
    degenerate += std::abs(a) <= 1e-14 * total ? 1 : 0;
    negative += a < 0 ? 1 : 0;
  }
  CHECK(degenerate > 0);
  CHECK(result.degenerate_triangles == degenerate);
  CHECK(result.flipped_triangles == negative);
}

TEST_CASE("parameterize: non-disk regions throw a topology error") {
  SUBCASE("whole torus (no boundary)") {
    Mesh mesh = build_mesh(fixtures::torus(12, 6));
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    CHECK(disk_problem(mesh, 0) != "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk (no boundary");
  }
  SUBCASE("whole open cylinder (annulus: two boundary loops)") {
    Mesh mesh = build_mesh(fixtures::open_cylinder(12, 3));
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    CHECK(disk_problem(mesh, 0) != "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk (2 boundary loops)");
  }
  SUBCASE("torus minus one face (one boundary loop, Euler characteristic -1)") {
    Mesh mesh = build_mesh(fixtures::torus(12, 6));
    set_regions(mesh, [](int f, const Vec3&) { return f == 0 ? 1 : 0; });
    CHECK(disk_problem(mesh, 0) != "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk (Euler characteristic -1)");
  }
  SUBCASE("disk plus a torus in one region (one loop, chi = 1, but not connected)") {
    Mesh mesh = build_mesh(concat(fixtures::disk(3), fixtures::torus(8, 4), Vec3(10, 0, 0)));
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    CHECK(disk_problem(mesh, 0) != "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk (not edge-connected)");
  }
  SUBCASE("region whose boundary touches itself at a vertex") {
    // disk(3): face 7 is the second triangle of quad (1,0): (1,0), (2,1), (1,1). Only its corner
    // (1,0) is on the mesh boundary, so the rest of the grid is pinched there.
    Mesh mesh = build_mesh(fixtures::disk(3));
    std::vector<Vec3> corners;
    for (VertexHandle v : mesh.fv_range(FaceHandle(7))) corners.push_back(mesh.point(v));
    REQUIRE(corners == std::vector<Vec3>{Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0)});
    set_regions(mesh, [](int f, const Vec3&) { return f == 7 ? 1 : 0; });
    CHECK(disk_problem(mesh, 0) != "");
    CHECK(disk_problem(mesh, 1) == "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk (boundary vertex 4 is visited twice)");
  }
  SUBCASE("two wedges meeting at an interior vertex") {
    // disk(2) minus the two faces (0,0)(1,0)(1,1) and (1,1)(2,1)(2,2): the rest is two pieces
    // joined only at the center vertex.
    Mesh mesh = build_mesh(fixtures::disk(2));
    set_regions(mesh, [](int, const Vec3& c) {
      const bool t1 = std::abs(c[0] - 2.0 / 3) < 1e-9 && std::abs(c[1] - 1.0 / 3) < 1e-9;
      const bool t2 = std::abs(c[0] - 5.0 / 3) < 1e-9 && std::abs(c[1] - 4.0 / 3) < 1e-9;
      return t1 ? 1 : t2 ? 2 : 0;
    });
    REQUIRE(region_count(mesh) == 3);
    CHECK(disk_problem(mesh, 0) != "");
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::topology,
                 "region 0 is not a disk");
  }
}

TEST_CASE("parameterize: region ids must be 0..k-1") {
  Mesh mesh = build_mesh(fixtures::disk(2));
  SUBCASE("unassigned face") {
    set_regions(mesh, [](int f, const Vec3&) { return f == 3 ? -1 : 0; });
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::invalid_input,
                 "face 3 has no region");
    expect_error([&] { diskify::pack_grid(mesh); }, ErrorCode::invalid_input,
                 "face 3 has no region");
  }
  SUBCASE("unused id") {
    set_regions(mesh, [](int, const Vec3& c) { return c[0] < 1 ? 0 : 2; });
    expect_error([&] { diskify::parameterize_tutte(mesh); }, ErrorCode::invalid_input,
                 "region id 1 has no faces");
    expect_error([&] { diskify::pack_grid(mesh); }, ErrorCode::invalid_input,
                 "region id 1 has no faces");
  }
}

TEST_CASE("parameterize: mesh without faces") {
  Mesh mesh;
  const auto result = diskify::parameterize_tutte(mesh);
  CHECK(result.charts == 0);
  const auto packed = diskify::pack_grid(mesh);
  CHECK(packed.charts == 0);
  CHECK(packed.grid_side == 0);
}

// ------------------------------------------------------------------------------------------------
// pack_grid

namespace {

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  void add(const Vec2& p) {
    x0 = std::min(x0, p[0]);
    y0 = std::min(y0, p[1]);
    x1 = std::max(x1, p[0]);
    y1 = std::max(y1, p[1]);
  }
};

std::vector<Box> chart_boxes(Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  std::vector<Box> boxes(static_cast<std::size_t>(region_count(mesh)));
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) boxes[region[f]].add(uv[h]);
  return boxes;
}

/// Checks the packing invariants; returns the total |UV area|.
double check_packing(Mesh& mesh, const diskify::PackResult& result, double margin) {
  const int k = region_count(mesh);
  int p = 0;
  while (p * p < k) ++p;
  CHECK(result.charts == static_cast<std::size_t>(k));
  CHECK(result.grid_side == p);
  auto uv = diskify::halfedge_uv(mesh);
  int outside = 0;
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      const Vec2 q = uv[h];
      if (!(q[0] >= 0 && q[0] <= 1 && q[1] >= 0 && q[1] <= 1)) ++outside;
    }
  CHECK(outside == 0);
  const std::vector<Box> boxes = chart_boxes(mesh);
  const double eps = 1e-12;
  for (int c = 0; c < k; ++c) {
    INFO("chart " << c);
    const Box& b = boxes[c];
    const double col = c % p, row = c / p;
    CHECK(b.x0 >= (col + margin) / p - eps);
    CHECK(b.x1 <= (col + 1 - margin) / p + eps);
    CHECK(b.y0 >= (row + margin) / p - eps);
    CHECK(b.y1 <= (row + 1 - margin) / p + eps);
    // Scaled as large as the cell allows: the larger bbox side is exactly the usable cell side.
    CHECK(std::max(b.x1 - b.x0, b.y1 - b.y0) ==
          doctest::Approx((1 - 2 * margin) / p).epsilon(1e-12));
    for (int d = 0; d < c; ++d) {
      const Box& o = boxes[d];
      const bool overlap = b.x0 < o.x1 && o.x0 < b.x1 && b.y0 < o.y1 && o.y0 < b.y1;
      CHECK_FALSE(overlap);
    }
  }
  double area = 0;
  int nonpositive = 0;
  for (FaceHandle f : mesh.faces()) {
    const double a = face_uv_area(mesh, f);
    area += std::abs(a);
    if (!(a > 0)) ++nonpositive;
  }
  CHECK(nonpositive == 0);  // rotation + uniform scale keep the orientation
  CHECK(result.utilization == doctest::Approx(area).epsilon(1e-12));
  CHECK(result.utilization > 0);
  CHECK(result.utilization < 1);
  return area;
}

/// Distance between the UVs of two mesh vertices (each in its single chart).
double uv_distance(Mesh& mesh, int a, int b) {
  return (uv_of(mesh, a) - uv_of(mesh, b)).norm();
}

/// A 10 x 1 strip (11 x 2 vertices, vertex (i,j) has index 2 i + j) with its UVs set by hand to
/// its own (x, y) rotated by `angle`.
Mesh strip_with_uvs(double angle) {
  Mesh mesh =
      build_mesh(fixtures::grid(10, 1, false, false, [](int i, int j) { return Vec3(i, j, 0); }));
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  auto uv = diskify::halfedge_uv(mesh);
  const double c = std::cos(angle), s = std::sin(angle);
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      const Vec3 p = mesh.point(mesh.to_vertex_handle(h));
      uv[h] = Vec2(c * p[0] - s * p[1], s * p[0] + c * p[1]);
    }
  return mesh;
}

}  // namespace

TEST_CASE("pack: grid side and row-by-row cells from the bottom-left") {
  for (int k : {1, 2, 3, 4, 5, 9, 10, 16, 17}) {
    INFO("k = " << k);
    Mesh mesh = build_mesh(separate_triangles(k));
    set_regions(mesh, [](int f, const Vec3&) { return f; });
    diskify::parameterize_tutte(mesh);
    const auto result = diskify::pack_grid(mesh);
    check_packing(mesh, result, 0.02);
  }
  Mesh mesh = build_mesh(separate_triangles(5));
  set_regions(mesh, [](int f, const Vec3&) { return f; });
  diskify::parameterize_tutte(mesh);
  CHECK(diskify::pack_grid(mesh).grid_side == 3);
  // Chart 4 is in column 1, row 1 of the 3 x 3 grid: the middle cell.
  const Box b = chart_boxes(mesh)[4];
  CHECK(b.x0 > 1.0 / 3);
  CHECK(b.x1 < 2.0 / 3);
  CHECK(b.y0 > 1.0 / 3);
  CHECK(b.y1 < 2.0 / 3);
}

TEST_CASE("pack: Tutte charts of segmented meshes") {
  SUBCASE("icosphere octants") {
    Mesh mesh = icosphere_octants(3);
    diskify::parameterize_tutte(mesh);
    check_packing(mesh, diskify::pack_grid(mesh), 0.02);
  }
  SUBCASE("torus quadrants, margin 0.1") {
    Mesh mesh = torus_quadrants();
    diskify::parameterize_tutte(mesh);
    diskify::PackOptions options;
    options.margin = 0.1;
    check_packing(mesh, diskify::pack_grid(mesh, options), 0.1);
  }
  SUBCASE("320 icosphere patches, margin 0") {
    Mesh mesh = icosphere_patches(4, 2);
    diskify::parameterize_tutte(mesh);
    diskify::PackOptions options;
    options.margin = 0;
    const auto result = diskify::pack_grid(mesh, options);
    CHECK(result.grid_side == 18);
    auto uv = diskify::halfedge_uv(mesh);
    int outside = 0;
    for (FaceHandle f : mesh.faces())
      for (HalfedgeHandle h : mesh.fh_range(f)) {
        const Vec2 q = uv[h];
        if (!(q[0] >= 0 && q[0] <= 1 && q[1] >= 0 && q[1] <= 1)) ++outside;
      }
    CHECK(outside == 0);
    CHECK(result.utilization > 0);
    CHECK(result.utilization < 1);
  }
}

TEST_CASE("pack: deterministic, bit-identical UVs") {
  Mesh a = icosphere_octants(3);
  diskify::parameterize_tutte(a);
  Mesh b = a;
  const auto ra = diskify::pack_grid(a);
  const auto rb = diskify::pack_grid(b);
  CHECK(std::memcmp(&ra.utilization, &rb.utilization, sizeof(double)) == 0);
  auto ua = diskify::halfedge_uv(a);
  auto ub = diskify::halfedge_uv(b);
  int differ = 0;
  for (FaceHandle f : a.faces())
    for (HalfedgeHandle h : a.fh_range(f)) {
      const Vec2 p = ua[h], q = ub[h];
      if (std::memcmp(p.data(), q.data(), 2 * sizeof(double)) != 0) ++differ;
    }
  CHECK(differ == 0);
}

TEST_CASE("pack: rotation search") {
  const double target = 1 - 2 * 0.02;  // one chart: p = 1
  SUBCASE("an axis-aligned 10 x 1 strip is turned 45 degrees and scaled larger") {
    // Unrotated, the strip's bbox is 10 x 1 (scale target / 10); at 45 degrees it is
    // 11/sqrt(2) square (scale target sqrt(2) / 11), the best a square cell allows.
    Mesh rotated = strip_with_uvs(0.0), fixed = strip_with_uvs(0.0);
    diskify::PackOptions no_rotation;
    no_rotation.rotations = 1;
    check_packing(rotated, diskify::pack_grid(rotated), 0.02);
    check_packing(fixed, diskify::pack_grid(fixed, no_rotation), 0.02);
    const double s_rotated = uv_distance(rotated, 0, 20) / 10,
                 s_fixed = uv_distance(fixed, 0, 20) / 10;
    CHECK(s_fixed == doctest::Approx(target / 10).epsilon(1e-12));
    CHECK(s_rotated == doctest::Approx(target * std::sqrt(2.0) / 11).epsilon(1e-12));
    CHECK(s_rotated > 1.28 * s_fixed);
    // Turned counter-clockwise by 45 degrees: (0,0) -> (10,0) now points along (1,1).
    const Vec2 d = uv_of(rotated, 20) - uv_of(rotated, 0);
    CHECK(d[0] == doctest::Approx(d[1]).epsilon(1e-12));
    CHECK(d[0] > 0);
  }
  SUBCASE("a strip already on the diagonal is left unrotated (angle 0 is the unique best)") {
    Mesh mesh = strip_with_uvs(kPi / 4);
    check_packing(mesh, diskify::pack_grid(mesh), 0.02);
    CHECK(uv_distance(mesh, 0, 20) / 10 ==
          doctest::Approx(target * std::sqrt(2.0) / 11).epsilon(1e-12));
    const Vec2 d = uv_of(mesh, 20) - uv_of(mesh, 0);
    CHECK(d[0] == doctest::Approx(d[1]).epsilon(1e-12));
  }
  SUBCASE("exact ties resolve to the smallest angle") {
    // Tutte on the flat 3x3 grid puts the 8 boundary vertices 45 degrees apart and the center
    // at the origin: the chart is symmetric under a 45 degree turn, so with rotations = 2 the
    // candidates 0 and 45 degrees tie (up to rounding) and 0 must win.
    Mesh mesh = build_mesh(fixtures::disk(2));
    set_regions(mesh, [](int, const Vec3&) { return 0; });
    diskify::parameterize_tutte(mesh);
    const Vec2 before = uv_of(mesh, 0) - uv_of(mesh, 4);
    diskify::PackOptions options;
    options.rotations = 2;
    check_packing(mesh, diskify::pack_grid(mesh, options), 0.02);
    const Vec2 after = uv_of(mesh, 0) - uv_of(mesh, 4);
    const double turn = std::atan2(before[0] * after[1] - before[1] * after[0],
                                   before[0] * after[0] + before[1] * after[1]);
    CHECK(std::abs(turn) <= 1e-9);
  }
}

TEST_CASE("pack: large chart (convex hull search) matches a brute-force search") {
  // disk(20): 441 distinct UV points (> 256), so pack searches the hull; the test searches
  // all points. The Tutte UVs are sheared so that the best angle is well defined.
  Mesh mesh = build_mesh(fixtures::disk(20));
  set_regions(mesh, [](int, const Vec3&) { return 0; });
  diskify::parameterize_tutte(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f)) {
      const Vec2 q = uv[h];
      uv[h] = Vec2(3 * q[0] + q[1], 0.5 * q[1]);
    }
  int inconsistent = 0;
  std::vector<Vec2> points;
  for (const auto& entry : chart_uvs(mesh, inconsistent)) points.push_back(entry.second);
  REQUIRE(inconsistent == 0);
  REQUIRE(points.size() == 441);
  double best = std::numeric_limits<double>::infinity();
  int best_i = -1;
  for (int i = 0; i < 90; ++i) {
    const double t = kPi / 2 * i / 90, c = std::cos(t), s = std::sin(t);
    Box b;
    for (const Vec2& q : points) b.add(Vec2(c * q[0] - s * q[1], s * q[0] + c * q[1]));
    const double extent = std::max(b.x1 - b.x0, b.y1 - b.y0);
    if (extent < best) {
      best = extent;
      best_i = i;
    }
  }
  CHECK(best_i > 0);  // the sheared chart does need a turn
  const double before = uv_distance(mesh, 0, 440);
  check_packing(mesh, diskify::pack_grid(mesh), 0.02);
  const double scale = uv_distance(mesh, 0, 440) / before;
  CHECK(scale == doctest::Approx((1 - 2 * 0.02) / best).epsilon(1e-9));
}

TEST_CASE("pack: a chart collapsed to one point goes to its cell center") {
  Mesh mesh = build_mesh(separate_triangles(2));
  set_regions(mesh, [](int f, const Vec3&) { return f; });
  diskify::parameterize_tutte(mesh);
  auto uv = diskify::halfedge_uv(mesh);
  for (HalfedgeHandle h : mesh.fh_range(FaceHandle(1))) uv[h] = Vec2(5, 5);
  const auto result = diskify::pack_grid(mesh);
  CHECK(result.grid_side == 2);
  for (HalfedgeHandle h : mesh.fh_range(FaceHandle(1))) {
    CHECK(uv[h][0] == 0.75);
    CHECK(uv[h][1] == 0.25);
  }
  CHECK(result.utilization > 0);
  CHECK(result.utilization == doctest::Approx(std::abs(face_uv_area(mesh, FaceHandle(0)))));
}

TEST_CASE("pack: invalid options and UVs") {
  Mesh mesh = build_mesh(separate_triangles(2));
  set_regions(mesh, [](int f, const Vec3&) { return f; });
  diskify::parameterize_tutte(mesh);
  for (double margin : {-0.01, 0.5, 0.7, std::numeric_limits<double>::quiet_NaN()}) {
    diskify::PackOptions options;
    options.margin = margin;
    expect_error([&] { diskify::pack_grid(mesh, options); }, ErrorCode::invalid_option, "margin");
  }
  diskify::PackOptions options;
  options.rotations = 0;
  expect_error([&] { diskify::pack_grid(mesh, options); }, ErrorCode::invalid_option, "rotations");
  auto uv = diskify::halfedge_uv(mesh);
  uv[mesh.halfedge_handle(FaceHandle(1))] = Vec2(std::numeric_limits<double>::quiet_NaN(), 0);
  expect_error([&] { diskify::pack_grid(mesh); }, ErrorCode::invalid_input, "non-finite UV");
}
