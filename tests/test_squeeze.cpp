// Tests of split_squeezed_charts: a capped tube whose only boundary is at its root is squeezed
// exponentially by fixed-boundary maps; the split along the boundary cuts it lengthwise into
// two disks, and charts that are not squeezed are left alone.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <cmath>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/mesh.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/squeeze.hpp"
#include "diskify/topology.hpp"
#include "fixtures.hpp"

namespace {

using diskify::Mesh;
using diskify::Vec2;
using diskify::Vec3;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;

/// A tube 24 around (radius 1) and `rings` deep (0.25 apart), capped at the top: one disk
/// whose boundary is the open end.
Mesh finger(int rings) {
  diskify::Soup s = fixtures::open_cylinder(24, rings);
  const int apex = static_cast<int>(s.points.size());
  s.points.push_back(Vec3(0, 0, 0.25 * rings + 0.1));
  for (int i = 0; i < 24; ++i)
    s.add_face({i * (rings + 1) + rings, ((i + 1) % 24) * (rings + 1) + rings, apex});
  Mesh mesh = diskify::repair(s).mesh;
  auto region = diskify::face_region(mesh);
  for (FaceHandle f : mesh.faces()) region[f] = 0;
  return mesh;
}

double uv_area(Mesh& mesh, FaceHandle f) {
  auto uv = diskify::halfedge_uv(mesh);
  const HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  const Vec2 a = uv[h0], b = uv[h1], c = uv[h2];
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/// The smallest (UV share / 3D share) over the faces of each chart, minimized over charts.
double worst_share_ratio(Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  const std::vector<int> labels = checks::labels(mesh);
  int k = 0;
  for (int l : labels) k = std::max(k, l + 1);
  std::vector<double> a3(static_cast<std::size_t>(k), 0.0), auv(a3.size(), 0.0);
  for (FaceHandle f : mesh.faces()) {
    a3[region[f]] += mesh.calc_face_area(f);
    auv[region[f]] += std::abs(uv_area(mesh, f));
  }
  double worst = 1e300;
  for (FaceHandle f : mesh.faces())
    worst = std::min(worst, (std::abs(uv_area(mesh, f)) / auv[region[f]]) /
                                (mesh.calc_face_area(f) / a3[region[f]]));
  return worst;
}

}  // namespace

TEST_CASE("squeeze: a long capped tube is split until no chart is squeezed") {
  Mesh mesh = finger(80);  // 20 long, 6.3 around: Tutte shrinks the cap by ~e^-20 in length
  const diskify::ParameterizeOptions param;
  diskify::parameterize(mesh, param);
  const double before = worst_share_ratio(mesh);
  INFO("worst UV share / 3D share before: " << before);
  CHECK(before < 1e-8);

  const diskify::SqueezeResult result = diskify::split_squeezed_charts(mesh, param);
  CHECK(result.squeezed_charts == 1);
  // One split along the boundary cuts the tube lengthwise into two half tubes (disks whose
  // boundary runs up the tube), so one round suffices and nothing stays squeezed.
  CHECK(result.rounds == 1);
  CHECK(result.splits == 1);
  CHECK(result.remaining == 0);
  const int k = checks::check_disk_partition(mesh, checks::labels(mesh));
  CHECK(k == 2);
  CHECK(result.charts == static_cast<std::size_t>(k));
  CHECK(result.parameterization.charts == static_cast<std::size_t>(k));
  CHECK(result.parameterization.flipped_triangles == 0);
  CHECK(result.parameterization.degenerate_triangles == 0);
  const double after = worst_share_ratio(mesh);
  INFO("after: " << after << " with " << k << " charts");
  CHECK(after >= 1e-3);  // a crosswise split would leave the cap squeezed (~1e-8)
  for (FaceHandle f : mesh.faces()) CHECK(uv_area(mesh, f) > 0.0);

  // Same seed, same result.
  Mesh again = finger(80);
  diskify::parameterize(again, param);
  diskify::split_squeezed_charts(again, param);
  CHECK(checks::labels(again) == checks::labels(mesh));
  auto uv_a = diskify::halfedge_uv(mesh), uv_b = diskify::halfedge_uv(again);
  int differ = 0;
  for (FaceHandle f : mesh.faces())
    for (HalfedgeHandle h : mesh.fh_range(f))
      if (!(uv_a[h] == uv_b[h])) ++differ;
  CHECK(differ == 0);
}

TEST_CASE("squeeze: charts that are not squeezed are left alone; rounds 0 only measures") {
  Mesh mesh = finger(2);  // short: nothing is squeezed
  diskify::parameterize(mesh);
  const std::vector<int> labels = checks::labels(mesh);
  const diskify::SqueezeResult none = diskify::split_squeezed_charts(mesh, {});
  CHECK(none.squeezed_charts == 0);
  CHECK(none.rounds == 0);
  CHECK(none.charts == 1);
  CHECK(checks::labels(mesh) == labels);

  Mesh long_one = finger(80);
  diskify::parameterize(long_one);
  diskify::SqueezeOptions measure;
  measure.max_rounds = 0;
  const diskify::SqueezeResult r = diskify::split_squeezed_charts(long_one, {}, measure);
  CHECK(r.squeezed_charts == 1);
  CHECK(r.rounds == 0);
  CHECK(r.remaining == 1);
  CHECK(checks::labels(long_one) == std::vector<int>(long_one.n_faces(), 0));
}

TEST_CASE("squeeze: options out of range throw") {
  Mesh mesh = finger(2);
  diskify::parameterize(mesh);
  auto bad = [&](diskify::SqueezeOptions o) {
    CHECK_THROWS_AS(diskify::split_squeezed_charts(mesh, {}, o), diskify::Error);
  };
  diskify::SqueezeOptions o;
  o.ratio = -1;
  bad(o);
  o = {};
  o.fraction = 1.0;
  bad(o);
  o = {};
  o.max_rounds = -1;
  bad(o);
  o = {};
  o.samples = 1;
  bad(o);
}

TEST_CASE("squeeze: a disk of the cut pipeline gets a slit, and stays one disk") {
  Mesh mesh = finger(80);
  const std::size_t faces = mesh.n_faces(), vertices = mesh.n_vertices();
  const diskify::ParameterizeOptions param;
  diskify::parameterize(mesh, param);
  CHECK(worst_share_ratio(mesh) < 1e-8);

  const diskify::SqueezeResult result = diskify::slit_squeezed_disks(mesh, param);
  CHECK(result.squeezed_charts == 1);
  CHECK(result.rounds == 1);
  CHECK(result.splits == 1);  // one group of squeezed triangles, one slit
  CHECK(result.remaining == 0);
  CHECK(result.charts == 1);
  // The slit runs from the tip region down the tube to the rim: at least the tube's length in
  // edges, each edge giving one vertex copy; faces are kept.
  CHECK(result.slit_edges >= 40);
  CHECK(mesh.n_faces() == faces);
  CHECK(mesh.n_vertices() == vertices + result.slit_edges);
  const diskify::ComponentTopology ct = diskify::component_topology(mesh);
  REQUIRE(ct.components.size() == 1);
  CHECK(ct.components[0].is_disk());
  CHECK(ct.components[0].boundary_loops == 1);
  CHECK(checks::labels(mesh) == std::vector<int>(mesh.n_faces(), 0));
  CHECK(result.parameterization.flipped_triangles == 0);
  CHECK(result.parameterization.degenerate_triangles == 0);
  const double after = worst_share_ratio(mesh);
  INFO("worst UV share / 3D share after the slit: " << after);
  CHECK(after >= diskify::SqueezeOptions{}.ratio);
  // Every vertex copy sits where its original does.
  auto origin = diskify::vertex_origin(mesh);
  for (OpenMesh::VertexHandle v : mesh.vertices())
    CHECK(mesh.point(v) == mesh.point(OpenMesh::VertexHandle(origin[v])));
}
