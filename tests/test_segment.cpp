#include <doctest/doctest.h>

#include <cmath>

#include "checks.hpp"
#include "diskify/error.hpp"
#include "diskify/merge.hpp"
#include "diskify/refine.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "diskify/topology.hpp"
#include "fixtures.hpp"

using namespace diskify;

namespace {

struct Named {
  const char* name;
  Soup soup;
};

std::vector<Named> categories() {
  return {
      {"tetrahedron", fixtures::tetrahedron()},
      {"icosphere", fixtures::icosphere(3)},
      {"torus", fixtures::torus()},
      {"double torus", fixtures::double_torus()},
      {"triple torus", fixtures::triple_torus()},
      {"open cylinder", fixtures::open_cylinder()},
      {"disk", fixtures::disk()},
      {"pair of pants", fixtures::pair_of_pants()},
      {"moebius", fixtures::moebius()},
      {"bowtie", fixtures::bowtie()},
      {"fin", fixtures::fin()},
      {"degenerate", fixtures::degenerate()},
      {"several components", fixtures::several_components()},
  };
}

}  // namespace

TEST_CASE("segment: every region a disk, every face covered, on every fixture category") {
  for (auto& c : categories()) {
    for (Metric metric : {Metric::geodesic, Metric::isophotic}) {
      for (bool merge : {false, true}) {
        CAPTURE(std::string(c.name));
        CAPTURE(std::string(to_string(metric)));
        CAPTURE(merge);
        RepairResult r = repair(c.soup);
        SegmentOptions o;
        o.metric = metric;
        o.merge = merge;
        const SegmentResult s = segment(r.mesh, o);
        const std::vector<int> labels = checks::labels(r.mesh);
        const int k = checks::check_disk_partition(r.mesh, labels);
        CHECK(k == int(s.regions));
        CHECK(s.regions <= s.refined_regions);
        CHECK(s.refined_regions >= s.voronoi_regions);
        if (!merge) CHECK(s.regions == s.refined_regions);
      }
    }
  }
}

TEST_CASE("segment: same seed gives the same regions; the seed matters") {
  RepairResult a = repair(fixtures::double_torus());
  RepairResult b = repair(fixtures::double_torus());
  SegmentOptions o;
  o.samples = 12;
  o.seed = 42;
  segment(a.mesh, o);
  segment(b.mesh, o);
  CHECK(checks::labels(a.mesh) == checks::labels(b.mesh));
  RepairResult t = repair(fixtures::torus(40, 20));
  RepairResult u = repair(fixtures::torus(40, 20));
  o.merge = false;
  o.seed = 1;
  segment(t.mesh, o);
  o.seed = 2;
  segment(u.mesh, o);
  CHECK(checks::labels(t.mesh) != checks::labels(u.mesh));
}

TEST_CASE("segment: automatic samples follow N(g) = 2(g + 1) per component") {
  CHECK(automatic_samples(repair(fixtures::icosphere(1)).mesh) == 2);
  CHECK(automatic_samples(repair(fixtures::torus()).mesh) == 4);
  CHECK(automatic_samples(repair(fixtures::double_torus()).mesh) == 6);
  // tetrahedron (2) + torus (4) + disk (2)
  CHECK(automatic_samples(repair(fixtures::several_components()).mesh) == 8);
}

TEST_CASE("segment: bad options are rejected") {
  RepairResult r = repair(fixtures::icosphere(1));
  SegmentOptions o;
  o.refine_samples = 1;
  CHECK_THROWS_AS(segment(r.mesh, o), Error);
  o.refine_samples = 0;
  CHECK_THROWS_AS(segment(r.mesh, o), Error);
  o.refine_samples = 5;
  o.samples = -3;
  CHECK_THROWS_AS(segment(r.mesh, o), Error);
}

TEST_CASE("refine: one region per non-disk surface becomes disks") {
  for (auto& c : categories()) {
    CAPTURE(std::string(c.name));
    RepairResult r = repair(c.soup);
    std::vector<int> labels(r.mesh.n_faces(), 0);
    const DualGraph d = build_dual_graph(r.mesh, Metric::geodesic);
    const RefineResult rr = refine_to_disks(r.mesh, d, labels, {});
    CHECK(checks::check_disk_partition(r.mesh, labels) == int(rr.regions));
    const bool already_disk = topology(r.mesh).is_disk();
    CHECK((rr.splits == 0) == already_disk);
  }
  RepairResult r = repair(fixtures::torus());
  std::vector<int> labels(r.mesh.n_faces(), 0);
  const DualGraph d = build_dual_graph(r.mesh, Metric::geodesic);
  RefineOptions bad;
  bad.samples = 1;
  CHECK_THROWS_AS(refine_to_disks(r.mesh, d, labels, bad), Error);
}

TEST_CASE("merge: eps_5 and eq. (8) on a known pair") {
  // eq. (9) for the pentagon: 2 / sqrt(5 cot(pi/5)) = 0.76238...
  CHECK(regular_polygon_score(5) == doctest::Approx(0.762383).epsilon(1e-5));
  // eq. (9) for the square is 1: the score of two unit squares sharing a side, 1/sqrt(1).
  CHECK(regular_polygon_score(4) == doctest::Approx(1.0).epsilon(1e-12));

  // A 2x2 grid of unit squares split into its left and right columns: shared length 2,
  // areas 2 and 2, score 2 / sqrt(2) = 1.414.
  RepairResult r = repair(fixtures::disk(2));
  std::vector<int> labels(r.mesh.n_faces());
  for (auto f : r.mesh.faces()) labels[f.idx()] = r.mesh.calc_face_centroid(f)[0] < 1.0 ? 0 : 1;
  std::vector<int> keep = labels;
  MergeOptions o;
  o.threshold = 1.5;  // above the pair's score: no merge
  MergeResult m = merge_regions(r.mesh, keep, o);
  CHECK(m.merges == 0);
  CHECK(m.regions == 2);
  o.threshold = 1.4;  // below: merge
  m = merge_regions(r.mesh, labels, o);
  CHECK(m.merges == 1);
  CHECK(m.regions == 1);
}

TEST_CASE("merge: never merges a pair whose union is not a disk") {
  // An open cylinder cut into two halves: the halves share two segments, their union is an
  // annulus. Even with threshold 0 they must stay apart.
  RepairResult r = repair(fixtures::open_cylinder(24, 4));
  std::vector<int> labels(r.mesh.n_faces());
  for (auto f : r.mesh.faces()) labels[f.idx()] = r.mesh.calc_face_centroid(f)[1] < 0.0 ? 0 : 1;
  REQUIRE(checks::check_disk_partition(r.mesh, labels) == 2);
  MergeOptions o;
  o.threshold = 0.0;
  MergeResult m = merge_regions(r.mesh, labels, o);
  CHECK(m.merges == 0);
  // Three sectors of the cylinder: each pair shares one segment, so two merges are allowed
  // (the third would close the annulus): two regions remain.
  for (auto f : r.mesh.faces()) {
    const auto c = r.mesh.calc_face_centroid(f);
    const double a = std::atan2(c[1], c[0]);
    labels[f.idx()] = a < -1.0 ? 0 : (a < 1.0 ? 1 : 2);
  }
  REQUIRE(checks::check_disk_partition(r.mesh, labels) == 3);
  m = merge_regions(r.mesh, labels, o);
  CHECK(m.merges == 1);
  CHECK(checks::check_disk_partition(r.mesh, labels) == 2);
  // Regions that touch at a single vertex only are never merged: the four quadrants of a
  // square, diagonal pairs touch at the center. With threshold 0 all four become one disk
  // through side-sharing pairs; check the result is a disk.
  RepairResult q = repair(fixtures::disk(4));
  std::vector<int> quad(q.mesh.n_faces());
  for (auto f : q.mesh.faces()) {
    const auto c = q.mesh.calc_face_centroid(f);
    quad[f.idx()] = (c[0] < 2.0 ? 0 : 1) + (c[1] < 2.0 ? 0 : 2);
  }
  m = merge_regions(q.mesh, quad, o);
  CHECK(m.regions == 1);
  CHECK(checks::check_disk_partition(q.mesh, quad) == 1);
}

TEST_CASE("merge: rejects non-disk input regions") {
  RepairResult r = repair(fixtures::torus());
  std::vector<int> labels(r.mesh.n_faces(), 0);
  CHECK_THROWS_AS(merge_regions(r.mesh, labels, {}), Error);
}

TEST_CASE("merge: sharpness is scale independent") {
  Soup s = fixtures::icosphere(2), big = s;
  for (auto& p : big.points) p *= 1000.0;
  RepairResult a = repair(s), b = repair(big);
  const auto sa = vertex_sharpness(a.mesh), sb = vertex_sharpness(b.mesh);
  REQUIRE(sa.size() == sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) CHECK(sa[i] == doctest::Approx(sb[i]).epsilon(1e-9));
  // A flat disk's interior vertices have zero sharpness.
  RepairResult flat = repair(fixtures::disk(3));
  const auto sf = vertex_sharpness(flat.mesh);
  for (auto v : flat.mesh.vertices())
    if (!flat.mesh.is_boundary(v)) CHECK(sf[v.idx()] == doctest::Approx(0.0));
}

TEST_CASE("segment: refine = false keeps the plain Voronoi cells (a baseline)") {
  RepairResult r = repair(fixtures::torus(40, 16));
  SegmentOptions o;
  o.samples = 2;
  o.refine = false;
  const SegmentResult s = segment(r.mesh, o);
  CHECK(s.regions == 2);
  CHECK(s.merges == 0);
  // Two Voronoi cells cannot both be disks on a torus (two disks glue to a sphere).
  CHECK_FALSE(non_disk_regions(r.mesh, checks::labels(r.mesh), 2).empty());
}
