// Tests of cut_to_cones: branches of the cut to the points of greatest distortion (diskify-cut).

#include <doctest/doctest.h>

#include "checks.hpp"

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/cone_cuts.hpp"
#include "diskify/cut.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/split_charts.hpp"
#include "fixtures.hpp"

namespace {

using diskify::ConeCutOptions;
using diskify::Mesh;
using diskify::ParameterizeOptions;

ParameterizeOptions slim() {
  ParameterizeOptions p;
  p.method = diskify::ParamMethod::slim;
  return p;
}

/// The mesh cut to one disk per component and unwrapped with slim.
Mesh cut_and_unwrap(const diskify::Soup& soup) {
  Mesh mesh = diskify::repair(soup).mesh;
  diskify::cut_to_disk(mesh);
  diskify::parameterize(mesh, slim());
  return mesh;
}

double area_weighted_distortion(Mesh& mesh) {
  const std::vector<double> d = diskify::chart_distortions(mesh);
  REQUIRE(d.size() == 1);
  return d[0];
}

std::vector<diskify::Vec2> corner_uvs(Mesh& mesh) {
  auto uv = diskify::halfedge_uv(mesh);
  std::vector<diskify::Vec2> out;
  for (auto f : mesh.faces())
    for (auto h : mesh.fh_range(f)) out.push_back(uv[h]);
  return out;
}

}  // namespace

TEST_CASE("cone cuts: a sphere cut to one disk gets branches that lower its distortion") {
  Mesh mesh = cut_and_unwrap(fixtures::icosphere(3));
  const std::size_t vertices = mesh.n_vertices();
  const double before = area_weighted_distortion(mesh);
  ConeCutOptions options;
  options.seam_weight = 0.0;  // every branch that lowers the energy pays
  const diskify::ConeCutResult r = diskify::cut_to_cones(mesh, slim(), options);
  CHECK(r.branches >= 1);
  CHECK(r.tried >= r.branches);
  CHECK(r.branch_edges >= r.branches);
  CHECK(r.branch_length > 0.0);
  CHECK(r.energy_after < r.energy_before);
  CHECK(mesh.n_vertices() == vertices + r.branch_edges);  // a slit from the boundary: 1 per edge
  // Still one disk, no flipped or collapsed triangle, and the energy is the chart's distortion.
  CHECK(diskify::validate_disks(mesh).components.size() == 1);
  const double after = area_weighted_distortion(mesh);
  CHECK(after < before);
  CHECK(r.energy_before == doctest::Approx(before).epsilon(1e-9));
  CHECK(r.energy_after == doctest::Approx(after).epsilon(1e-9));
  diskify::ParameterizeResult counts;
  diskify::count_uv_triangles(mesh, counts);
  CHECK(counts.flipped_triangles == 0);
  CHECK(counts.degenerate_triangles == 0);
}

TEST_CASE("cone cuts: on spot the slits open without the map overlapping itself") {
  // Each trial starts from the disk's map, the slit's two sides together: slim moves them
  // apart, then optimizes with every step guarded and the boundary barrier on. Unguarded, the
  // first branch's map overlapped and was refused (rejected_overlaps 1, no branch).
  const diskify::Soup soup = diskify::read_soup(std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj");
  diskify::AtlasOptions options;
  options.pipeline = diskify::Pipeline::cut;
  options.parameterize = slim();
  options.cones.seam_weight = 0.1;
  diskify::AtlasResult a;
  diskify::make_atlas(soup, options, a);
  const diskify::ConeCutResult& r = a.cones;
  INFO("branches " << r.branches << " of " << r.tried << ", energy " << r.energy_before << " -> "
                   << r.energy_after);
  CHECK(r.rejected_overlaps == 0);
  CHECK(r.branches >= 2);
  CHECK(r.energy_after < 0.9 * r.energy_before);
  CHECK(a.overlap_fixes == 0);  // nothing overlapped at the end either
  CHECK(diskify::validate_disks(a.repaired.mesh).components.size() == 1);
  CHECK(a.parameterization.flipped_triangles == 0);
}

TEST_CASE("cone cuts: a branch that does not pay is not kept; a flat disk needs none") {
  SUBCASE("a high seam weight keeps the map as it was, byte for byte") {
    Mesh mesh = cut_and_unwrap(fixtures::icosphere(2));
    const std::vector<diskify::Vec2> before = corner_uvs(mesh);
    const std::size_t vertices = mesh.n_vertices();
    ConeCutOptions options;
    options.seam_weight = 1e9;
    const diskify::ConeCutResult r = diskify::cut_to_cones(mesh, slim(), options);
    CHECK(r.tried == 1);
    CHECK(r.branches == 0);
    CHECK(r.energy_after == r.energy_before);
    CHECK(mesh.n_vertices() == vertices);
    CHECK(corner_uvs(mesh) == before);
  }
  SUBCASE("a planar disk maps isometrically: no vertex distorts, nothing is tried") {
    Mesh mesh = cut_and_unwrap(fixtures::disk(12));
    ConeCutOptions options;
    options.seam_weight = 0.0;
    const diskify::ConeCutResult r = diskify::cut_to_cones(mesh, slim(), options);
    CHECK(r.tried == 0);
    CHECK(r.branches == 0);
    CHECK(r.energy_before < 0.01);  // slim stops at its tolerance, near the isometry
  }
  SUBCASE("max_branches = 0 tries nothing") {
    Mesh mesh = cut_and_unwrap(fixtures::icosphere(2));
    ConeCutOptions options;
    options.seam_weight = 0.0;
    options.max_branches = 0;
    CHECK(diskify::cut_to_cones(mesh, slim(), options).tried == 0);
  }
}

TEST_CASE("cone cuts: deterministic, and through make_atlas one disk per component") {
  const diskify::Soup soup = fixtures::several_components();
  diskify::AtlasOptions options;
  options.pipeline = diskify::Pipeline::cut;
  options.parameterize = slim();
  options.cones.seam_weight = 0.0;
  diskify::AtlasResult a, b;
  diskify::make_atlas(soup, options, a);
  diskify::make_atlas(soup, options, b);
  CHECK(corner_uvs(a.repaired.mesh) == corner_uvs(b.repaired.mesh));
  CHECK(a.cones.branches == b.cones.branches);
  const auto topology = diskify::validate_disks(a.repaired.mesh);
  CHECK(topology.components.size() == a.cut.components);
  CHECK(a.parameterization.flipped_triangles == 0);
}

TEST_CASE("cone cuts: options out of range throw") {
  Mesh mesh = cut_and_unwrap(fixtures::icosphere(1));
  for (const auto& [weight, branches, min_d] : std::vector<std::tuple<double, int, double>>{
           {-1.0, 4, 0.1},
           {std::nan(""), 4, 0.1},
           {0.5, -1, 0.1},
           {0.5, 4, -1.0},
           {0.5, 4, std::numeric_limits<double>::infinity()}}) {
    ConeCutOptions o;
    o.seam_weight = weight;
    o.max_branches = branches;
    o.min_vertex_distortion = min_d;
    checks::expect_error([&] { diskify::cut_to_cones(mesh, slim(), o); },
                         diskify::ErrorCode::invalid_option, "");
  }
}
