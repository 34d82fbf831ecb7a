// Seam straightening (smooth_seams): exact results on hand-built grids, the invariants on every
// shared mesh, and the option switch of segment().
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "checks.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/merge.hpp"
#include "diskify/refine.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "diskify/smooth_seams.hpp"
#include "fixtures.hpp"

using namespace diskify;

namespace {

/// Flat n x n grid of unit squares in the xy-plane (each split along its (i,j)-(i+1,j+1)
/// diagonal), face i = soup face i.
Mesh flat_grid(int n) {
  return checks::build_mesh(
      fixtures::grid(n, n, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }));
}

/// rule(column, row) of the unit square each face lies in.
std::vector<int> grid_labels(const Mesh& mesh, const std::function<int(int, int)>& rule) {
  std::vector<int> labels(mesh.n_faces());
  for (auto f : mesh.faces()) {
    const Vec3 c = checks::centroid(mesh, f);
    labels[std::size_t(f.idx())] = rule(int(std::floor(c[0])), int(std::floor(c[1])));
  }
  return labels;
}

using checks::boundary_length;

/// What straightening must keep: the regions around every vertex that is a junction (three or
/// more regions) or lies on the mesh boundary, the label of every face with a mesh-boundary edge,
/// and, per pair of adjacent regions, the number of connected pieces of their shared boundary.
struct Contacts {
  std::map<int, std::set<int>> vertex_regions;
  std::map<int, int> boundary_faces;
  std::map<std::pair<int, int>, int> pieces;
  bool operator==(const Contacts& o) const {
    return vertex_regions == o.vertex_regions && boundary_faces == o.boundary_faces &&
           pieces == o.pieces;
  }
};

Contacts contacts(const Mesh& mesh, const std::vector<int>& labels) {
  Contacts c;
  for (auto v : mesh.vertices()) {
    std::set<int> regions;
    for (auto f : mesh.vf_range(v)) regions.insert(labels[std::size_t(f.idx())]);
    if (regions.size() >= 3 || (mesh.is_boundary(v) && !regions.empty()))
      c.vertex_regions[v.idx()] = regions;
  }
  for (auto f : mesh.faces())
    for (auto h : mesh.fh_range(f))
      if (mesh.is_boundary(mesh.opposite_halfedge_handle(h)))
        c.boundary_faces[f.idx()] = labels[std::size_t(f.idx())];
  // Pieces of each shared boundary: union-find over the vertices of its edges.
  std::map<std::pair<int, int>, std::map<int, int>> parent;
  std::function<int(std::map<int, int>&, int)> find = [&](std::map<int, int>& p, int x) {
    auto it = p.find(x);
    if (it == p.end()) return p[x] = x;
    return it->second == x ? x : it->second = find(p, it->second);
  };
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    auto h = mesh.halfedge_handle(e, 0);
    const int a = labels[std::size_t(mesh.face_handle(h).idx())];
    const int b = labels[std::size_t(mesh.opposite_face_handle(h).idx())];
    if (a == b) continue;
    auto& p = parent[std::minmax(a, b)];
    const int x = find(p, mesh.from_vertex_handle(h).idx());
    const int y = find(p, mesh.to_vertex_handle(h).idx());
    p[x] = y;
  }
  for (auto& [pair, p] : parent) {
    int roots = 0;
    for (auto& [x, unused] : p) roots += find(p, x) == x ? 1 : 0;
    c.pieces[pair] = roots;
  }
  return c;
}

}  // namespace

TEST_CASE("smooth_seams: a staircase between two regions of a flat grid becomes straight") {
  const Mesh mesh = flat_grid(8);
  // Region 0 is x < 4, plus column 4 in rows 1, 3 and 5: the boundary from (4,0) to (4,8)
  // steps out to x = 5 and back three times: 8 vertical + 6 horizontal unit edges.
  std::vector<int> labels = grid_labels(
      mesh, [](int i, int j) { return i < 4 || (i == 4 && (j == 1 || j == 3 || j == 5)) ? 0 : 1; });
  REQUIRE(checks::check_disk_partition(mesh, labels) == 2);
  CHECK(boundary_length(mesh, labels) == doctest::Approx(14.0));
  const SmoothSeamsResult r = smooth_seams(mesh, labels);
  CHECK(r.segments == 1);
  CHECK(r.loops == 0);
  CHECK(r.straightened == 1);
  CHECK(r.replacements == 1);
  CHECK(r.faces_moved == 6);
  CHECK_FALSE(r.reverted);
  CHECK(r.length_before == doctest::Approx(14.0));
  CHECK(r.length_after == doctest::Approx(8.0));
  // The unique shortest path is the vertical line x = 4.
  CHECK(labels == grid_labels(mesh, [](int i, int) { return i < 4 ? 0 : 1; }));
  CHECK(boundary_length(mesh, labels) == doctest::Approx(8.0));
  // A straight seam stays: a second call changes nothing.
  const std::vector<int> once = labels;
  const SmoothSeamsResult again = smooth_seams(mesh, labels);
  CHECK(again.replacements == 0);
  CHECK(again.length_after == doctest::Approx(8.0));
  CHECK(labels == once);
  // The strip moved is 3 squares per side; a bound of 0.1 x 1 x 14 = 1.4 refuses it.
  std::vector<int> staircase = grid_labels(
      mesh, [](int i, int j) { return i < 4 || (i == 4 && (j == 1 || j == 3 || j == 5)) ? 0 : 1; });
  const std::vector<int> input = staircase;
  SmoothSeamsOptions narrow;
  narrow.max_strip_width = 0.1;
  const SmoothSeamsResult refused = smooth_seams(mesh, staircase, narrow);
  CHECK(refused.rejected == 1);
  CHECK(refused.replacements == 0);
  CHECK(refused.length_after == doctest::Approx(14.0));
  CHECK(staircase == input);
}

TEST_CASE("smooth_seams: a junction of three regions stays where it is") {
  const Mesh mesh = flat_grid(8);
  // Region 2 is the top two rows; regions 0 and 1 share a staircase below it, from (4,0) on the
  // mesh boundary to the junction (4,6): 6 vertical + 4 horizontal edges.
  auto staircase = [](int i, int j) {
    if (j >= 6) return 2;
    return i < 4 || (i == 4 && (j == 1 || j == 3)) ? 0 : 1;
  };
  std::vector<int> labels = grid_labels(mesh, staircase);
  REQUIRE(checks::check_disk_partition(mesh, labels) == 3);
  const Contacts before = contacts(mesh, labels);
  const SmoothSeamsResult r = smooth_seams(mesh, labels);
  CHECK(r.segments == 3);
  CHECK(r.straightened == 1);
  CHECK(r.faces_moved == 4);
  CHECK(r.length_before == doctest::Approx(8.0 + 10.0));
  CHECK(r.length_after == doctest::Approx(8.0 + 6.0));
  CHECK(labels == grid_labels(mesh, [](int i, int j) { return j >= 6 ? 2 : i < 4 ? 0 : 1; }));
  CHECK(contacts(mesh, labels) == before);
}

TEST_CASE("smooth_seams: a third region cuts a staircase in two; each part straightens alone") {
  const Mesh mesh = flat_grid(8);
  // As the staircase above, but region 3 holds column 4 of row 3: the 0-1 boundary now runs
  // from (4,0) to the junction (4,3) (5 edges, straight: 3) and from (4,4) to (4,6) (straight).
  // The 1-3 boundary (4,3)-(5,3)-(5,4)-(4,4) (3 edges) takes the diagonal (4,3)-(5,4) instead
  // (1 + sqrt 2): region 3 keeps its upper-left triangle, and still touches 0 and 1.
  auto rule = [](int i, int j) {
    if (j >= 6) return 2;
    if (i == 4 && j == 3) return 3;
    return i < 4 || (i == 4 && (j == 1 || j == 3)) ? 0 : 1;
  };
  std::vector<int> labels = grid_labels(mesh, rule);
  REQUIRE(checks::check_disk_partition(mesh, labels) == 4);
  const Contacts before = contacts(mesh, labels);
  const SmoothSeamsResult r = smooth_seams(mesh, labels);
  CHECK_FALSE(r.reverted);
  CHECK(r.straightened == 2);
  CHECK(r.faces_moved == 3);
  // 0-1: 5 + 2, 0-3: 1, 1-3: 3, 0-2 and 1-2: 4 each; after: 0-1: 3 + 2, 1-3: 1 + sqrt 2.
  CHECK(r.length_before == doctest::Approx(19.0));
  CHECK(r.length_after == doctest::Approx(15.0 + std::sqrt(2.0)));
  std::vector<int> expected = grid_labels(mesh, [](int i, int j) {
    return j >= 6 ? 2 : i < 4 ? 0 : 1;
  });
  for (auto f : mesh.faces()) {
    const Vec3 c = checks::centroid(mesh, f);
    if (c[0] > 4.0 && c[0] < 5.0 && c[1] > 3.0 && c[1] < 4.0 && c[1] - 3.0 > c[0] - 4.0)
      expected[std::size_t(f.idx())] = 3;
  }
  CHECK(labels == expected);
  CHECK(contacts(mesh, labels) == before);
}

TEST_CASE("smooth_seams: only the segments between two listed regions are tried") {
  const Mesh mesh = flat_grid(8);
  // The junction case above: the 0-1 staircase straightens when 0 and 1 are both listed, and
  // nothing moves when one of them is not (the other segments are already straight).
  auto staircase = [](int i, int j) {
    if (j >= 6) return 2;
    return i < 4 || (i == 4 && (j == 1 || j == 3)) ? 0 : 1;
  };
  const std::vector<int> input = grid_labels(mesh, staircase);
  std::vector<int> labels = input;
  const std::vector<int> zero_two{0, 2}, one_zero{1, 0};
  const SmoothSeamsResult none = smooth_seams(mesh, labels, {}, &zero_two);
  CHECK(none.segments == 1);  // the 0-2 segment alone
  CHECK(none.replacements == 0);
  CHECK(labels == input);
  const SmoothSeamsResult listed = smooth_seams(mesh, labels, {}, &one_zero);
  CHECK(listed.segments == 1);
  CHECK(listed.straightened == 1);
  CHECK(labels == grid_labels(mesh, [](int i, int j) { return j >= 6 ? 2 : i < 4 ? 0 : 1; }));
}

TEST_CASE("smooth_seams: a corridor straightens along the old path instead of cutting across") {
  const Mesh mesh = flat_grid(8);
  // Region 0 is x < 2 plus the square [2, 6] x [2, 6]: the seam from (2,0) to (2,8) runs round
  // the square (16 edges). Unbounded, the straight line x = 2 replaces it (16 squares move, within
  // the strip bound of 2 x 1 x 16). Within one edge ring of the old path, the line's inner
  // vertices (2,4) and (2,5)... are out of reach: the new path keeps to the square's sides and
  // only cuts corners with diagonals.
  auto bulge = [](int i, int j) { return i < 2 || (i < 6 && j >= 2 && j < 6) ? 0 : 1; };
  std::vector<int> labels = grid_labels(mesh, bulge);
  REQUIRE(checks::check_disk_partition(mesh, labels) == 2);
  const SmoothSeamsResult across = smooth_seams(mesh, labels);
  CHECK(across.length_before == doctest::Approx(16.0));
  CHECK(across.length_after == doctest::Approx(8.0));
  CHECK(labels == grid_labels(mesh, [](int i, int) { return i < 2 ? 0 : 1; }));

  const std::vector<int> input = grid_labels(mesh, bulge);
  labels = input;
  SmoothSeamsOptions near;
  near.corridor = 1;
  const SmoothSeamsResult along = smooth_seams(mesh, labels, near);
  CHECK(along.straightened == 1);
  CHECK(along.length_after < 16.0 - 1e-9);
  CHECK(along.length_after > 8.0 + 1.0);
  CHECK(checks::check_disk_partition(mesh, labels) == 2);
  // Every vertex of the new seam is on the old seam or next to one of its vertices.
  auto seam_vertices = [&](const std::vector<int>& l) {
    std::set<int> out;
    for (auto e : mesh.edges()) {
      if (mesh.is_boundary(e)) continue;
      auto h = mesh.halfedge_handle(e, 0);
      if (l[std::size_t(mesh.face_handle(h).idx())] ==
          l[std::size_t(mesh.opposite_face_handle(h).idx())])
        continue;
      out.insert(mesh.from_vertex_handle(h).idx());
      out.insert(mesh.to_vertex_handle(h).idx());
    }
    return out;
  };
  const std::set<int> old_seam = seam_vertices(input);
  for (int v : seam_vertices(labels)) {
    CAPTURE(v);
    bool near_old = old_seam.count(v) > 0;
    for (auto y : mesh.vv_range(OpenMesh::VertexHandle(v))) near_old |= old_seam.count(y.idx()) > 0;
    CHECK(near_old);
  }
  SmoothSeamsOptions bad;
  bad.corridor = -1;
  CHECK_THROWS_AS(smooth_seams(mesh, labels, bad), Error);
}

TEST_CASE("smooth_seams: a closed seam without a junction is left alone") {
  // The surface of an 8 x 1 x 1 bar of unit cubes; region 0 is x < 4 plus the top square of
  // x in [4, 5]: the seam around the bar has no junction. Shortening a closed seam would shrink
  // one region towards a sliver, so it stays as it is.
  const Mesh mesh = checks::build_mesh(fixtures::voxels({"########"}));
  std::vector<int> labels(mesh.n_faces());
  for (auto f : mesh.faces()) {
    const Vec3 c = checks::centroid(mesh, f);
    labels[std::size_t(f.idx())] = c[0] < 4.0 || (c[2] > 0.99 && c[0] < 5.0) ? 0 : 1;
  }
  REQUIRE(checks::check_disk_partition(mesh, labels) == 2);
  const std::vector<int> input = labels;
  const SmoothSeamsResult r = smooth_seams(mesh, labels);
  CHECK(r.segments == 0);
  CHECK(r.loops == 1);
  CHECK(r.replacements == 0);
  CHECK(r.length_before == doctest::Approx(6.0));
  CHECK(r.length_after == doctest::Approx(6.0));
  CHECK(labels == input);
}

TEST_CASE("smooth_seams: bad options are rejected") {
  const Mesh mesh = flat_grid(2);
  std::vector<int> labels(mesh.n_faces(), 0);
  SmoothSeamsOptions o;
  o.max_passes = 0;
  CHECK_THROWS_AS(smooth_seams(mesh, labels, o), Error);
  o.max_passes = 1;
  o.min_gain = 1.0;
  CHECK_THROWS_AS(smooth_seams(mesh, labels, o), Error);
  o.min_gain = 0.0;
  o.max_strip_width = -1.0;
  CHECK_THROWS_AS(smooth_seams(mesh, labels, o), Error);
  o.max_strip_width = 2.0;
  std::vector<int> short_labels(1, 0);
  CHECK_THROWS_AS(smooth_seams(mesh, short_labels, o), Error);
  // One region: nothing to do.
  const SmoothSeamsResult r = smooth_seams(mesh, labels, o);
  CHECK(r.segments == 0);
  CHECK(r.length_before == 0.0);
}

TEST_CASE("segment: smooth_seams on = the labels of smooth_seams off, straightened") {
  for (const Soup& soup : {fixtures::torus(40, 20), fixtures::double_torus(), fixtures::disk(12),
                           fixtures::icosphere(3)}) {
    RepairResult off = repair(soup), on = repair(soup);
    SegmentOptions o;
    o.smooth_seams = false;
    const SegmentResult ro = segment(off.mesh, o);
    CHECK(ro.smooth.segments == 0);
    CHECK(ro.smooth.replacements == 0);
    o.smooth_seams = true;
    const SegmentResult rn = segment(on.mesh, o);
    std::vector<int> labels = checks::labels(off.mesh);
    const SmoothSeamsResult direct = smooth_seams(off.mesh, labels);
    compact_labels(labels);
    CHECK(labels == checks::labels(on.mesh));
    CHECK(rn.smooth.replacements == direct.replacements);
    CHECK(rn.smooth.length_after <= rn.smooth.length_before);
    CHECK(rn.regions == ro.regions);
    CHECK(checks::check_disk_partition(on.mesh, labels) == int(rn.regions));
  }
}

TEST_CASE("smooth_seams: every shared mesh keeps disks, neighbours and junctions") {
  const std::vector<std::string> files = checks::shared_mesh_files();
  if (files.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping the shared-mesh sweep");
    return;
  }
  std::size_t meshes = 0, straightened = 0;
  double before = 0.0, after = 0.0;
  for (const std::string& path : files) {
    CAPTURE(path);
    RepairResult r = repair(read_soup(path));
    SegmentOptions o;
    o.smooth_seams = false;
    const SegmentResult s = segment(r.mesh, o);
    std::vector<int> labels = checks::labels(r.mesh);
    const Contacts contacts_before = contacts(r.mesh, labels);
    const double length = boundary_length(r.mesh, labels);
    const SmoothSeamsResult m = smooth_seams(r.mesh, labels);
    CHECK_FALSE(m.reverted);
    CHECK(checks::check_disk_partition(r.mesh, labels) == int(s.regions));
    CHECK(contacts(r.mesh, labels) == contacts_before);
    CHECK(m.length_before == doctest::Approx(length));
    CHECK(m.length_after == doctest::Approx(boundary_length(r.mesh, labels)));
    CHECK(m.length_after <= m.length_before);
    CHECK(m.passes <= std::size_t(SmoothSeamsOptions{}.max_passes));
    straightened += m.straightened;
    before += m.length_before;
    after += m.length_after;
    ++meshes;
  }
  CHECK(meshes >= 20);
  CHECK(straightened > 0);
  CHECK(after < before);
}
