#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "checks.hpp"
#include "diskify/cut.hpp"
#include "diskify/error.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/topology.hpp"
#include "fixtures.hpp"

using namespace diskify;

namespace {

struct Named {
  const char* name;
  Soup soup;
  int genus;  // for closed surfaces; -1 otherwise
};

std::vector<Named> categories() {
  return {
      {"tetrahedron", fixtures::tetrahedron(), 0},
      {"icosphere", fixtures::icosphere(3), 0},
      {"torus", fixtures::torus(), 1},
      {"voxel torus", fixtures::voxel_torus(), 1},
      {"double torus", fixtures::double_torus(), 2},
      {"triple torus", fixtures::triple_torus(), 3},
      {"open cylinder", fixtures::open_cylinder(), -1},
      {"disk", fixtures::disk(), -1},
      {"pair of pants", fixtures::pair_of_pants(), -1},
      {"moebius", fixtures::moebius(), -1},
      {"bowtie", fixtures::bowtie(), -1},
      {"fin", fixtures::fin(), -1},
      {"degenerate", fixtures::degenerate(), -1},
      {"several components", fixtures::several_components(), -1},
  };
}

/// Face vertex origins, in corner order from the face's halfedge handle.
std::vector<std::vector<int>> face_origins(Mesh& mesh) {
  auto origin = vertex_origin(mesh);
  std::vector<std::vector<int>> out;
  for (auto f : mesh.faces()) {
    std::vector<int> c;
    for (auto v : mesh.fv_range(f)) c.push_back(origin[v]);
    out.push_back(c);
  }
  return out;
}

/// First Betti number E - V + C of the cut network (as a graph on input vertices).
long cut_betti(Mesh& mesh, const std::vector<int>& cut_edges) {
  auto origin = vertex_origin(mesh);
  std::map<int, int> parent;
  std::function<int(int)> find = [&](int x) {
    return parent[x] == x ? x : parent[x] = find(parent[x]);
  };
  std::set<std::pair<int, int>> edges;
  for (int e : cut_edges) {
    const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
    const int a = origin[mesh.from_vertex_handle(h)], b = origin[mesh.to_vertex_handle(h)];
    edges.insert(std::minmax(a, b));
  }
  for (auto [a, b] : edges) parent.emplace(a, a), parent.emplace(b, b);
  for (auto [a, b] : edges) parent[find(a)] = find(b);
  long components = 0;
  for (auto& [v, p] : parent) components += find(v) == v ? 1 : 0;
  return long(edges.size()) - long(parent.size()) + components;
}

}  // namespace

TEST_CASE("cut: one disk per component on every fixture category, faces kept") {
  for (auto& c : categories()) {
    for (auto weight : {BoundaryWeight::length, BoundaryWeight::sharpness}) {
      CAPTURE(std::string(c.name));
      CAPTURE(std::string(to_string(weight)));
      RepairResult r = repair(c.soup);
      const auto before = face_origins(r.mesh);
      const std::size_t components = topology(r.mesh).components;
      CutOptions o;
      o.graph.weight = weight;
      o.segment.metric = weight == BoundaryWeight::length ? Metric::geodesic : Metric::isophotic;
      const CutResult cr = cut_to_disk(r.mesh, o);
      CHECK(cr.components == components);
      // Same faces, same corner order, modulo the origin map; new vertices at their origin.
      CHECK(face_origins(r.mesh) == before);
      auto origin = vertex_origin(r.mesh);
      for (auto v : r.mesh.vertices()) CHECK(r.mesh.point(v) == c.soup.points[origin[v]]);
      // Independent disk check of every component.
      const auto labels = checks::labels(r.mesh);
      CHECK(checks::check_disk_partition(r.mesh, labels) == int(components));
      // The closed surfaces' cut graphs have first Betti number 2g.
      if (c.genus >= 0) CHECK(cut_betti(r.mesh, cr.graph.cut_edges) == 2 * c.genus);
      // Tutte on the cut disks: no flips, no degenerate triangles (non-degenerate input).
      const ParameterizeResult p = parameterize_tutte(r.mesh);
      CHECK(p.flipped_triangles == 0);
      if (std::string(c.name) != "degenerate") CHECK(p.degenerate_triangles == 0);
    }
  }
}

TEST_CASE("cut: special cases") {
  SUBCASE("a disk is not cut") {
    RepairResult r = repair(fixtures::disk(8));
    const CutResult cr = cut_to_disk(r.mesh);
    CHECK(cr.graph.cut_edges.empty());
    CHECK(cr.cut.cut_edges == 0);
  }
  SUBCASE("a sphere in two regions is split further (Theorem 1 needs three)") {
    RepairResult r = repair(fixtures::icosphere(2));
    CutOptions o;
    o.segment.samples = 2;
    const CutResult cr = cut_to_disk(r.mesh, o);
    CHECK(cr.graph.regions >= 3);
    CHECK(cr.components == 1);
    CHECK(cr.graph.cut_edges.size() >= 2);
  }
  SUBCASE("boundary loops are connected by the cut") {
    RepairResult r = repair(fixtures::pair_of_pants());
    const CutResult cr = cut_to_disk(r.mesh);
    CHECK(cr.components == 1);
    CHECK(topology(r.mesh).boundary_loops == 1);
  }
  SUBCASE("a pillow of two faces") {
    Soup s;
    s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    s.add_face({0, 1, 2});
    s.add_face({0, 2, 1});
    RepairResult r = repair(s);
    REQUIRE(topology(r.mesh).euler() == 2);
    const CutResult cr = cut_to_disk(r.mesh);
    CHECK(cr.components == 1);
    CHECK(topology(r.mesh).is_disk());
  }
  SUBCASE("several components each become a disk") {
    RepairResult r = repair(fixtures::several_components());
    const CutResult cr = cut_to_disk(r.mesh);
    CHECK(cr.components == 3);
  }
}

TEST_CASE("cut: determinism") {
  RepairResult a = repair(fixtures::double_torus()), b = repair(fixtures::double_torus());
  CutOptions o;
  o.segment.seed = 3;
  const CutResult ca = cut_to_disk(a.mesh, o), cb = cut_to_disk(b.mesh, o);
  CHECK(ca.graph.cut_edges == cb.graph.cut_edges);
  parameterize_tutte(a.mesh);
  parameterize_tutte(b.mesh);
  auto ua = halfedge_uv(a.mesh), ub = halfedge_uv(b.mesh);
  bool same = a.mesh.n_halfedges() == b.mesh.n_halfedges();
  for (auto h : a.mesh.halfedges())
    if (!a.mesh.is_boundary(h)) same = same && ua[h] == ub[h];
  CHECK(same);
}

TEST_CASE("cut_mesh: cycles and cuts touching the boundary, exact counts") {
  SUBCASE("torus along a meridian and a longitude") {
    const int nu = 12, nv = 6;
    RepairResult r = repair(fixtures::torus(nu, nv));
    auto cut = edge_cut(r.mesh);
    // Grid vertex (i, j) has index i * nv + j. Meridian: i = 0; longitude: j = 0.
    std::size_t marked = 0;
    for (auto e : r.mesh.edges()) {
      const auto h = r.mesh.halfedge_handle(e, 0);
      const int a = r.mesh.from_vertex_handle(h).idx(), b = r.mesh.to_vertex_handle(h).idx();
      const bool meridian = a / nv == 0 && b / nv == 0;
      const bool longitude = a % nv == 0 && b % nv == 0;
      if (meridian || longitude) cut[e] = true, ++marked;
    }
    REQUIRE(marked == nu + nv);
    const CutMeshResult cm = cut_mesh(r.mesh);
    CHECK(cm.cut_edges == std::size_t(nu + nv));
    // The crossing vertex has 4 wedges (3 copies), every other loop vertex 2 (1 copy).
    CHECK(cm.new_vertices == std::size_t(3 + (nu - 1) + (nv - 1)));
    CHECK_NOTHROW(validate_disks(r.mesh));
    const Topology t = topology(r.mesh);
    CHECK(t.boundary_loops == 1);
    CHECK(t.boundary_edges == std::size_t(2 * (nu + nv)));
  }
  SUBCASE("open cylinder along one vertical line from boundary to boundary") {
    const int nu = 10, nv = 4;
    RepairResult r = repair(fixtures::open_cylinder(nu, nv));
    auto cut = edge_cut(r.mesh);
    // Grid vertex (i, j) has index i * (nv + 1) + j; the line i = 0.
    for (auto e : r.mesh.edges()) {
      const auto h = r.mesh.halfedge_handle(e, 0);
      const int a = r.mesh.from_vertex_handle(h).idx(), b = r.mesh.to_vertex_handle(h).idx();
      if (a / (nv + 1) == 0 && b / (nv + 1) == 0) cut[e] = true;
    }
    const CutMeshResult cm = cut_mesh(r.mesh);
    CHECK(cm.cut_edges == std::size_t(nv));
    CHECK(cm.new_vertices == std::size_t(nv + 1));
    CHECK_NOTHROW(validate_disks(r.mesh));
  }
  SUBCASE("an interior slit keeps its end vertices") {
    RepairResult r = repair(fixtures::disk(6));
    auto cut = edge_cut(r.mesh);
    // Two interior edges along y = 3 between x = 2..4 (vertex (i, j) has index i * 7 + j).
    int marked = 0;
    for (auto e : r.mesh.edges()) {
      const auto h = r.mesh.halfedge_handle(e, 0);
      const int a = r.mesh.from_vertex_handle(h).idx(), b = r.mesh.to_vertex_handle(h).idx();
      const int ai = a / 7, aj = a % 7, bi = b / 7, bj = b % 7;
      if (aj == 3 && bj == 3 && std::min(ai, bi) >= 2 && std::max(ai, bi) <= 4)
        cut[e] = true, ++marked;
    }
    REQUIRE(marked == 2);
    const CutMeshResult cm = cut_mesh(r.mesh);
    CHECK(cm.new_vertices == 1);  // only the middle vertex has two wedges
    const Topology t = topology(r.mesh);
    CHECK(t.boundary_loops == 2);  // the outer boundary and the slit: an annulus now
    CHECK(t.euler() == 0);
  }
}

TEST_CASE("cut graph: single-point contacts are not edges; one edge per boundary component") {
  // Four quadrants of a square: the diagonal pairs touch only at the center vertex.
  RepairResult q = repair(fixtures::disk(4));
  std::vector<int> labels(q.mesh.n_faces());
  for (auto f : q.mesh.faces()) {
    const auto c = q.mesh.calc_face_centroid(f);
    labels[f.idx()] = (c[0] < 2.0 ? 0 : 1) + (c[1] < 2.0 ? 0 : 2);
  }
  const CutGraphResult g = compute_cut_graph(q.mesh, labels);
  REQUIRE(g.segments.size() == 4);
  for (const auto& s : g.segments) {
    CHECK_FALSE((s.region_a == 0 && s.region_b == 3));
    CHECK_FALSE((s.region_a == 1 && s.region_b == 2));
    CHECK(s.edges.size() == 2);  // each shared side is two grid edges long
    CHECK(s.length == doctest::Approx(2.0));
  }
  CHECK(g.tree_segments == 3);
  CHECK(g.cut_segments == 1);
  // Length weights: w = L* - L_B, all equal here (ties broken by segment id).
  for (const auto& s : g.segments) CHECK(s.weight == doctest::Approx(0.0));

  // An open cylinder in two halves: the halves share two separate segments, so the multigraph
  // has two parallel edges between the same pair of regions.
  RepairResult cyl = repair(fixtures::open_cylinder(24, 4));
  std::vector<int> halves(cyl.mesh.n_faces());
  for (auto f : cyl.mesh.faces()) halves[f.idx()] = cyl.mesh.calc_face_centroid(f)[1] < 0.0 ? 0 : 1;
  const CutGraphResult h = compute_cut_graph(cyl.mesh, halves);
  CHECK(h.segments.size() == 2);
  CHECK(h.tree_segments == 1);
  CHECK(h.cut_segments == 1);
  CHECK(h.cut_edges.size() == 4);  // one vertical line of the 4-row cylinder
}
