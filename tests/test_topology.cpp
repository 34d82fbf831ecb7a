#include <doctest/doctest.h>

#include <boost/range/iterator_range.hpp>
#include <cmath>
#include <numeric>

#include "checks.hpp"
#include "diskify/dual_graph.hpp"
#include "diskify/repair.hpp"
#include "diskify/topology.hpp"
#include "diskify/voronoi.hpp"
#include "fixtures.hpp"

using namespace diskify;

namespace {
std::vector<int> all_faces(const Mesh& m) {
  std::vector<int> f(m.n_faces());
  std::iota(f.begin(), f.end(), 0);
  return f;
}
}  // namespace

TEST_CASE("topology: closed, open and several components") {
  struct Case {
    const char* name;
    Soup soup;
    long chi;
    std::size_t loops, components;
    int genus;
  } cases[] = {
      {"tetrahedron", fixtures::tetrahedron(), 2, 0, 1, 0},
      {"icosphere", fixtures::icosphere(2), 2, 0, 1, 0},
      {"torus", fixtures::torus(), 0, 0, 1, 1},
      {"voxel torus", fixtures::voxel_torus(), 0, 0, 1, 1},
      {"double torus", fixtures::double_torus(), -2, 0, 1, 2},
      {"triple torus", fixtures::triple_torus(), -4, 0, 1, 3},
      {"open cylinder", fixtures::open_cylinder(), 0, 2, 1, 0},
      {"disk", fixtures::disk(), 1, 1, 1, 0},
      {"pair of pants", fixtures::pair_of_pants(), -1, 3, 1, 0},
  };
  for (auto& c : cases) {
    CAPTURE(std::string(c.name));
    RepairResult r = repair(c.soup);
    const Topology t = topology(r.mesh);
    CHECK(t.euler() == c.chi);
    CHECK(t.boundary_loops == c.loops);
    CHECK(t.components == c.components);
    CHECK(t.is_disk() == (std::string(c.name) == "disk"));
    const ComponentTopology ct = component_topology(r.mesh);
    REQUIRE(ct.components.size() == 1);
    CHECK(ct.genus(0) == c.genus);
  }
  RepairResult several = repair(fixtures::several_components());
  const ComponentTopology ct = component_topology(several.mesh);
  REQUIRE(ct.components.size() == 3);
  CHECK(ct.genus(0) == 0);  // tetrahedron
  CHECK(ct.genus(1) == 1);  // torus
  CHECK(ct.components[2].is_disk());
}

TEST_CASE("topology: chi = 1 alone is not a disk (annulus plus disk)") {
  Soup s = fixtures::open_cylinder(12, 2);
  const int base = int(s.points.size());
  s.points.push_back(Vec3(10, 0, 0));
  s.points.push_back(Vec3(11, 0, 0));
  s.points.push_back(Vec3(10, 1, 0));
  s.add_face({base, base + 1, base + 2});
  RepairResult r = repair(s);
  const Topology t = topology(r.mesh);
  CHECK(t.euler() == 1);
  CHECK(t.components == 2);
  CHECK_FALSE(t.is_disk());
}

TEST_CASE("topology: a face set touching itself at a vertex is not a disk") {
  RepairResult r = repair(fixtures::disk(6));
  // Remove two opposite triangles of the fan around the interior vertex (3, 3).
  const auto v = OpenMesh::VertexHandle(3 * 7 + 3);
  std::vector<int> fan;
  for (auto f : r.mesh.vf_range(v)) fan.push_back(f.idx());
  REQUIRE(fan.size() == 6);
  std::vector<int> set;
  for (int f : all_faces(r.mesh))
    if (f != fan[0] && f != fan[3]) set.push_back(f);
  FaceSetTopology measure(r.mesh);
  const Topology t = measure.measure(set);
  CHECK(t.components == 1);
  CHECK(t.euler() == -1);
  // The two holes touch at the vertex, and the boundary walk stays in one wedge there, so their
  // boundaries form one loop (as in the set with the vertex split per wedge, an annulus).
  CHECK(t.boundary_loops == 2);
  CHECK_FALSE(t.is_disk());
  CHECK_FALSE(checks::is_disk(r.mesh, set));
  // One triangle is a disk; so is one fan.
  CHECK(measure.measure(std::vector<int>{fan[0]}).is_disk());
  CHECK(measure.measure(fan).euler() == 1);
}

TEST_CASE("topology: is_disk and components agree with measure and the independent check") {
  // Face sets grown from one or two seeds over a torus and a sphere: disks, annuli, sets that
  // touch themselves at a vertex, closed surfaces and two components, interleaved so that the
  // epochs of one set's marks never leak into the next.
  for (const Soup& soup : {fixtures::torus(), fixtures::icosphere(2)}) {
    RepairResult r = repair(soup);
    const Mesh& mesh = r.mesh;
    const int nf = int(mesh.n_faces());
    FaceSetTopology measure(mesh);
    std::uint64_t state = 12345;
    auto next = [&]() {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return int((state >> 33) % std::uint64_t(nf));
    };
    int disks = 0, others = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<char> in(std::size_t(nf), 0);
      std::vector<int> set;
      const int seeds = 1 + trial % 2, size = 1 + next() % nf;
      for (int k = 0; k < seeds; ++k) {
        const int s0 = next();
        if (!in[s0]) set.push_back(s0), in[s0] = 1;
      }
      // Grow by random neighbours of random members.
      for (int step = 0; int(set.size()) < size && step < 40 * nf; ++step) {
        const int f = set[std::size_t(next()) % set.size()];
        for (auto g : mesh.ff_range(OpenMesh::FaceHandle(f)))
          if (!in[g.idx()] && next() % 3 == 0) {
            in[g.idx()] = 1;
            set.push_back(g.idx());
          }
      }
      CAPTURE(trial);
      const bool disk = measure.is_disk(set);
      CHECK(disk == measure.measure(set).is_disk());
      CHECK(disk == checks::is_disk(mesh, set));
      (disk ? disks : others)++;
      // Per component: the same counts as measuring each component alone.
      std::vector<int> component(std::size_t(nf), -1);
      const std::vector<Topology> parts =
          measure.components(set.data(), set.size(), component.data());
      CHECK(parts.size() == measure.measure(set).components);
      std::vector<std::vector<int>> members(parts.size());
      for (int f : set) members[std::size_t(component[f])].push_back(f);
      for (std::size_t c = 0; c < parts.size(); ++c) {
        const Topology alone = measure.measure(members[c]);
        CHECK(alone.components == 1);
        CHECK(parts[c].faces == alone.faces);
        CHECK(parts[c].vertices == alone.vertices);
        CHECK(parts[c].edges == alone.edges);
        CHECK(parts[c].boundary_edges == alone.boundary_edges);
        CHECK(parts[c].boundary_loops == alone.boundary_loops);
      }
    }
    CHECK(disks > 20);
    CHECK(others > 20);
  }
}

TEST_CASE("dual graph: eq. (5) unfolds the triangle pair") {
  Soup s;
  const double c = std::sqrt(0.5);
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.5, c}};  // second apex folded up 90 deg
  s.add_face({0, 1, 2});
  s.add_face({1, 3, 2});
  RepairResult r = repair(s);
  DualGraph geo = build_dual_graph(r.mesh, Metric::geodesic);
  REQUIRE(boost::num_edges(geo.graph) == 2);
  // Unfolded: both apexes at distance sqrt(1/2) from the shared edge's midpoint, on opposite
  // sides, so |v_k - v_l| = sqrt(2); the 3D distance would be 1.
  CHECK(geo.weight[0] == doctest::Approx(std::sqrt(2.0) / 3.0).epsilon(1e-12));
  CHECK(geo.weight[1] == doctest::Approx(std::sqrt(2.0) / 3.0).epsilon(1e-12));
  DualGraph iso = build_dual_graph(r.mesh, Metric::isophotic);
  // eq. (6): the normals are perpendicular, 1 - n.n = 1, plus the 1e-6 tie-breaker.
  CHECK(iso.weight[0] == doctest::Approx(1.0 + 1e-6).epsilon(1e-12));
}

TEST_CASE("dual graph: one edge per direction of every interior edge") {
  RepairResult r = repair(fixtures::open_cylinder(10, 3));
  DualGraph d = build_dual_graph(r.mesh, Metric::geodesic);
  std::size_t interior = 0;
  for (auto e : r.mesh.edges()) interior += r.mesh.is_boundary(e) ? 0 : 1;
  CHECK(boost::num_edges(d.graph) == 2 * interior);
  CHECK(d.weight.size() == 2 * interior);
  for (auto e : boost::make_iterator_range(boost::edges(d.graph))) {
    const auto h = OpenMesh::HalfedgeHandle(d.halfedge[e.idx]);
    CHECK(int(boost::source(e, d.graph)) == r.mesh.face_handle(h).idx());
    CHECK(int(boost::target(e, d.graph)) == r.mesh.opposite_face_handle(h).idx());
  }
  // Flat isophotic weights are tiny but positive, and ordered like the geodesic ones.
  RepairResult flat = repair(fixtures::disk(5));
  DualGraph fi = build_dual_graph(flat.mesh, Metric::isophotic);
  for (double w : fi.weight) {
    CHECK(w > 0.0);
    CHECK(w < 1e-5);
  }
}

TEST_CASE("voronoi: farthest-point cells") {
  RepairResult r = repair(fixtures::icosphere(3));
  DualGraph d = build_dual_graph(r.mesh, Metric::geodesic);
  FpsVoronoi fps(d);
  std::vector<int> cells, cells2;
  const auto faces = all_faces(r.mesh);
  VoronoiResult v = fps.partition(faces, 10, 7, cells);
  CHECK(v.cells == 10);
  std::vector<int> size(10, 0);
  for (int c : cells) ++size[c];
  for (int c = 0; c < 10; ++c) {
    CHECK(size[c] > 0);
    CHECK(cells[v.samples[c]] == c);  // each sample lies in its own cell
  }
  // Cells are edge-connected.
  FaceSetTopology measure(r.mesh);
  for (int c = 0; c < 10; ++c) {
    std::vector<int> members;
    for (int f : faces)
      if (cells[f] == c) members.push_back(f);
    CHECK(measure.measure(members).components == 1);
  }
  // Deterministic for a seed; reproducible after other calls.
  fps.partition(faces, 3, 1, cells2);
  fps.partition(faces, 10, 7, cells2);
  CHECK(cells == cells2);
  // Samples are spread: on a sphere with 10 FPS samples no cell holds a third of the faces.
  for (int c = 0; c < 10; ++c) CHECK(size[c] < int(faces.size()) / 3);
}

TEST_CASE("voronoi: components, tiny sets and zero weights") {
  RepairResult r = repair(fixtures::several_components());
  DualGraph d = build_dual_graph(r.mesh, Metric::geodesic);
  FpsVoronoi fps(d);
  std::vector<int> cells;
  const auto faces = all_faces(r.mesh);
  // One sample requested, three components: every component still gets a cell.
  VoronoiResult v = fps.partition(faces, 1, 0, cells);
  CHECK(v.cells == 3);
  // A set no larger than k: every face its own cell.
  std::vector<int> few = {0, 1, 2};
  v = fps.partition(few, 5, 0, cells);
  CHECK(v.cells == 3);
  CHECK(cells == std::vector<int>{cells[0], cells[1], cells[2]});
  CHECK(cells[0] != cells[1]);
  CHECK(cells[1] != cells[2]);
  // Flat voxel torus with the isophotic metric: most weights are ~0, samples still spread.
  RepairResult vox = repair(fixtures::voxel_torus());
  DualGraph di = build_dual_graph(vox.mesh, Metric::isophotic);
  FpsVoronoi fi(di);
  v = fi.partition(all_faces(vox.mesh), 8, 3, cells);
  CHECK(v.cells == 8);
  std::vector<int> size(8, 0);
  for (int c : cells) ++size[c];
  for (int c = 0; c < 8; ++c) CHECK(size[c] > 0);
}

TEST_CASE("splitmix64: fixed output") {
  SplitMix64 rng(0);
  // Reference values of splitmix64 with state 0 (as published with the algorithm).
  CHECK(rng.next() == 0xE220A8397B1DCDAFull);
  CHECK(rng.next() == 0x6E789E6AA1B965F4ull);
  SplitMix64 a(5), b(5);
  for (int i = 0; i < 100; ++i) CHECK(a.below(7) == b.below(7));
}
