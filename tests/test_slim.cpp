// Tests of the slim method (symmetric Dirichlet, free boundary, flip-free line search), the
// overlap test and the distortion-bounded chart splits.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/overlap.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"
#include "diskify/split_charts.hpp"
#include "diskify/topology.hpp"
#include "fixtures.hpp"

namespace {

using diskify::Mesh;
using diskify::ParameterizeOptions;
using diskify::Vec2;
using diskify::Vec3;

ParameterizeOptions slim(int iterations = 20, double tolerance = 1e-3,
                         diskify::SlimProxy proxy = diskify::SlimProxy::isotropic) {
  ParameterizeOptions p;
  p.method = diskify::ParamMethod::slim;
  p.slim_iterations = iterations;
  p.slim_tolerance = tolerance;
  p.slim_proxy = proxy;
  return p;
}

constexpr diskify::SlimProxy kProxies[] = {diskify::SlimProxy::isotropic, diskify::SlimProxy::full};

/// One region over the whole mesh (a disk).
Mesh one_chart(const diskify::Soup& soup) {
  Mesh mesh = diskify::repair(soup).mesh;
  checks::set_regions(mesh, [](int, const Vec3&) { return 0; });
  return mesh;
}

/// A half cylinder of radius 1 (a developable disk).
diskify::Soup half_cylinder(int nu = 16, int nv = 8) {
  const double pi = 3.14159265358979323846;
  return fixtures::grid(nu, nv, false, false, [&](int i, int j) {
    const double u = pi * i / nu;
    return Vec3(std::cos(u), std::sin(u), 0.3 * j);
  });
}

/// A finger: a tube of radius 1 and length `length`, open at z = 0, closed at the top by a fan
/// to one apex (a disk whose fixed-boundary start squeezes the far end into a point).
diskify::Soup finger(double length = 12.0, int nu = 12, int nv = 24) {
  const double pi = 3.14159265358979323846;
  diskify::Soup s = fixtures::grid(nu, nv, true, false, [&](int i, int j) {
    const double u = 2 * pi * i / nu;
    return Vec3(std::cos(u), std::sin(u), length * j / nv);
  });
  const int apex = static_cast<int>(s.points.size());
  s.points.push_back(Vec3(0, 0, length + 1));
  for (int i = 0; i < nu; ++i)
    s.add_face({i * (nv + 1) + nv, ((i + 1) % nu) * (nv + 1) + nv, apex});
  return s;
}

std::size_t flips(Mesh& mesh) {
  diskify::ParameterizeResult counts;
  diskify::count_uv_triangles(mesh, counts);
  return counts.flipped_triangles;
}

/// A sphere (icosphere(3)) segmented into two charts and unwrapped with slim, into `mesh`, then
/// split_charts with `options`.
diskify::SplitChartsResult split_sphere(Mesh& mesh, const diskify::SplitChartsOptions& options) {
  mesh = diskify::repair(fixtures::icosphere(3)).mesh;
  diskify::SegmentOptions seg;
  seg.samples = 2;
  diskify::segment(mesh, seg);
  const ParameterizeOptions param = slim();
  diskify::parameterize(mesh, param);
  return diskify::split_charts(mesh, param, options);
}

}  // namespace

TEST_CASE("slim: a planar disk comes out isometric, a developable one nearly so") {
  for (diskify::SlimProxy proxy : kProxies) {
    CAPTURE(std::string(diskify::to_string(proxy)));
    SUBCASE("a flat grid: distortion 0 to 1e-6 from the mean-value start on the ellipse") {
      Mesh mesh = one_chart(fixtures::disk(8));
      const diskify::ParameterizeResult r = diskify::parameterize(mesh, slim(200, 0.0, proxy));
      CHECK(r.flipped_triangles == 0);
      CHECK(r.slim_energy_end <= r.slim_energy_start);
      CHECK(r.slim_energy_end == doctest::Approx(4.0).epsilon(1e-6));
      CHECK(diskify::chart_distortions(mesh)[0] < 1e-6);
    }
    SUBCASE("a half cylinder: distortion below 1e-2 at the defaults, 1e-5 when run to the end") {
      Mesh mesh = one_chart(half_cylinder());
      const diskify::ParameterizeResult r = diskify::parameterize(mesh, slim(20, 1e-3, proxy));
      CHECK(r.flipped_triangles == 0);
      CHECK(diskify::chart_distortions(mesh)[0] < 1e-2);
      diskify::parameterize(mesh, slim(200, 0.0, proxy));
      CHECK(diskify::chart_distortions(mesh)[0] < 1e-5);
    }
  }
}

TEST_CASE("slim: the energy never rises with more iterations, and no triangle ever flips") {
  Mesh base = diskify::repair(fixtures::icosphere(3)).mesh;
  diskify::segment(base);
  for (diskify::SlimProxy proxy : kProxies) {
    CAPTURE(std::string(diskify::to_string(proxy)));
    double previous = std::numeric_limits<double>::infinity();
    for (int iterations : {0, 1, 2, 4, 8, 16}) {
      CAPTURE(iterations);
      Mesh mesh = base;
      const diskify::ParameterizeResult r =
          diskify::parameterize(mesh, slim(iterations, 0.0, proxy));
      CHECK(r.flipped_triangles == 0);
      CHECK(r.slim_energy_end <= r.slim_energy_start);
      if (iterations == 0) CHECK(r.slim_energy_end == r.slim_energy_start);
      CHECK(r.slim_energy_end <= previous);
      previous = r.slim_energy_end;
    }
  }
}

TEST_CASE("slim: a chart the isotropic proxy leaves squeezed goes on with the full proxy") {
  const Mesh base = one_chart(finger());
  ParameterizeOptions iso_only = slim(10);
  iso_only.slim_full_proxy_from = std::numeric_limits<double>::infinity();
  Mesh a = base;
  const diskify::ParameterizeResult ra = diskify::parameterize(a, iso_only);
  const double left = diskify::chart_distortions(a)[0];
  CHECK(ra.slim_full_proxy == 0);
  CHECK(left > 100.0);  // the isotropic proxy's 10 iterations leave the tip squeezed
  Mesh b = base;
  const diskify::ParameterizeResult rb = diskify::parameterize(b, slim(10));
  const double rescued = diskify::chart_distortions(b)[0];
  MESSAGE("finger: isotropic only " << left << ", then the full proxy " << rescued);
  CHECK(rb.slim_full_proxy == 1);
  CHECK(rb.flipped_triangles == 0);
  CHECK(rb.slim_energy_end < ra.slim_energy_end);
  CHECK(rescued < 0.1 * left);
  // Below the threshold (slim's energy per area, less 4, of the map as it is) nothing changes:
  // the same map, bit for bit.
  ParameterizeOptions high = slim(10);
  high.slim_full_proxy_from = ra.slim_energy_end;
  Mesh c = base;
  const diskify::ParameterizeResult rc = diskify::parameterize(c, high);
  CHECK(rc.slim_full_proxy == 0);
  CHECK(rc.slim_energy_end == ra.slim_energy_end);
  ParameterizeOptions bad = slim(10);
  bad.slim_full_proxy_from = std::numeric_limits<double>::quiet_NaN();
  Mesh d = base;
  CHECK_THROWS_AS(diskify::parameterize(d, bad), diskify::Error);
}

TEST_CASE("overlap: a flipped triangle and a boundary that crosses itself are found") {
  // A fan of four triangles around vertex 4 of a square.
  diskify::Soup soup;
  soup.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, 0)};
  for (const auto& t : std::vector<std::vector<int>>{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}})
    soup.add_face(t);
  Mesh mesh = one_chart(soup);
  auto uv = diskify::halfedge_uv(mesh);
  auto place = [&](const std::vector<Vec2>& at) {
    for (auto f : mesh.faces())
      for (auto h : mesh.fh_range(f)) uv[h] = at[mesh.to_vertex_handle(h).idx()];
  };
  place({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0.5, 0.5)});
  CHECK(diskify::find_chart_overlaps(mesh).empty());
  // The centre moved outside: the triangle (3, 0, 4) turns over.
  place({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(-0.5, 0.5)});
  const auto flipped = diskify::find_chart_overlaps(mesh);
  REQUIRE(flipped.size() == 1);
  CHECK(flipped[0].region == 0);
  CHECK(flipped[0].kind == diskify::OverlapKind::flip);

  // A strip wound 1.2 times around a circle: no triangle flips, but its ends overlap.
  const int n = 40;
  Mesh strip =
      one_chart(fixtures::grid(n, 1, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }));
  auto suv = diskify::halfedge_uv(strip);
  auto wind = [&](double sign) {
    for (auto v : strip.vertices()) {
      const Vec3 p = strip.point(v);
      const double theta = 2.0 * 3.14159265358979323846 * 1.2 * p[0] / n, r = 2.0 + 0.5 * p[1];
      for (auto h : strip.vih_range(v))
        if (!strip.is_boundary(h)) suv[h] = Vec2(r * std::cos(theta), sign * r * std::sin(theta));
    }
  };
  wind(1.0);
  if (flips(strip) > 0) wind(-1.0);  // the mirror image winds the other way round
  REQUIRE(flips(strip) == 0);
  const auto crossing = diskify::find_chart_overlaps(strip);
  REQUIRE(crossing.size() == 1);
  CHECK(crossing[0].kind == diskify::OverlapKind::boundary);
  // Wound 0.8 times, the same strip does not touch itself.
  Mesh open =
      one_chart(fixtures::grid(n, 1, false, false, [](int i, int j) { return Vec3(i, j, 0.0); }));
  auto ouv = diskify::halfedge_uv(open);
  for (const double sign : {1.0, -1.0}) {
    for (auto v : open.vertices()) {
      const Vec3 p = open.point(v);
      const double theta = 2.0 * 3.14159265358979323846 * 0.8 * p[0] / n, r = 2.0 + 0.5 * p[1];
      for (auto h : open.vih_range(v))
        if (!open.is_boundary(h)) ouv[h] = Vec2(r * std::cos(theta), sign * r * std::sin(theta));
    }
    if (flips(open) == 0) break;
  }
  REQUIRE(flips(open) == 0);
  CHECK(diskify::find_chart_overlaps(open).empty());
}

TEST_CASE("split_charts: every chart under the bound, every chart a disk, no overlap") {
  Mesh mesh = diskify::repair(fixtures::icosphere(3)).mesh;
  diskify::SegmentOptions seg;
  seg.samples = 2;
  diskify::segment(mesh, seg);
  const ParameterizeOptions param = slim();
  diskify::parameterize(mesh, param);
  const std::vector<double> before = diskify::chart_distortions(mesh);
  diskify::SplitChartsOptions options;
  options.max_distortion = 0.05;
  const diskify::SplitChartsResult r = diskify::split_charts(mesh, param, options);
  const std::vector<double> after = diskify::chart_distortions(mesh);
  CHECK(after.size() == r.charts);
  CHECK(r.charts > before.size());
  for (std::size_t c = 0; c < after.size(); ++c) {
    CAPTURE(c);
    CHECK(after[c] <= options.max_distortion);
  }
  CHECK(r.remaining_distorted == 0);
  CHECK(r.max_chart_distortion == doctest::Approx(*std::max_element(after.begin(), after.end())));
  CHECK(diskify::find_chart_overlaps(mesh).empty());
  CHECK(flips(mesh) == 0);
  auto region = diskify::face_region(mesh);
  std::vector<std::vector<int>> faces(r.charts);
  for (auto f : mesh.faces()) faces[static_cast<std::size_t>(region[f])].push_back(f.idx());
  for (const auto& members : faces) CHECK(checks::is_disk(mesh, members));
  // The splits' zig-zag seams were straightened before the pieces were unwrapped.
  CHECK(r.smoothed_segments > 0);
  CHECK(r.smoothed_length > 0.0);
  // Without the straightening: the same invariants, nothing straightened.
  Mesh raw = diskify::repair(fixtures::icosphere(3)).mesh;
  diskify::segment(raw, seg);
  diskify::parameterize(raw, param);
  diskify::SplitChartsOptions unsmoothed = options;
  unsmoothed.smooth_seams = false;
  const diskify::SplitChartsResult u = diskify::split_charts(raw, param, unsmoothed);
  CHECK(u.smoothed_segments == 0);
  CHECK(u.smoothed_length == 0.0);
  CHECK(u.charts > before.size());
  CHECK(diskify::find_chart_overlaps(raw).empty());
  // No bound: nothing is split for distortion.
  Mesh again = diskify::repair(fixtures::icosphere(3)).mesh;
  diskify::segment(again, seg);
  diskify::parameterize(again, param);
  const diskify::SplitChartsResult none = diskify::split_charts(again, param, {});
  CHECK(none.charts == before.size());
}

TEST_CASE("split_charts: the rounds go on until every chart is within the bound") {
  // A bound the sphere's two charts reach only after more rounds than the old cap of 6.
  auto run = [](int rounds, Mesh& mesh) {
    diskify::SplitChartsOptions options;
    options.max_distortion = 0.002;
    if (rounds > 0) options.max_rounds = rounds;
    return split_sphere(mesh, options);
  };
  Mesh capped, full;
  const diskify::SplitChartsResult six = run(6, capped), r = run(0, full);
  MESSAGE("6 rounds: " << six.charts << " charts, " << six.remaining_distorted
                       << " over the bound; default: " << r.rounds << " rounds, " << r.charts
                       << " charts, " << r.remaining_distorted << " over");
  CHECK(six.rounds == 6);
  CHECK(six.remaining_distorted > 0);
  CHECK(r.rounds > 6);
  CHECK(r.rounds < static_cast<std::size_t>(diskify::SplitChartsOptions{}.max_rounds));
  CHECK(r.remaining_distorted == 0);
  CHECK(r.max_chart_distortion <= 0.002);
  for (double d : diskify::chart_distortions(full)) CHECK(d <= 0.002);
  auto region = diskify::face_region(full);
  std::vector<std::vector<int>> faces(r.charts);
  for (auto f : full.faces()) faces[static_cast<std::size_t>(region[f])].push_back(f.idx());
  for (const auto& members : faces) CHECK(checks::is_disk(full, members));
  CHECK(diskify::find_chart_overlaps(full).empty());
  CHECK(flips(full) == 0);
}

TEST_CASE("split_charts: small charts merge back where the union stays within the bound") {
  auto run = [](double merge_back, Mesh& mesh) {
    diskify::SplitChartsOptions options;
    options.max_distortion = 0.004;
    options.merge_back = merge_back;
    return split_sphere(mesh, options);
  };
  Mesh kept, merged;
  const diskify::SplitChartsResult off = run(0.0, kept), on = run(0.05, merged);
  MESSAGE("without: " << off.charts << " charts; with: " << on.charts << " charts, "
                      << on.merged_back << " merged back");
  CHECK(off.merged_back == 0);
  CHECK(on.merged_back > 0);
  CHECK(on.charts + on.merged_back == off.charts);
  CHECK(on.remaining_distorted == 0);
  const std::vector<double> after = diskify::chart_distortions(merged);
  REQUIRE(after.size() == on.charts);
  for (double d : after) CHECK(d <= 0.004);
  CHECK(on.max_chart_distortion == doctest::Approx(*std::max_element(after.begin(), after.end())));
  CHECK(diskify::find_chart_overlaps(merged).empty());
  CHECK(flips(merged) == 0);
  // Every chart a disk, and every chart that no merge touched keeps its map bit for bit (a
  // refused trial puts both charts' corners back).
  auto charts_of = [](Mesh& m) {
    auto region = diskify::face_region(m);
    std::vector<std::vector<int>> faces;
    for (auto f : m.faces()) {
      const auto r = static_cast<std::size_t>(region[f]);
      if (faces.size() <= r) faces.resize(r + 1);
      faces[r].push_back(f.idx());
    }
    return faces;
  };
  const auto a = charts_of(kept), b = charts_of(merged);
  for (const auto& members : b) CHECK(checks::is_disk(merged, members));
  std::set<std::vector<int>> before(a.begin(), a.end());
  auto uv_kept = diskify::halfedge_uv(kept);
  auto uv_merged = diskify::halfedge_uv(merged);
  std::size_t untouched = 0;
  for (const auto& members : b) {
    if (!before.count(members)) continue;
    ++untouched;
    for (int f : members)
      for (auto h : merged.fh_range(Mesh::FaceHandle(f))) {
        CHECK(uv_merged[h][0] == uv_kept[h][0]);
        CHECK(uv_merged[h][1] == uv_kept[h][1]);
      }
  }
  CHECK(untouched > 0);
  CHECK(untouched + on.merged_back < off.charts);
  // Bad values are refused.
  for (const double bad : {-0.1, 1.5, std::nan("")}) {
    diskify::SplitChartsOptions options;
    options.max_distortion = 0.1;
    options.merge_back = bad;
    CHECK_THROWS_AS(diskify::split_charts(kept, slim(), options), diskify::Error);
  }
}

TEST_CASE("pack_with_splits: a long strip is cut across until the packing fills the square") {
  // A flat 24 x 1 strip, one chart: whatever the packer does, it fills a few percent of the
  // square. Each kept split cuts it across and raises the utilization by at least min_gain.
  auto strip = []() {
    Mesh mesh = one_chart(fixtures::grid(48, 2, false, false,
                                         [](int i, int j) { return Vec3(0.5 * i, 0.5 * j, 0); }));
    diskify::parameterize(mesh, slim());
    return mesh;
  };
  diskify::SplitChartsOptions split;
  split.max_distortion = 0.35;
  diskify::PackOptions pack;
  const diskify::PackSplitOptions options;
  Mesh mesh = strip();
  diskify::PackSplitResult r;
  const diskify::PackResult packed =
      diskify::pack_with_splits(mesh, slim(), split, pack, options, r);
  MESSAGE("utilization " << r.utilization_before << " -> " << packed.utilization << ", " << r.kept
                         << " of " << r.trials << " splits kept");
  CHECK(r.kept >= 2);
  CHECK(r.kept <= static_cast<std::size_t>(options.max_splits));
  CHECK(r.trials == r.kept);  // every split paid until the target was reached
  CHECK(packed.utilization >= options.target);
  CHECK(packed.charts == r.kept + 1);
  CHECK(packed.utilization >= r.utilization_before *
                                  std::pow(1.0 + options.min_gain, static_cast<double>(r.kept)) *
                                  (1.0 - 1e-9));
  CHECK(packed.utilization > 4.0 * r.utilization_before);
  // Every chart a disk, across the strip (none as long as it), within the bound, in the
  // square, no overlap, no flip.
  REQUIRE(checks::check_disk_partition(mesh, checks::labels(mesh)) ==
          static_cast<int>(packed.charts));
  auto region = diskify::face_region(mesh);
  std::vector<double> lo(packed.charts, 1e9), hi(packed.charts, -1e9);
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f)) {
      const auto c = static_cast<std::size_t>(region[f]);
      lo[c] = std::min(lo[c], mesh.point(v)[0]);
      hi[c] = std::max(hi[c], mesh.point(v)[0]);
    }
  for (std::size_t c = 0; c < lo.size(); ++c) CHECK(hi[c] - lo[c] < 16.0);
  for (double d : diskify::chart_distortions(mesh)) CHECK(d <= 0.35);
  CHECK(diskify::find_chart_overlaps(mesh).empty());
  CHECK(flips(mesh) == 0);
  auto uv = diskify::halfedge_uv(mesh);
  for (auto h : mesh.halfedges())
    if (!mesh.is_boundary(h)) {
      CHECK(uv[h][0] >= 0.0);
      CHECK(uv[h][0] <= 1.0);
      CHECK(uv[h][1] >= 0.0);
      CHECK(uv[h][1] <= 1.0);
    }
  // The same input gives the same UVs, bit for bit.
  Mesh again = strip();
  diskify::PackSplitResult r2;
  diskify::pack_with_splits(again, slim(), split, pack, options, r2);
  CHECK(checks::differing_uvs(mesh, again) == 0);
  // A gain no split can reach: every trial refused, and the mesh ends as pack() leaves it.
  diskify::PackSplitOptions never = options;
  never.min_gain = 100.0;
  Mesh refused = strip(), plain = strip();
  diskify::PackSplitResult r3;
  diskify::pack_with_splits(refused, slim(), split, pack, never, r3);
  diskify::pack(plain, pack);
  CHECK(r3.kept == 0);
  CHECK(r3.trials == 1);  // one chart: refused once, nothing left to try
  auto region_refused = diskify::face_region(refused);
  for (auto f : refused.faces()) CHECK(region_refused[f] == 0);
  CHECK(checks::differing_uvs(refused, plain) == 0);
  // Target 0: no trial. Bad values are refused.
  diskify::PackSplitOptions off = options;
  off.target = 0.0;
  Mesh untouched = strip();
  diskify::PackSplitResult r4;
  diskify::pack_with_splits(untouched, slim(), split, pack, off, r4);
  CHECK(r4.trials == 0);
  for (int bad = 0; bad < 4; ++bad) {
    diskify::PackSplitOptions o = options;
    if (bad == 0) o.target = 1.5;
    if (bad == 1) o.target = std::nan("");
    if (bad == 2) o.min_gain = -0.1;
    if (bad == 3) o.max_splits = -1;
    CHECK_THROWS_AS(diskify::pack_with_splits(untouched, slim(), split, pack, o, r4),
                    diskify::Error);
  }
}

TEST_CASE("split_charts: the short split cuts across a long chart, not along it") {
  // A 12 x 1 strip with a bump near one end: the distortion is at the bump, so the split along
  // the boundary runs from the end's boundary to the far end, lengthwise; the seeded Voronoi
  // split's bisector crosses the strip, at a twelfth of the length.
  auto strip = [] {
    return one_chart(fixtures::grid(48, 4, false, false, [](int i, int j) {
      const double x = 0.25 * i, y = 0.25 * j;
      const double r2 = (x - 1.5) * (x - 1.5) + (y - 0.5) * (y - 0.5);
      return Vec3(x, y, 0.6 * std::exp(-r2 / 0.25));
    }));
  };
  const ParameterizeOptions param = slim();
  auto split = [&](double short_split, int rounds, Mesh& mesh) {
    diskify::parameterize(mesh, param);
    diskify::SplitChartsOptions options;
    options.max_distortion = 0.01;
    options.max_rounds = rounds;
    options.short_split = short_split;
    options.through_seed = 0.0;  // the short split against the split along the boundary
    return diskify::split_charts(mesh, param, options);
  };
  Mesh along = strip(), across = strip();
  const diskify::SplitChartsResult a = split(0.0, 2, along), b = split(0.5, 2, across);
  CHECK(a.distortion_splits >= 1);
  CHECK(b.distortion_splits >= 1);
  const double along_seam = checks::boundary_length(along, checks::labels(along));
  const double across_seam = checks::boundary_length(across, checks::labels(across));
  CAPTURE(along_seam);
  CAPTURE(across_seam);
  CHECK(across_seam < 0.6 * along_seam);
  // The far half, without the bump, is one chart after the short split (the bump's half is
  // split again, along its boundary, in the last round), and cut lengthwise without it.
  auto far_half_labels = [](Mesh& m) {
    std::vector<int> far;
    auto region = diskify::face_region(m);
    for (auto f : m.faces())
      if (checks::centroid(m, f)[0] > 7.0) far.push_back(region[f]);
    std::sort(far.begin(), far.end());
    far.erase(std::unique(far.begin(), far.end()), far.end());
    return far.size();
  };
  CHECK(far_half_labels(across) == 1);
  CHECK(far_half_labels(along) > 1);
  for (Mesh* m : {&along, &across}) {
    CHECK(checks::check_disk_partition(*m, checks::labels(*m)) > 1);
    CHECK(flips(*m) == 0);
    CHECK(diskify::find_chart_overlaps(*m).empty());
  }
  // The last round always splits along the boundary: with one round, the same UVs either way.
  Mesh one_along = strip(), one_across = strip();
  split(0.0, 1, one_along);
  split(0.5, 1, one_across);
  CHECK(checks::labels(one_along) == checks::labels(one_across));
  auto uv_a = diskify::halfedge_uv(one_along);
  auto uv_b = diskify::halfedge_uv(one_across);
  bool same = true;
  for (auto h : one_along.halfedges())
    if (!one_along.is_boundary(h)) same = same && uv_a[h] == uv_b[h];
  CHECK(same);
  // Out of range.
  for (double bad : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    Mesh m = strip();
    diskify::SplitChartsOptions o;
    o.short_split = bad;
    CHECK_THROWS_AS(diskify::split_charts(m, param, o), diskify::Error);
    o = {};
    o.short_split_progress = bad;
    CHECK_THROWS_AS(diskify::split_charts(m, param, o), diskify::Error);
  }
}

TEST_CASE("split_charts: a distortion split through the seed cuts a cone point open") {
  // A 6 x 1.5 strip with a cone of height 0.6 and radius 0.6 whose apex, a grid vertex, is
  // near one end: the apex's angle defect is what the map must stretch. Split through the seed
  // (its most distorted face touches the apex), the apex ends on the border between two charts;
  // along the boundary, the border passes it by.
  auto strip = [] {
    return one_chart(fixtures::grid(24, 6, false, false, [](int i, int j) {
      const double x = 0.25 * i, y = 0.25 * j;
      const double d = std::hypot(x - 1.5, y - 0.75);
      return Vec3(x, y, 0.6 * std::max(0.0, 1.0 - d / 0.6));
    }));
  };
  const ParameterizeOptions param = slim();
  auto split = [&](double through_seed, Mesh& mesh) {
    diskify::parameterize(mesh, param);
    diskify::SplitChartsOptions options;
    options.max_distortion = 0.01;
    options.max_rounds = 1;
    options.through_seed = through_seed;
    return diskify::split_charts(mesh, param, options);
  };
  auto apex_on_border = [](Mesh& m) {
    auto region = diskify::face_region(m);
    for (auto v : m.vertices()) {
      const Vec3 p = m.point(v);
      if (std::abs(p[0] - 1.5) > 1e-9 || std::abs(p[1] - 0.75) > 1e-9) continue;
      std::vector<int> around;
      for (auto f : m.vf_range(v)) around.push_back(region[f]);
      return std::count(around.begin(), around.end(), around.front()) !=
             static_cast<std::ptrdiff_t>(around.size());
    }
    return false;
  };
  Mesh through = strip(), along = strip();
  const diskify::SplitChartsResult a = split(0.8, through), b = split(0.0, along);
  REQUIRE(a.distortion_splits == 1);
  REQUIRE(b.distortion_splits == 1);
  CHECK(apex_on_border(through));
  CHECK(!apex_on_border(along));
  // Cut open, the cone flattens: 0.0096 against 0.062 (one round each).
  CHECK(a.max_chart_distortion < 0.5 * b.max_chart_distortion);
  for (Mesh* m : {&through, &along}) {
    CHECK(checks::check_disk_partition(*m, checks::labels(*m)) == 2);
    CHECK(flips(*m) == 0);
    CHECK(diskify::find_chart_overlaps(*m).empty());
  }
  for (double bad : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    Mesh m = strip();
    diskify::SplitChartsOptions o;
    o.through_seed = bad;
    CHECK_THROWS_AS(diskify::split_charts(m, param, o), diskify::Error);
  }
}

TEST_CASE("slim: a chart that cannot come within slim_give_up stops early, and is finished") {
  // Two hemispheres of 1,283 vertices: their least distortion is far above 0.01.
  Mesh base = diskify::repair(fixtures::icosphere(4)).mesh;
  diskify::SegmentOptions seg;
  seg.samples = 2;
  diskify::segment(base, seg);
  const ParameterizeOptions full = slim(20, 0.0);
  Mesh done = base;
  const diskify::ParameterizeResult r_full = diskify::parameterize(done, full);
  const std::vector<double> converged = diskify::chart_distortions(done);
  REQUIRE(converged.size() == 2);
  CHECK(r_full.slim_given_up.empty());
  ParameterizeOptions hasty = full;
  hasty.slim_give_up = 0.01;
  hasty.slim_give_up_min_vertices = 0;
  Mesh early = base;
  const diskify::ParameterizeResult r_early = diskify::parameterize(early, hasty);
  CHECK(r_early.slim_given_up == std::vector<int>{0, 1});
  CHECK(r_early.slim_iterations >= 6);  // the third iteration at the earliest, per chart
  CHECK(r_early.slim_iterations < r_full.slim_iterations);
  CHECK(r_early.flipped_triangles == 0);
  const std::vector<double> stopped = diskify::chart_distortions(early);
  for (int c = 0; c < 2; ++c) {
    CAPTURE(c);
    CHECK(stopped[c] > hasty.slim_give_up);
    CHECK(stopped[c] > 1.01 * converged[c]);  // three iterations: 0.141 against 0.137
  }
  // Charts below slim_give_up_min_vertices, and a bound they come within, never stop early:
  // the same map as without.
  for (auto [give_up, min_vertices] : {std::pair{0.01, 100000}, std::pair{1000.0, 0}}) {
    CAPTURE(give_up);
    ParameterizeOptions o = full;
    o.slim_give_up = give_up;
    o.slim_give_up_min_vertices = min_vertices;
    Mesh same = base;
    const diskify::ParameterizeResult r = diskify::parameterize(same, o);
    CHECK(r.slim_given_up.empty());
    CHECK(r.slim_iterations == r_full.slim_iterations);
    CHECK(r.slim_energy_end == r_full.slim_energy_end);
  }
  // split_charts without a bound splits neither: it optimizes both on from where they stopped.
  const diskify::SplitChartsResult split =
      diskify::split_charts(early, full, {}, r_early.slim_given_up);
  CHECK(split.charts == 2);
  CHECK(split.given_up == 2);
  CHECK(split.finished == 2);
  CHECK(flips(early) == 0);
  const std::vector<double> finished = diskify::chart_distortions(early);
  for (int c = 0; c < 2; ++c) {
    CAPTURE(c);
    CHECK(finished[c] < 1.002 * converged[c]);
  }
  CHECK_THROWS_AS(diskify::parameterize(early,
                                        [] {
                                          ParameterizeOptions o = slim();
                                          o.slim_give_up = -1.0;
                                          return o;
                                        }()),
                  diskify::Error);
}

TEST_CASE("split_charts: an overlapping chart within the bound is unwrapped guarded, not split") {
  // spot's default atlas before the splits' seams were straightened: one chart's slim map
  // overlaps itself at a distortion under the bound. It used to be split (7 charts); unwrapped
  // again guarded, it stays one chart (6).
  const diskify::Soup soup = diskify::read_soup(std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj");
  diskify::AtlasOptions options;  // what diskify-segment runs by default
  options.parameterize.method = diskify::ParamMethod::slim;
  options.split.max_distortion = 0.25;
  options.split.smooth_seams = false;
  diskify::AtlasResult a;
  diskify::make_atlas(soup, options, a);
  INFO("charts " << a.split.charts << ", guarded " << a.split.guarded_overlaps
                 << ", overlap splits " << a.split.overlap_splits);
  CHECK(a.split.guarded_overlaps >= 1);
  CHECK(a.split.overlap_splits == 0);
  CHECK(a.split.remaining_overlaps == 0);
  CHECK(a.split.max_chart_distortion <= 0.25);
  CHECK(diskify::find_chart_overlaps(a.repaired.mesh).empty());
  CHECK(a.parameterization.flipped_triangles == 0);
}

TEST_CASE("slim atlas: the same seed gives the same UVs, bit for bit") {
  const diskify::Soup soup = fixtures::double_torus();
  for (diskify::Pipeline pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
    CAPTURE(std::string(diskify::to_string(pipeline)));
    diskify::AtlasOptions options;
    options.pipeline = pipeline;
    options.parameterize = slim();
    options.split.max_distortion = 1.0;
    options.cones.seam_weight = 0.5;
    diskify::AtlasResult a, b;
    diskify::make_atlas(soup, options, a);
    diskify::make_atlas(soup, options, b);
    CHECK(checks::differing_uvs(a.repaired.mesh, b.repaired.mesh) == 0);
    CHECK(a.parameterization.flipped_triangles == 0);
  }
}

TEST_CASE("threads: the atlas is the same, bit for bit, for 1, 2 and 8 threads") {
  const diskify::Soup soup = fixtures::double_torus();
  for (diskify::Pipeline pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut})
    for (diskify::ParamMethod method : {diskify::ParamMethod::slim, diskify::ParamMethod::tutte})
      for (diskify::SlimSolver solver : {diskify::SlimSolver::direct, diskify::SlimSolver::amg}) {
        if (method != diskify::ParamMethod::slim && solver != diskify::SlimSolver::direct) continue;
        CAPTURE(std::string(diskify::to_string(pipeline)));
        CAPTURE(std::string(diskify::to_string(method)));
        CAPTURE(std::string(diskify::to_string(solver)));
        diskify::AtlasOptions options;
        options.pipeline = pipeline;
        options.parameterize = slim();
        options.parameterize.method = method;
        options.parameterize.slim_solver = solver;
        options.split.max_distortion = method == diskify::ParamMethod::slim ? 0.25 : 1e300;
        options.cut.segment.samples = 12;  // several charts to share out
        options.parameterize.threads = 1;
        diskify::AtlasResult one;
        diskify::make_atlas(soup, options, one);
        for (int threads : {2, 8}) {
          CAPTURE(threads);
          options.parameterize.threads = threads;
          diskify::AtlasResult more;
          diskify::make_atlas(soup, options, more);
          CHECK(checks::differing_uvs(one.repaired.mesh, more.repaired.mesh) == 0);
          CHECK(more.parameterization.charts == one.parameterization.charts);
          CHECK(more.parameterization.slim_iterations == one.parameterization.slim_iterations);
          CHECK(more.parameterization.slim_energy_end == one.parameterization.slim_energy_end);
        }
        if (pipeline == diskify::Pipeline::segment) CHECK(one.parameterization.charts > 2);
      }
}

TEST_CASE("threads: a chart unwrapped alone, its solver on the threads, is the same bit for bit") {
  // One bumpy 182 x 182 disk (33,489 vertices, 66,248 triangles): a chart with most of the faces
  // runs alone, its multigrid passes and its per-triangle passes (two chunks of 32,768 and more)
  // on every thread. The mean-value start and slim both take the multigrid path
  // (slim_amg_min_vertices lowered), and the bits must not depend on the threads.
  const int n = 182;
  const diskify::Soup soup = fixtures::grid(n, n, false, false, [&](int i, int j) {
    const double x = 4.0 * i / n, y = 4.0 * j / n;
    return Vec3(x, y, 0.6 * std::sin(2.0 * x) * std::cos(1.5 * y));
  });
  ParameterizeOptions options = slim();
  options.slim_amg_min_vertices = 1000;
  Mesh one = diskify::repair(soup).mesh;
  options.threads = 1;
  const diskify::ParameterizeResult r1 = diskify::parameterize(one, options);
  REQUIRE(r1.slim_amg_charts == 1);
  CHECK(r1.slim_amg_fallbacks == 0);
  CHECK(r1.slim_cg_iterations > 0);
  CHECK(r1.flipped_triangles == 0);
  CHECK(r1.slim_energy_end < r1.slim_energy_start);
  for (int threads : {2, 8}) {
    CAPTURE(threads);
    Mesh more = diskify::repair(soup).mesh;
    options.threads = threads;
    const diskify::ParameterizeResult r = diskify::parameterize(more, options);
    CHECK(r.slim_iterations == r1.slim_iterations);
    CHECK(r.slim_cg_iterations == r1.slim_cg_iterations);
    CHECK(r.slim_energy_end == r1.slim_energy_end);
    CHECK(checks::differing_uvs(one, more) == 0);
  }
}
