// Tests of repair(): soup -> manifold triangle mesh, on hand-built soups and the shared meshes.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/repair.hpp"
#include "fixtures.hpp"

namespace {

using diskify::Mesh;
using diskify::RepairResult;
using diskify::Soup;
using diskify::Vec3;

/// Invariants every repair result must satisfy, whatever the input.
void check_invariants(const Soup& soup, RepairResult& r) {
  Mesh& mesh = r.mesh;
  const auto& rep = r.report;
  REQUIRE(r.first_triangle.size() == soup.n_faces());
  REQUIRE(mesh.n_faces() == rep.triangles);
  CHECK(rep.input_vertices == soup.n_vertices());
  CHECK(rep.input_faces == soup.n_faces());

  // Every kept fan triangle (three distinct corners) is present, in order, with face_origin set,
  // in the file's winding or reoriented; the others are counted as dropped.
  auto forigin = diskify::face_origin(mesh);
  auto vorigin = diskify::vertex_origin(mesh);
  std::size_t expected_tris = 0, skipped = 0, dropped = 0, reoriented = 0, small = 0;
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int first = r.first_triangle[f];
    const int* v = soup.face(f);
    const int d = soup.degree(f);
    small += d < 3;
    int kept = 0;
    for (int i = 0; i + 2 < d; ++i) {
      const int want[3] = {v[0], v[i + 1], v[i + 2]};
      if (want[0] == want[1] || want[1] == want[2] || want[2] == want[0]) {
        ++dropped;
        continue;
      }
      REQUIRE(first >= 0);
      CHECK(first + kept == static_cast<int>(expected_tris));
      const auto fh = OpenMesh::FaceHandle(first + kept);
      REQUIRE(fh.idx() < static_cast<int>(mesh.n_faces()));
      CHECK(forigin[fh] == static_cast<int>(f));
      // The face's corners, as input vertices, are (v0, v_{i+1}, v_{i+2}) or, reoriented,
      // (v0, v_{i+2}, v_{i+1}), up to rotation.
      std::vector<int> corners;
      for (auto h : mesh.fh_range(fh)) corners.push_back(vorigin[mesh.from_vertex_handle(h)]);
      REQUIRE(corners.size() == 3);
      bool same = false, reversed = false;
      for (int s = 0; s < 3; ++s) {
        same = same || (corners[0] == want[s] && corners[1] == want[(s + 1) % 3] &&
                        corners[2] == want[(s + 2) % 3]);
        reversed = reversed || (corners[0] == want[s] && corners[1] == want[(s + 2) % 3] &&
                                corners[2] == want[(s + 1) % 3]);
      }
      CHECK((same || reversed));
      reoriented += reversed;
      ++kept;
      ++expected_tris;
    }
    if (d >= 3 && kept == 0) {
      CHECK(first == -1);
      ++skipped;
    }
    if (d < 3) CHECK(first == -1);
  }
  CHECK(mesh.n_faces() == expected_tris);
  CHECK(skipped == rep.skipped_repeated_index_faces);
  CHECK(small == rep.skipped_small_faces);
  CHECK(dropped == rep.dropped_degenerate_fan_triangles);
  CHECK(reoriented == rep.reoriented_faces);
  CHECK(rep.nonorientable_edges <= rep.misoriented_edges);

  // Every vertex is manifold, used, and sits at its origin's position.
  std::set<int> used_inputs;
  bool all_manifold = true, positions = true;
  for (auto vh : mesh.vertices()) {
    all_manifold = all_manifold && mesh.is_manifold(vh) && !mesh.is_isolated(vh);
    const int o = vorigin[vh];
    REQUIRE(o >= 0);
    REQUIRE(o < static_cast<int>(soup.n_vertices()));
    positions = positions && mesh.point(vh) == soup.points[o];
    used_inputs.insert(o);
  }
  CHECK(all_manifold);
  CHECK(positions);
  CHECK(rep.split_vertices == mesh.n_vertices() - used_inputs.size());
  CHECK(rep.isolated_vertices == soup.n_vertices() - used_inputs.size());
  // Mesh vertices come in input-vertex order.
  int last = -1;
  bool ordered = true;
  for (auto vh : mesh.vertices()) {
    ordered = ordered && vorigin[vh] >= last;
    last = vorigin[vh];
  }
  CHECK(ordered);
}

RepairResult repaired(const Soup& soup) {
  RepairResult r = diskify::repair(soup);
  check_invariants(soup, r);
  return r;
}

int euler_characteristic(const Mesh& m) {
  return static_cast<int>(m.n_vertices()) - static_cast<int>(m.n_edges()) +
         static_cast<int>(m.n_faces());
}

std::size_t boundary_edges(const Mesh& m) {
  std::size_t n = 0;
  for (auto e : m.edges()) n += m.is_boundary(e);
  return n;
}

bool no_repairs(const diskify::RepairReport& r) {
  return r.polygons_triangulated == 0 && r.skipped_repeated_index_faces == 0 &&
         r.dropped_degenerate_fan_triangles == 0 && r.reoriented_faces == 0 &&
         r.nonorientable_edges == 0 && r.skipped_small_faces == 0 && r.nonmanifold_edges == 0 &&
         r.misoriented_edges == 0 && r.split_vertices == 0 && r.isolated_vertices == 0 &&
         r.degenerate_faces == 0 && r.isolated_faces == 0;
}

}  // namespace

TEST_CASE("repair: closed manifold meshes pass unchanged") {
  const std::vector<std::pair<std::string, Soup>> cases = {
      {"tetrahedron", fixtures::tetrahedron()},
      {"icosphere", fixtures::icosphere(2)},
      {"torus", fixtures::torus()},
      {"double torus", fixtures::double_torus()}};
  const int expected_chi[] = {2, 2, 0, -2};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CAPTURE(cases[i].first);
    const Soup& soup = cases[i].second;
    RepairResult r = repaired(soup);
    CHECK(no_repairs(r.report));
    CHECK(r.report.components == 1);
    CHECK(r.mesh.n_vertices() == soup.n_vertices());
    CHECK(r.mesh.n_faces() == soup.n_faces());
    CHECK(boundary_edges(r.mesh) == 0);
    CHECK(euler_characteristic(r.mesh) == expected_chi[i]);
    // One class per input vertex: mesh vertex i is input vertex i.
    auto vorigin = diskify::vertex_origin(r.mesh);
    bool identity = true;
    for (auto vh : r.mesh.vertices()) identity = identity && vorigin[vh] == vh.idx();
    CHECK(identity);
  }
}

TEST_CASE("repair: open disk and cylinder keep their boundary") {
  RepairResult d = repaired(fixtures::disk(6));
  CHECK(no_repairs(d.report));
  CHECK(euler_characteristic(d.mesh) == 1);
  CHECK(boundary_edges(d.mesh) == 24);
  RepairResult c = repaired(fixtures::open_cylinder(24, 8));
  CHECK(no_repairs(c.report));
  CHECK(euler_characteristic(c.mesh) == 0);
  CHECK(boundary_edges(c.mesh) == 48);
}

TEST_CASE("repair: bowtie vertex is split") {
  const Soup soup = fixtures::bowtie();
  RepairResult r = repaired(soup);
  CHECK(r.report.split_vertices == 1);
  CHECK(r.mesh.n_vertices() == 6);
  CHECK(r.mesh.n_faces() == 2);
  CHECK(r.report.components == 2);
  CHECK(r.report.nonmanifold_edges == 0);
  CHECK(r.report.misoriented_edges == 0);
  // The two copies of input vertex 0 come first (input-vertex order), smallest corner first.
  auto vorigin = diskify::vertex_origin(r.mesh);
  CHECK(vorigin[OpenMesh::VertexHandle(0)] == 0);
  CHECK(vorigin[OpenMesh::VertexHandle(1)] == 0);
  CHECK(vorigin[OpenMesh::VertexHandle(2)] == 1);
}

TEST_CASE("repair: fin (three faces on one edge)") {
  const Soup soup = fixtures::fin();
  RepairResult r = repaired(soup);
  CHECK(r.report.nonmanifold_edges == 1);
  CHECK(r.mesh.n_faces() == 3);
  CHECK(r.report.isolated_faces == 0);
  // Faces 0 (0->1) and 1 (1->0) are glued, face 2 (also 1->0) is cut off with its own copies of
  // vertices 0 and 1.
  CHECK(r.report.components == 2);
  CHECK(r.report.split_vertices == 2);
  CHECK(r.mesh.n_edges() == 8);
  std::size_t interior = 0;
  for (auto e : r.mesh.edges()) interior += !r.mesh.is_boundary(e);
  CHECK(interior == 1);
}

TEST_CASE("repair: two tetrahedra sharing an edge stay two closed surfaces") {
  // Four triangles on edge {0, 1}: greedy pairing glues each tetrahedron's own pair.
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0.2}, {0.5, 0.3, 1}, {0.5, -1, 0.2}, {0.5, -0.3, -1}};
  const int tets[2][4] = {{0, 1, 2, 3}, {0, 1, 4, 5}};
  for (auto& t : tets) {
    s.add_face({t[0], t[2], t[1]});
    s.add_face({t[0], t[1], t[3]});
    s.add_face({t[0], t[3], t[2]});
    s.add_face({t[1], t[2], t[3]});
  }
  RepairResult r = repaired(s);
  CHECK(r.report.nonmanifold_edges == 1);
  CHECK(r.report.split_vertices == 2);
  CHECK(r.report.components == 2);
  CHECK(boundary_edges(r.mesh) == 0);
  CHECK(euler_characteristic(r.mesh) == 4);
}

TEST_CASE("repair: a two-triangle flap on an edge of a tetrahedron stays one piece") {
  // Four halfedges on edge {0, 1}: the tetrahedron's two and the flap's two. Zipped pairing
  // glues the tetrahedron's pair and the flap's pair (gluing only one pair would split the flap
  // into two loose triangles: 3 components, 4 split vertices).
  Soup s = fixtures::tetrahedron();
  s.points.push_back(Vec3(0.5, -1, 0.3));
  s.points.push_back(Vec3(0.5, -1, -0.3));
  s.add_face({1, 0, 4});
  s.add_face({0, 1, 5});
  RepairResult r = repaired(s);
  CHECK(r.report.nonmanifold_edges == 1);
  CHECK(r.report.components == 2);
  CHECK(r.report.split_vertices == 2);
  CHECK(boundary_edges(r.mesh) == 4);
}

TEST_CASE("repair: moebius band is cut open along its misoriented seam") {
  const Soup soup = fixtures::moebius(40, 4);
  RepairResult r = repaired(soup);
  CHECK(r.report.misoriented_edges == 4);
  // One patch of agreeing windings whose seam contradicts itself: nothing to reorient, and the
  // seam is split as before.
  CHECK(r.report.reoriented_faces == 0);
  CHECK(r.report.nonorientable_edges == 4);
  CHECK(r.report.nonmanifold_edges == 0);
  CHECK(r.report.isolated_faces == 0);
  CHECK(r.mesh.n_faces() == soup.n_faces());
  CHECK(r.report.components == 1);
  // Cut open along the seam: a disk (a strip), so chi = 1; the 5 seam vertices are doubled.
  CHECK(euler_characteristic(r.mesh) == 1);
  CHECK(r.report.split_vertices == 5);
}

TEST_CASE("repair: a flipped face is reoriented, not detached") {
  Soup s = fixtures::tetrahedron();
  s.face_indices[0] = 0;  // face 0 was {0, 2, 1}: flip it to {0, 1, 2}
  s.face_indices[1] = 1;
  s.face_indices[2] = 2;
  RepairResult r = repaired(s);
  CHECK(r.report.misoriented_edges == 3);
  CHECK(r.report.reoriented_faces == 1);
  CHECK(r.report.nonorientable_edges == 0);
  CHECK(r.mesh.n_faces() == 4);
  CHECK(r.report.components == 1);
  CHECK(r.report.split_vertices == 0);
  CHECK(boundary_edges(r.mesh) == 0);
  CHECK(euler_characteristic(r.mesh) == 2);
  // Mesh face 0 runs 0 -> 2 -> 1 again, as the tetrahedron did before the flip.
  auto vorigin = diskify::vertex_origin(r.mesh);
  std::vector<int> cycle;
  for (auto v : r.mesh.fv_range(OpenMesh::FaceHandle(0))) cycle.push_back(vorigin[v]);
  const std::vector<int> a{0, 2, 1}, b{2, 1, 0}, c{1, 0, 2};
  CHECK((cycle == a || cycle == b || cycle == c));
}

TEST_CASE("repair: degenerate soup") {
  const Soup soup = fixtures::degenerate();
  RepairResult r = repaired(soup);
  CHECK(r.report.skipped_repeated_index_faces == 1);
  CHECK(r.report.dropped_degenerate_fan_triangles == 1);
  CHECK(r.report.skipped_small_faces == 0);
  // The collinear triangle and the one with a zero-length edge.
  CHECK(r.report.degenerate_faces == 2);
  CHECK(r.mesh.n_faces() == soup.n_faces() - 1);
  CHECK(r.first_triangle.back() == -1);
}

TEST_CASE("repair: several components") {
  RepairResult r = repaired(fixtures::several_components());
  CHECK(r.report.components == 3);
  CHECK(no_repairs(r.report));
}

TEST_CASE("repair: polygons are fan-triangulated, small faces skipped, isolated vertices counted") {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {2, 0.5, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0.5, 0}, {9, 9, 9}};
  s.add_face({0, 1, 3, 4});  // quad -> 2 triangles
  s.add_face({0, 1});        // too small
  s.add_face({1, 2, 3});     // triangle
  s.add_face({0, 4, 5});     // triangle
  s.add_face({});            // empty
  s.add_face({4, 4, 0, 4});  // no fan triangle of three distinct corners: skipped
  RepairResult r = repaired(s);
  CHECK(r.report.polygons_triangulated == 1);
  CHECK(r.report.skipped_small_faces == 2);
  CHECK(r.report.skipped_repeated_index_faces == 1);
  CHECK(r.report.dropped_degenerate_fan_triangles == 2);
  CHECK(r.report.isolated_vertices == 1);  // vertex 6
  CHECK(r.report.triangles == 4);
  CHECK(r.first_triangle == std::vector<int>{0, -1, 2, 3, -1, -1});
  CHECK(r.report.components == 1);
  CHECK(r.mesh.n_vertices() == 6);
}

namespace {

double mesh_area(const Mesh& m) {
  double a = 0.0;
  for (auto f : m.faces()) {
    auto h = m.halfedge_handle(f);
    const Vec3 p = m.point(m.from_vertex_handle(h)), q = m.point(m.to_vertex_handle(h)),
               r = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    a += 0.5 * ((q - p) % (r - p)).norm();
  }
  return a;
}

}  // namespace

TEST_CASE("repair: polygons that name a vertex twice keep their real triangles") {
  const Soup soup = fixtures::repeated_corner_polygons();
  RepairResult r = repaired(soup);
  const auto& p = r.report;
  CHECK(p.triangles == 24 + 14);
  CHECK(p.dropped_degenerate_fan_triangles == 4 + 2 + 1 + 1);
  CHECK(p.skipped_repeated_index_faces == 2);  // a b a and x y x
  CHECK(p.polygons_triangulated == 3 + 8 + 1 + 1);
  CHECK(p.isolated_vertices == 2);  // x and y
  CHECK(p.nonmanifold_edges == 0);
  CHECK(p.misoriented_edges == 0);
  CHECK(p.split_vertices == 0);
  CHECK(p.degenerate_faces == 0);
  // Nothing of the surface is lost: the 4 x 3 grid and the 16-gon, two disks.
  CHECK(p.components == 2);
  CHECK(euler_characteristic(r.mesh) == 2);
  CHECK(boundary_edges(r.mesh) == 14 + 16);
  CHECK(mesh_area(r.mesh) == doctest::Approx(12.0 + 8.0 * std::sin(3.14159265358979323846 / 8)));
  // Faces 0 (a b b c d) and 4 (a b c), 5 (a c d d): first kept triangles.
  CHECK(r.first_triangle[0] == 0);
  CHECK(r.first_triangle[1] == 2);
  CHECK(r.first_triangle[3] == 6);
  CHECK(r.first_triangle[4] == 7);
  CHECK(r.first_triangle[soup.n_faces() - 2] == -1);
  CHECK(r.first_triangle[soup.n_faces() - 1] == -1);
}

namespace {

/// Per face: its edge-connected component in `mesh` (faces joined through interior edges).
std::vector<int> face_components(const Mesh& mesh) {
  std::vector<int> comp(mesh.n_faces(), -1);
  int n = 0;
  for (auto f0 : mesh.faces()) {
    if (comp[f0.idx()] >= 0) continue;
    std::vector<OpenMesh::FaceHandle> stack{f0};
    comp[f0.idx()] = n;
    while (!stack.empty()) {
      auto f = stack.back();
      stack.pop_back();
      for (auto g : mesh.ff_range(f))
        if (comp[g.idx()] < 0) comp[g.idx()] = n, stack.push_back(g);
    }
    ++n;
  }
  return comp;
}

}  // namespace

TEST_CASE("repair: a triangle soup with mixed winding is reoriented, not split") {
  // Orientable surfaces, closed and open, one and several components: with any share of faces
  // reversed, repair rebuilds the same mesh as for the original, and reorients exactly the
  // minority of each component (ties: the side of the component's lowest face keeps).
  const std::vector<std::pair<std::string, Soup>> cases = {
      {"icosphere", fixtures::icosphere(2)},
      {"double torus", fixtures::double_torus()},
      {"open cylinder", fixtures::open_cylinder(24, 8)},
      {"several components", fixtures::several_components()}};
  for (const auto& [name, original] : cases)
    for (double fraction : {0.3, 0.5, 0.8}) {
      CAPTURE(name);
      CAPTURE(fraction);
      std::vector<char> reversed;
      const Soup soup = fixtures::misoriented(original, fraction, 7, &reversed);
      RepairResult a = repaired(original), b = repaired(soup);
      CHECK(b.report.misoriented_edges > 0);
      CHECK(b.report.nonorientable_edges == 0);
      CHECK(b.report.split_vertices == 0);
      CHECK(b.report.components == a.report.components);
      CHECK(b.mesh.n_vertices() == a.mesh.n_vertices());
      CHECK(b.mesh.n_edges() == a.mesh.n_edges());
      CHECK(boundary_edges(b.mesh) == boundary_edges(a.mesh));
      // Per component, the reoriented faces are the reversed ones or all the others, whichever
      // are fewer.
      const std::vector<int> comp = face_components(a.mesh);
      const int n_comp = *std::max_element(comp.begin(), comp.end()) + 1;
      std::vector<std::size_t> size(n_comp, 0), rev(n_comp, 0);
      std::vector<int> lowest(n_comp, -1);
      for (std::size_t f = 0; f < comp.size(); ++f) {
        ++size[comp[f]];
        rev[comp[f]] += reversed[f];
        if (lowest[comp[f]] < 0) lowest[comp[f]] = static_cast<int>(f);
      }
      std::size_t expected = 0;
      auto vorigin = diskify::vertex_origin(b.mesh);
      for (int c = 0; c < n_comp; ++c) {
        const std::size_t kept = size[c] - rev[c];
        // The reversed faces are reoriented iff they are fewer, or as many and the lowest face
        // is not one of them.
        const bool fix_reversed =
            rev[c] < kept || (rev[c] == kept && !reversed[std::size_t(lowest[c])]);
        expected += fix_reversed ? rev[c] : kept;
        for (std::size_t f = 0; f < comp.size(); ++f) {
          if (comp[f] != c) continue;
          // Mesh face f runs as original face f iff it ends up with the original winding.
          const int* o = original.face(f);
          std::vector<int> cycle;
          for (auto v : b.mesh.fv_range(OpenMesh::FaceHandle(int(f)))) cycle.push_back(vorigin[v]);
          bool as_original = false;
          for (int s = 0; s < 3; ++s)
            as_original = as_original || (cycle[0] == o[s] && cycle[1] == o[(s + 1) % 3] &&
                                          cycle[2] == o[(s + 2) % 3]);
          CHECK(as_original == fix_reversed);
        }
      }
      CHECK(b.report.reoriented_faces == expected);
    }
}

TEST_CASE("repair: orientation ties keep the lowest face's winding") {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  s.add_face({0, 1, 2});
  s.add_face({0, 3, 2});  // disagrees with face 0 across edge 0-2
  RepairResult r = repaired(s);
  CHECK(r.report.misoriented_edges == 1);
  CHECK(r.report.reoriented_faces == 1);
  CHECK(r.report.components == 1);
  CHECK(euler_characteristic(r.mesh) == 1);
  auto vorigin = diskify::vertex_origin(r.mesh);
  std::vector<int> cycle;
  for (auto v : r.mesh.fv_range(OpenMesh::FaceHandle(1))) cycle.push_back(vorigin[v]);
  const std::vector<int> a{0, 2, 3}, b{2, 3, 0}, c{3, 0, 2};
  CHECK((cycle == a || cycle == b || cycle == c));
}

TEST_CASE("repair: a Moebius band with mixed winding is cut open only where it must be") {
  for (unsigned seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    const Soup soup = fixtures::misoriented(fixtures::moebius(40, 4), 0.5, seed);
    RepairResult r = repaired(soup);
    CHECK(r.report.misoriented_edges > 40);
    CHECK(r.report.nonorientable_edges >= 1);  // non-orientable: some edge must stay split
    CHECK(r.report.nonorientable_edges < r.report.misoriented_edges / 4);
    CHECK(r.report.components == 1);
    // Orientable now (OpenMesh holds it), connected, with a boundary: a disk or an annulus.
    CHECK(euler_characteristic(r.mesh) <= 1);
    CHECK(euler_characteristic(r.mesh) >= 0);
  }
}

TEST_CASE("repair: a triangle OpenMesh refuses is detached, never dropped") {
  // Edge {0,1} carries t0 (0->1), t1 (1->0) and t2 (0->1). t0 and t1 are glued; t2 is not, but
  // t2 is glued to t3 around vertex 0 and to t4 around vertex 1, so its corners fall into the
  // same fans as t0's: both would use the same halfedge 0->1, which OpenMesh refuses.
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};  // 0 1 w z x
  const int w = 2, z = 3, x = 4;
  s.add_face({0, 1, w});
  s.add_face({1, 0, z});
  s.add_face({0, 1, x});
  s.add_face({0, x, z});
  s.add_face({1, z, x});
  RepairResult r = repaired(s);
  CHECK(r.report.nonmanifold_edges == 1);
  CHECK(r.report.isolated_faces == 1);
  CHECK(r.mesh.n_faces() == 5);
  // Triangle 2 has three vertices used by no other face.
  for (auto vh : r.mesh.fv_range(OpenMesh::FaceHandle(2))) CHECK(r.mesh.valence(vh) == 2);
}

TEST_CASE("repair: unusable input throws") {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}};
  s.add_face({0, 1});
  s.add_face({0, 0, 1});
  try {
    diskify::repair(s);
    FAIL("no exception");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == diskify::ErrorCode::invalid_input);
    CHECK(std::string(e.what()).find("no usable faces") != std::string::npos);
  }
  Soup bad = fixtures::tetrahedron();
  bad.face_indices[4] = 17;
  try {
    diskify::repair(bad);
    FAIL("no exception");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == diskify::ErrorCode::invalid_input);
  }
  CHECK_THROWS_AS(diskify::repair(Soup{}), diskify::Error);
}

TEST_CASE("repair: deterministic") {
  const Soup soup = fixtures::several_components();
  RepairResult a = diskify::repair(soup), b = diskify::repair(soup);
  auto oa = diskify::vertex_origin(a.mesh), ob = diskify::vertex_origin(b.mesh);
  REQUIRE(a.mesh.n_vertices() == b.mesh.n_vertices());
  bool same = true;
  for (auto vh : a.mesh.vertices()) same = same && oa[vh] == ob[vh];
  for (auto fh : a.mesh.faces()) {
    auto ha = a.mesh.halfedge_handle(fh), hb = b.mesh.halfedge_handle(fh);
    same = same && a.mesh.to_vertex_handle(ha) == b.mesh.to_vertex_handle(hb);
  }
  CHECK(same);
}

// ------------------------------------------------------------------------------------------
// Shared meshes (DISKIFY_SHARED_MESHES=/work/shared/meshes)
// ------------------------------------------------------------------------------------------

TEST_CASE("repair: every shared mesh reads and repairs into a manifold mesh") {
  const char* dir = std::getenv("DISKIFY_SHARED_MESHES");
  if (!dir || !*dir) {
    MESSAGE("DISKIFY_SHARED_MESHES is not set: skipping the shared-mesh test");
    return;
  }
  std::ifstream manifest(std::string(dir) + "/MANIFEST.tsv");
  REQUIRE_MESSAGE(manifest.good(), "cannot open " << dir << "/MANIFEST.tsv");
  std::string line;
  std::getline(manifest, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> cols;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, '\t')) cols.push_back(c);
    return cols;
  };
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  REQUIRE(col.count("filename"));
  REQUIRE(col.count("n_vertices"));
  REQUIRE(col.count("n_faces"));

  std::ostringstream table;
  table << "\nfile                     V       F   tri  poly rep drop small nmE misE reor nonor "
           "split "
           "isoV degen isoF comp   ms";
  int files = 0;
  while (std::getline(manifest, line)) {
    if (line.empty()) continue;
    const auto cols = split(line);
    const std::string name = cols.at(col["filename"]);
    CAPTURE(name);
    const std::size_t nv = std::stoul(cols.at(col["n_vertices"]));
    const std::size_t nf = std::stoul(cols.at(col["n_faces"]));
    const auto t0 = std::chrono::steady_clock::now();
    Soup soup;
    RepairResult r;
    try {
      soup = diskify::read_soup(std::string(dir) + "/" + name);
      r = diskify::repair(soup);
    } catch (const diskify::Error& e) {
      FAIL_CHECK("read/repair threw: " << e.what());
      continue;
    }
    const auto ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0);
    // For STL the manifest counts vertices after exact-coordinate welding, as our reader welds.
    CHECK(soup.n_vertices() == nv);
    CHECK(soup.n_faces() == nf);
    check_invariants(soup, r);
    ++files;
    const auto& p = r.report;
    char row[320];
    std::snprintf(row, sizeof row,
                  "\n%-22s %6zu %7zu %6zu %5zu %3zu %4zu %5zu %3zu %4zu %4zu %5zu %5zu %4zu %5zu "
                  "%4zu %4zu %5.0f",
                  name.c_str(), soup.n_vertices(), soup.n_faces(), p.triangles,
                  p.polygons_triangulated, p.skipped_repeated_index_faces,
                  p.dropped_degenerate_fan_triangles, p.skipped_small_faces, p.nonmanifold_edges,
                  p.misoriented_edges, p.reoriented_faces, p.nonorientable_edges, p.split_vertices,
                  p.isolated_vertices, p.degenerate_faces, p.isolated_faces, p.components,
                  ms.count());
    table << row;
  }
  CHECK(files > 0);
  MESSAGE(table.str());
}
