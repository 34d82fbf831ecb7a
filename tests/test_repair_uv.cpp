// What repair's choices look like in the output (issue 13, items 1 and 4): output triangles that
// are no mesh face (fan triangles with a repeated corner, faces repair skipped) sit on the UVs
// of a chart and never make a UV island of their own; a soup with mixed winding gets the atlas
// of its consistently wound mesh, in the file's corner order or reoriented.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "checks.hpp"
#include "diskify/atlas.hpp"
#include "diskify/io.hpp"
#include "diskify/metrics.hpp"
#include "fixtures.hpp"

namespace {

using diskify::Soup;
using diskify::UvMesh;

class Sets {
 public:
  explicit Sets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

bool distinct(const std::array<int, 3>& t) {
  return t[0] >= 0 && t[1] >= 0 && t[2] >= 0 && t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

/// Why `uv` has a UV island that is not a chart, or "" if none. Charts are recounted here:
/// triangles with three distinct vts, joined through shared UV edges. Every other triangle must
/// have all its vts on the triangles of one chart, and every island an island counter would
/// find (triangles joined through shared vts, whatever their area) must hold a chart triangle.
std::string orphan_island(const UvMesh& uv) {
  const std::size_t n = uv.triangles.size();
  Sets charts(n), islands(n);
  std::map<std::pair<int, int>, std::size_t> edge;
  std::map<int, std::size_t> corner;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = uv.uv_triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0) return "triangle " + std::to_string(i) + " has a corner without a vt";
      auto [it, fresh] = corner.emplace(t[k], i);
      if (!fresh) islands.unite(i, it->second);
    }
    if (!distinct(t)) continue;
    for (int k = 0; k < 3; ++k) {
      const auto key = std::minmax(t[k], t[(k + 1) % 3]);
      auto [it, fresh] = edge.emplace(key, i);
      if (!fresh) charts.unite(i, it->second);
    }
  }
  std::map<int, std::set<std::size_t>> charts_of_vt;
  std::set<std::size_t> islands_with_chart;
  for (std::size_t i = 0; i < n; ++i)
    if (distinct(uv.uv_triangles[i])) {
      for (int c : uv.uv_triangles[i]) charts_of_vt[c].insert(charts.find(i));
      islands_with_chart.insert(islands.find(i));
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (!islands_with_chart.count(islands.find(i)))
      return "triangle " + std::to_string(i) + " is in a UV island without a chart triangle";
    if (distinct(uv.uv_triangles[i])) continue;
    std::set<std::size_t> common = charts_of_vt[uv.uv_triangles[i][0]];
    for (int k = 1; k < 3; ++k) {
      std::set<std::size_t> both;
      for (std::size_t c : charts_of_vt[uv.uv_triangles[i][k]])
        if (common.count(c)) both.insert(c);
      common = both;
    }
    if (common.empty())
      return "triangle " + std::to_string(i) + " (no mesh face) has vts in no common chart";
  }
  return "";
}

struct Run {
  diskify::AtlasResult result;
  UvMesh uv;
};

void run(const Soup& soup, diskify::Pipeline pipeline, Run& r, bool reorient = false) {
  diskify::AtlasOptions options;
  options.pipeline = pipeline;
  diskify::make_atlas(soup, options, r.result);
  r.uv = diskify::atlas_uv_mesh(soup, r.result, reorient);
}

/// The output checks of item 1, on any soup: no orphan island, the UV charts are the atlas's,
/// every triangle with 3D area has UV area, and the benchmark scores it without a failure.
void check_uv_of_degenerate_faces(const Soup& soup, diskify::Pipeline pipeline) {
  Run r;
  run(soup, pipeline, r);
  CHECK(orphan_island(r.uv) == "");
  const std::size_t charts = pipeline == diskify::Pipeline::segment
                                 ? r.result.segmentation.regions
                                 : r.result.repaired.report.components;
  CHECK(diskify::count_charts(r.uv) == charts);
  const diskify::Metrics m = diskify::evaluate(soup, r.uv);
  INFO(diskify::summary_line(m));
  CHECK_FALSE(m.failed);
  CHECK_FALSE(m.remeshed);
  CHECK(m.charts == charts);
  CHECK(m.disk_charts == charts);
  CHECK(m.zero_uv_faces == 0);
  CHECK(m.flipped_faces == 0);
  CHECK(std::isfinite(m.max_area_distortion));
}

}  // namespace

TEST_CASE("output: polygons that name a vertex twice are unwrapped whole") {
  const Soup soup = fixtures::repeated_corner_polygons();
  for (auto pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
    const std::string pipeline_name = diskify::to_string(pipeline);
    CAPTURE(pipeline_name);
    check_uv_of_degenerate_faces(soup, pipeline);
  }
  Run r;
  run(soup, diskify::Pipeline::cut, r);
  // 24 + 14 kept and 8 dropped fan triangles; the grid and the 16-gon are one chart each.
  REQUIRE(r.uv.triangles.size() == 46);
  CHECK(diskify::count_charts(r.uv) == 2);
  // The face a b a (vertices 6 and 7 of the grid) sits on the grid chart's vts of 6 and 7.
  const auto& aba = r.uv.uv_triangles[44];
  CHECK(aba[0] == aba[2]);
  CHECK(aba[0] != aba[1]);
  // x y x: vertices in no mesh face, on one vt of a chart.
  const auto& xyx = r.uv.uv_triangles[45];
  CHECK(xyx[0] == xyx[1]);
  CHECK(xyx[1] == xyx[2]);

  // The check fails as it should on what repair used to write: a skipped face on a vt of its own
  // (every corner at one extra vt (0, 0))...
  UvMesh old = r.uv;
  old.uvs.push_back(diskify::Vec2(0, 0));
  old.uv_triangles[45] = {int(old.uvs.size()) - 1, int(old.uvs.size()) - 1,
                          int(old.uvs.size()) - 1};
  CHECK(orphan_island(old) != "");
  // ... and on a degenerate triangle whose corners are in two different charts.
  old = r.uv;
  old.uv_triangles[45] = {aba[0], r.uv.uv_triangles[43][0], aba[0]};  // 43: a 16-gon triangle
  CHECK(orphan_island(old) != "");
}

TEST_CASE("output: cube_degenerated has no UV island that is not a chart") {
  std::string path;
  for (const std::string& f : checks::shared_mesh_files())
    if (f.size() >= 20 && f.compare(f.size() - 20, 20, "cube_degenerated.obj") == 0) path = f;
  if (path.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping cube_degenerated");
    return;
  }
  const Soup soup = diskify::read_soup(path);
  for (auto pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
    const std::string pipeline_name = diskify::to_string(pipeline);
    CAPTURE(pipeline_name);
    check_uv_of_degenerate_faces(soup, pipeline);
    Run r;
    run(soup, pipeline, r);
    // The pentagon 2 6 8 8 2 keeps (2, 6, 8): the cube is closed, 12 triangles.
    const auto& rep = r.result.repaired.report;
    CHECK(rep.triangles == 12);
    CHECK(rep.dropped_degenerate_fan_triangles == 4);
    CHECK(rep.skipped_repeated_index_faces == 2);
    CHECK(rep.components == 1);
  }
}

TEST_CASE("output: a soup with a reversed minority gets the original's atlas") {
  // Every component with fewer reversed faces than kept ones: repair reorients exactly the
  // reversed faces, so the repaired mesh is the original's and so is the atlas. Written in the
  // file's order, the reversed faces wind clockwise in UV; with reorient, the UV mesh is the
  // original's, triangle for triangle.
  const std::pair<const char*, Soup> cases[] = {
      {"torus", fixtures::torus()}, {"several components", fixtures::several_components()}};
  for (const auto& [name, original] : cases) {
    const std::string shape = name;
    CAPTURE(shape);
    std::vector<char> reversed;
    const Soup soup = fixtures::misoriented(original, 0.3, 9, &reversed);
    const std::size_t n_reversed = std::size_t(std::count(reversed.begin(), reversed.end(), 1));
    for (auto pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
      const std::string pipeline_name = diskify::to_string(pipeline);
      CAPTURE(pipeline_name);
      Run a, b, c;
      run(original, pipeline, a);
      run(soup, pipeline, b);
      run(soup, pipeline, c, true);
      REQUIRE(b.result.repaired.report.reoriented_faces == n_reversed);
      // The premise (seed 9 reverses fewer faces than it keeps in every component, the
      // tetrahedron too): the final mesh is the original's, halfedge for halfedge.
      {
        diskify::Mesh &ma = a.result.repaired.mesh, &mb = b.result.repaired.mesh;
        REQUIRE(ma.n_halfedges() == mb.n_halfedges());
        bool same = true;
        for (auto h : ma.halfedges())
          same = same && ma.to_vertex_handle(h) == mb.to_vertex_handle(h) &&
                 ma.face_handle(h) == mb.face_handle(h);
        REQUIRE(same);
      }
      CHECK(b.result.repaired.report.nonorientable_edges == 0);
      CHECK(c.uv.triangles == a.uv.triangles);
      CHECK(c.uv.uv_triangles == a.uv.uv_triangles);
      CHECK(c.uv.uvs == a.uv.uvs);
      CHECK(c.uv.region == a.uv.region);
      // In the file's order the vts are the same values, numbered in another order of use.
      CHECK(b.uv.uvs.size() == a.uv.uvs.size());
      std::size_t turned = 0;
      for (std::size_t t = 0; t < soup.n_faces(); ++t) {
        const int* f = soup.face(t);
        CHECK(b.uv.triangles[t] == (std::array<int, 3>{f[0], f[1], f[2]}));
        const auto& ta = a.uv.triangles[t];
        const auto& ua = a.uv.uv_triangles[t];
        const auto& ub = b.uv.uv_triangles[t];
        // Same corner -> UV as the original's, in the file's order.
        CAPTURE(t);
        const bool same = b.uv.triangles[t] == ta;
        const bool swapped = b.uv.triangles[t] == std::array<int, 3>{ta[0], ta[2], ta[1]};
        CHECK((same || swapped));
        const int order[2][3] = {{0, 1, 2}, {0, 2, 1}};
        for (int k = 0; k < 3; ++k)
          CHECK(b.uv.uvs[std::size_t(ub[k])] == a.uv.uvs[std::size_t(ua[order[swapped][k]])]);
        turned += swapped;
      }
      CHECK(turned == n_reversed);
      const diskify::Metrics mb = diskify::evaluate(soup, b.uv), mc = diskify::evaluate(soup, c.uv);
      CHECK_FALSE(mb.remeshed);
      CHECK(mb.flipped_faces == n_reversed);
      CHECK(mc.remeshed);  // the benchmark's rule: the f lines' corner order changed
      CHECK(mc.flipped_faces == 0);
      CHECK(mb.charts == mc.charts);
      CHECK(mb.cut_length == doctest::Approx(mc.cut_length));
      CHECK(mb.area_discrepancy == doctest::Approx(mc.area_discrepancy));
      CHECK(mb.angle_discrepancy == doctest::Approx(mc.angle_discrepancy));
    }
  }
}

TEST_CASE("output: a soup with half of its faces reversed has the original's charts") {
  const Soup original = fixtures::double_torus();
  for (unsigned seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    const Soup soup = fixtures::misoriented(original, 0.5, seed);
    for (auto pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
      const std::string pipeline_name = diskify::to_string(pipeline);
      CAPTURE(pipeline_name);
      Run a, b;
      run(original, pipeline, a);
      run(soup, pipeline, b, true);
      CHECK(b.result.repaired.report.nonorientable_edges == 0);
      CHECK(diskify::count_charts(b.uv) == diskify::count_charts(a.uv));
      const diskify::Metrics m = diskify::evaluate(soup, b.uv);
      CHECK(m.flipped_faces == 0);
      CHECK(m.disk_charts == m.charts);
    }
  }
}
