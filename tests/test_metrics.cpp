// The benchmark metrics (diskify/metrics.hpp, shared/reference/metrics.md) on hand-made UV
// meshes whose values are worked out by hand in the comments, read_uv_obj, diskify-eval, and
// the metrics of Diskify's own output on the bundled mesh.
#include <doctest/doctest.h>

#include "checks.hpp"

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/metrics.hpp"
#include "diskify/repair.hpp"

namespace {

namespace fs = std::filesystem;
using diskify::EvalFailure;
using diskify::Metrics;
using diskify::Soup;
using diskify::UvMesh;
using diskify::Vec2;
using diskify::Vec3;
using Tri = std::array<int, 3>;

const double kPi = 3.14159265358979323846;
const double kInf = std::numeric_limits<double>::infinity();

UvMesh uv_mesh(std::vector<Vec3> points, std::vector<Tri> triangles, std::vector<Vec2> uvs,
               std::vector<Tri> uv_triangles) {
  UvMesh m;
  m.points = std::move(points);
  m.triangles = std::move(triangles);
  m.uvs = std::move(uvs);
  m.uv_triangles = std::move(uv_triangles);
  m.region.assign(m.triangles.size(), -1);
  return m;
}

/// The input a UV mesh was made from: its own vertices and triangles.
Soup soup_of(const UvMesh& m) {
  Soup s;
  s.points = m.points;
  for (const Tri& t : m.triangles) s.add_face({t[0], t[1], t[2]});
  return s;
}

Metrics evaluate(const UvMesh& m, int resolution = 1024) {
  diskify::EvaluateOptions o;
  o.overlap_resolution = resolution;
  return diskify::evaluate(soup_of(m), m, o);
}

/// Each triangle on its own three vts, at uv_of(point) plus `offset[i]`.
template <class Fn>
UvMesh separate_charts(std::vector<Vec3> points, std::vector<Tri> triangles, Fn uv_of) {
  std::vector<Vec2> uvs;
  std::vector<Tri> uv_triangles;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    Tri u{};
    for (int k = 0; k < 3; ++k) {
      u[k] = static_cast<int>(uvs.size());
      uvs.push_back(uv_of(i, points[std::size_t(triangles[i][k])]));
    }
    uv_triangles.push_back(u);
  }
  return uv_mesh(std::move(points), std::move(triangles), std::move(uvs), std::move(uv_triangles));
}

/// Unit square split into four counter-clockwise triangles around its center, UV = (x, y),
/// one chart.
UvMesh square_fan() {
  std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}};
  std::vector<Tri> t{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  std::vector<Vec2> uv;
  for (const Vec3& q : p) uv.emplace_back(q[0], q[1]);
  return uv_mesh(p, t, uv, t);
}

/// Square [0,s]^2 as two counter-clockwise triangles sharing the diagonal (0,0)-(s,s).
std::vector<Vec3> square_points(double s) {
  return {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}};
}
const std::vector<Tri> kSquareTriangles{{0, 1, 2}, {0, 2, 3}};

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("diskify-metrics-test-" + std::to_string(::getpid()) +
                                         "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

 private:
  fs::path path_;
};

int run(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void check_not_computed(const Metrics& m) {
  for (double x : {m.area_discrepancy, m.angle_discrepancy, m.flipped, m.max_area_distortion,
                   m.max_angle_distortion, m.symmetric_dirichlet, m.cut_length, m.overlap,
                   m.utilization, m.bbox_utilization})
    CHECK(std::isnan(x));
}

}  // namespace

TEST_CASE("metrics: identity map of a planar mesh") {
  // UV = the 3D coordinates: a3 = auv per face, every angle equal, J a rotation (sigma1 = sigma2
  // = 1), so area and angle discrepancy 0, no flips, both maxima 0, and symmetric Dirichlet
  // sum_f 1/2 a3 (1 + 1 + 1 + 1) = 2 sum_f a3 = 2. No UV boundary off the 3D boundary: cut 0.
  // The square is exactly [0,1]^2: utilization 1 and 1.
  const UvMesh m = square_fan();
  const Metrics r = evaluate(m);
  CHECK_FALSE(r.failed);
  CHECK(r.failure == EvalFailure::none);
  CHECK_FALSE(r.remeshed);
  CHECK(r.triangles == 4);
  CHECK(r.charts == 1);
  CHECK(r.disk_charts == 1);
  CHECK(r.area_discrepancy == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(std::abs(r.area_discrepancy) < 1e-12);
  CHECK(std::abs(r.angle_discrepancy) < 1e-12);
  CHECK(r.flipped_faces == 0);
  CHECK(r.flipped == 0.0);
  CHECK(std::abs(r.max_area_distortion) < 1e-12);
  CHECK(std::abs(r.max_angle_distortion) < 1e-12);
  CHECK(r.symmetric_dirichlet == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(r.cut_length == 0.0);
  CHECK(r.overlap == 0.0);
  CHECK(r.utilization == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(r.bbox_utilization == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(r.degenerate_faces == 0);
  CHECK(r.zero_uv_faces == 0);

  // The same plane tilted in 3D (rotation about x) and scaled by 7, UV scaled by 3 and shifted:
  // both are normalized to unit area, so every metric is unchanged; UV area 9 over [0,1]^2.
  UvMesh tilted = m;
  for (Vec3& p : tilted.points) p = 7.0 * Vec3(p[0], p[1] * std::cos(0.7), p[1] * std::sin(0.7));
  for (Vec2& u : tilted.uvs) u = 3.0 * u + Vec2(-5.0, 2.0);
  const Metrics s = evaluate(tilted);
  CHECK_FALSE(s.failed);
  CHECK(std::abs(s.area_discrepancy) < 1e-12);
  CHECK(std::abs(s.angle_discrepancy) < 1e-12);
  CHECK(s.flipped_faces == 0);
  CHECK(std::abs(s.max_area_distortion) < 1e-12);
  CHECK(std::abs(s.max_angle_distortion) < 1e-12);
  CHECK(s.symmetric_dirichlet == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(s.utilization == doctest::Approx(9.0).epsilon(1e-12));
  CHECK(s.bbox_utilization == doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("metrics: mirrored faces are flipped, reported as min(p, 1 - p)") {
  // Square of two triangles, each its own chart; the second mirrored (u -> -u). A mirror keeps
  // areas and angles: discrepancies 0, sigma1 = sigma2 = 1 (max angle 0, Dirichlet 2), but
  // det J = -1: p = 1/2, reported min(1/2, 1/2) = 0.5.
  const UvMesh half = separate_charts(
      square_points(1.0), kSquareTriangles,
      [](std::size_t i, const Vec3& p) { return i == 1 ? Vec2(-p[0], p[1]) : Vec2(p[0], p[1]); });
  const Metrics r = evaluate(half);
  CHECK_FALSE(r.failed);
  CHECK(r.flipped_faces == 1);
  CHECK(r.flipped == 0.5);
  CHECK(std::abs(r.area_discrepancy) < 1e-12);
  CHECK(std::abs(r.angle_discrepancy) < 1e-12);
  CHECK(std::abs(r.max_angle_distortion) < 1e-12);
  CHECK(r.symmetric_dirichlet == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(r.charts == 2);
  CHECK(r.disk_charts == 2);
  CHECK(r.overlap == 0.0);  // the mirrored one lies in u <= 0, the other in u >= 0

  // Four fan triangles, each its own chart, 3 apart in u: mirroring 1 of 4 gives p = 1/4;
  // mirroring 3 of 4 gives p = 3/4, reported min(3/4, 1/4) = 1/4; all 4 gives p = 1 -> 0.
  const UvMesh fan = square_fan();
  for (int mirrored : {0, 1, 3, 4}) {
    CAPTURE(mirrored);
    const UvMesh m = separate_charts(fan.points, fan.triangles, [&](std::size_t i, const Vec3& p) {
      const double u = 3.0 * double(i);
      return int(i) < mirrored ? Vec2(u - p[0], p[1]) : Vec2(u + p[0], p[1]);
    });
    const Metrics s = evaluate(m);
    CHECK(s.flipped_faces == std::size_t(mirrored));
    CHECK(s.flipped == (mirrored == 0 || mirrored == 4 ? 0.0 : 0.25));
    CHECK(std::abs(s.angle_discrepancy) < 1e-12);
    CHECK(s.charts == 4);
    CHECK(s.disk_charts == 4);
    CHECK(s.overlap == 0.0);
  }
}

TEST_CASE("metrics: cut length of a square split along its diagonal") {
  // Square of side 3 (area 9), UV = (x, y) but each triangle its own chart: the UV boundary is
  // all 6 sides; the 4 square sides are 3D boundary, the diagonal (length 3 sqrt 2) is not and
  // is a UV boundary edge on both sides. Cut length = 1/2 (2 * 3 sqrt 2) / sqrt(9) = sqrt 2.
  const UvMesh split = separate_charts(square_points(3.0), kSquareTriangles,
                                       [](std::size_t, const Vec3& p) { return Vec2(p[0], p[1]); });
  const Metrics r = evaluate(split);
  CHECK(r.cut_length == doctest::Approx(std::sqrt(2.0)).epsilon(1e-12));
  CHECK(r.cut_length == diskify::benchmark_cut_length(split));
  CHECK(r.charts == 2);
  CHECK(r.disk_charts == 2);
  // The two triangles share the diagonal in UV: no overlap, and together exactly the box.
  CHECK(r.overlap == 0.0);
  CHECK(r.bbox_utilization == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(r.utilization == doctest::Approx(9.0).epsilon(1e-12));

  // Glued (shared vts): one chart, no cut.
  const Metrics g = evaluate(uv_mesh(square_points(3.0), kSquareTriangles,
                                     {{0, 0}, {3, 0}, {3, 3}, {0, 3}}, kSquareTriangles));
  CHECK(g.cut_length == 0.0);
  CHECK(g.charts == 1);
  CHECK(g.disk_charts == 1);
}

TEST_CASE("metrics: area distortion of a uniformly scaled chart") {
  // Unit square, two charts: triangle 0 scaled by sqrt 3 in UV, triangle 1 as is (apart in u).
  // Raw UV areas 3/2 and 1/2, total 2: auv = (3/4, 1/4), a3 = (1/2, 1/2).
  //   area discrepancy = 1/4 + 1/4 = 1/2
  //   max area distortion = max(3/2 + 2/3, 1/2 + 2) - 2 = 1/2
  //   J = sqrt(3/2) I and sqrt(1/2) I (UV scaled by 1/sqrt 2): angles kept, max angle 0,
  //   Dirichlet = 1/2 1/2 (3/2 + 3/2 + 2/3 + 2/3) + 1/2 1/2 (1/2 + 1/2 + 2 + 2) = 13/12 + 5/4
  //             = 7/3.
  const UvMesh m =
      separate_charts(square_points(1.0), kSquareTriangles, [](std::size_t i, const Vec3& p) {
        return i == 0 ? std::sqrt(3.0) * Vec2(p[0], p[1]) : Vec2(p[0] + 3.0, p[1]);
      });
  const Metrics r = evaluate(m);
  CHECK_FALSE(r.failed);
  CHECK(r.area_discrepancy == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(r.max_area_distortion == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(std::abs(r.angle_discrepancy) < 1e-12);
  CHECK(std::abs(r.max_angle_distortion) < 1e-12);
  CHECK(r.symmetric_dirichlet == doctest::Approx(7.0 / 3.0).epsilon(1e-12));
  CHECK(r.flipped_faces == 0);
  CHECK(r.cut_length == doctest::Approx(std::sqrt(2.0)).epsilon(1e-12));
  CHECK(r.utilization == doctest::Approx(2.0).epsilon(1e-12));
}

TEST_CASE("metrics: angle discrepancy and distortion of a shear") {
  // One triangle (0,0) (1,0) (0,1), angles (90, 45, 45) degrees, mapped to (0,0) (1,0) (1,1),
  // angles (45, 90, 45): same area, sum |dtheta| = pi/4 + pi/4 + 0 = pi/2, a3 = 1.
  // J = [[1, 1], [0, 1]]: sigma1 sigma2 = 1, sigma1^2 + sigma2^2 = 3, so
  // sigma1/sigma2 + sigma2/sigma1 - 2 = 3 - 2 = 1 and Dirichlet = 1/2 (3 + 3) = 3.
  UvMesh m = uv_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, {{0, 0}, {1, 0}, {1, 1}},
                     {{0, 1, 2}});
  for (int variant = 0; variant < 2; ++variant) {
    CAPTURE(variant);
    const Metrics r = evaluate(m);
    CHECK(std::abs(r.area_discrepancy) < 1e-12);
    CHECK(std::abs(r.max_area_distortion) < 1e-12);
    CHECK(r.angle_discrepancy == doctest::Approx(kPi / 2.0).epsilon(1e-12));
    CHECK(r.max_angle_distortion == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(r.symmetric_dirichlet == doctest::Approx(3.0).epsilon(1e-12));
    CHECK(r.flipped_faces == 0);
    // Same again with the 3D triangle scaled by 5 and rotated out of the xy plane.
    for (Vec3& p : m.points) p = 5.0 * Vec3(p[0] * 0.6 - p[2] * 0.8, p[1], p[0] * 0.8 + p[2] * 0.6);
  }
}

TEST_CASE("metrics: a zero-length UV side and a zero UV area") {
  // Unit square, triangle 0 identity, triangle 1 on its own vts with two at the same point:
  // auv = (1, 0), a3 = (1/2, 1/2). Area discrepancy 1/2 + 1/2 = 1. Triangle 1 has a zero-length
  // UV side: 2 pi for each of its 3 corners, weight 1/2: angle discrepancy 3 pi. Its UV area is
  // 0 with a3 > 0: max area / angle distortion and Dirichlet are +inf by definition. det = 0 is
  // not a flip.
  const UvMesh m =
      uv_mesh(square_points(1.0), kSquareTriangles,
              {{0, 0}, {1, 0}, {1, 1}, {5, 5}, {5, 5}, {6, 6}}, {{0, 1, 2}, {3, 4, 5}});
  const Metrics r = evaluate(m);
  CHECK_FALSE(r.failed);
  CHECK(r.area_discrepancy == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(r.angle_discrepancy == doctest::Approx(3.0 * kPi).epsilon(1e-12));
  CHECK(r.zero_uv_faces == 1);
  CHECK(r.max_area_distortion == kInf);
  CHECK(r.max_angle_distortion == kInf);
  CHECK(r.symmetric_dirichlet == kInf);
  CHECK(r.flipped_faces == 0);
  CHECK(r.flipped == 0.0);
  CHECK(r.charts == 2);
}

TEST_CASE("metrics: faces without 3D area are skipped by the ratio metrics") {
  // Unit square (identity, one chart) plus a triangle on the collinear points (0,0,0) (1,0,0)
  // (2,0,0): a3 = 0, on its own vts with UV area 1/4. A3 = 1, Auv = 5/4:
  //   a3 = (1/2, 1/2, 0), auv = (2/5, 2/5, 1/5): area discrepancy 1/10 + 1/10 + 1/5 = 2/5
  //   (the degenerate face counts here), angle discrepancy 0 (its weight a3 is 0),
  //   max area distortion over the square only: 4/5 + 5/4 - 2 = 1/20,
  //   J = sqrt(4/5) I on the square: Dirichlet 2 * 1/2 1/2 (4/5 + 4/5 + 5/4 + 5/4) = 41/20.
  // Cut length: the 3D edge (0,0,0)-(1,0,0) is now interior, and a UV boundary on both sides:
  // 1/2 (1 + 1) / sqrt(1) = 1.
  UvMesh m = uv_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}},
                     {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}},
                     {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, -2}, {1, -2}, {0.5, -1.5}},
                     {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}});
  const Metrics r = evaluate(m);
  CHECK_FALSE(r.failed);
  CHECK(r.degenerate_faces == 1);
  CHECK(r.area_discrepancy == doctest::Approx(0.4).epsilon(1e-12));
  CHECK(std::abs(r.angle_discrepancy) < 1e-12);
  CHECK(r.max_area_distortion == doctest::Approx(0.05).epsilon(1e-12));
  CHECK(std::abs(r.max_angle_distortion) < 1e-12);
  CHECK(r.symmetric_dirichlet == doctest::Approx(41.0 / 20.0).epsilon(1e-12));
  CHECK(r.flipped_faces == 0);
  CHECK(r.cut_length == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(r.charts == 2);
  CHECK(r.disk_charts == 2);
  // Mirroring the degenerate face's UV changes nothing: it is not counted as a flip either.
  for (int c : {4, 5, 6}) m.uvs[std::size_t(c)][0] *= -1.0;
  CHECK(evaluate(m).flipped_faces == 0);
}

TEST_CASE("metrics: remeshed detection") {
  const UvMesh m = square_fan();
  const Soup input = soup_of(m);
  CHECK_FALSE(diskify::evaluate(input, m).remeshed);

  UvMesh moved = m;
  moved.points[2][1] += 2e-5;  // beyond the 1e-5 tolerance
  Metrics r = diskify::evaluate(input, moved);
  CHECK(r.remeshed);
  CHECK(r.remeshed_reason.find("vertex 3") != std::string::npos);
  CHECK_FALSE(r.failed);                       // remeshed is reported, not a failure
  moved.points[2][1] = m.points[2][1] + 5e-6;  // within
  CHECK_FALSE(diskify::evaluate(input, moved).remeshed);

  UvMesh rotated = m;  // same triangle, corners rotated
  rotated.triangles[1] = {rotated.triangles[1][1], rotated.triangles[1][2],
                          rotated.triangles[1][0]};
  r = diskify::evaluate(input, rotated);
  CHECK(r.remeshed);
  CHECK(r.remeshed_reason.find("triangle 2") != std::string::npos);

  UvMesh reordered = m;  // faces swapped
  std::swap(reordered.triangles[0], reordered.triangles[3]);
  std::swap(reordered.uv_triangles[0], reordered.uv_triangles[3]);
  CHECK(diskify::evaluate(input, reordered).remeshed);

  UvMesh fewer = m;  // a face dropped
  fewer.triangles.pop_back();
  fewer.uv_triangles.pop_back();
  CHECK(diskify::evaluate(input, fewer).remeshed);

  UvMesh extra = m;  // a vertex added
  extra.points.emplace_back(2, 2, 0);
  CHECK(diskify::evaluate(input, extra).remeshed);

  // A quad input: its fan triangles (0 1 2) (0 2 3) keep v/f; the other diagonal does not.
  Soup quad;
  quad.points = square_points(1.0);
  quad.add_face({0, 1, 2, 3});
  const std::vector<Vec2> uv{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  CHECK_FALSE(diskify::evaluate(quad, uv_mesh(quad.points, kSquareTriangles, uv, kSquareTriangles))
                  .remeshed);
  const std::vector<Tri> other{{0, 1, 3}, {1, 2, 3}};
  CHECK(diskify::evaluate(quad, uv_mesh(quad.points, other, uv, other)).remeshed);
}

TEST_CASE("metrics: failures") {
  const UvMesh good = square_fan();
  const Soup input = soup_of(good);

  UvMesh nan_uv = good;
  nan_uv.uvs[3][1] = std::numeric_limits<double>::quiet_NaN();
  Metrics r = diskify::evaluate(input, nan_uv);
  CHECK(r.failed);
  CHECK(r.failure == EvalFailure::non_finite_uv);
  CHECK(r.failure_reason.find("vt 4") != std::string::npos);
  CHECK_FALSE(r.remeshed);  // still decided
  check_not_computed(r);

  UvMesh inf_uv = good;
  inf_uv.uvs[0][0] = kInf;
  CHECK(diskify::evaluate(input, inf_uv).failure == EvalFailure::non_finite_uv);

  UvMesh collinear = good;  // every UV on the line v = u: zero UV area
  for (Vec2& u : collinear.uvs) u[1] = u[0];
  r = diskify::evaluate(input, collinear);
  CHECK(r.failed);
  CHECK(r.failure == EvalFailure::zero_uv_area);
  check_not_computed(r);

  UvMesh tiny = good;  // UV area 1e-5^2 = 1e-10 < 1e-8
  for (Vec2& u : tiny.uvs) u *= 1e-5;
  CHECK(diskify::evaluate(input, tiny).failure == EvalFailure::zero_uv_area);
  UvMesh small = good;  // UV area 1e-3^2 = 1e-6: fine
  for (Vec2& u : small.uvs) u *= 1e-3;
  CHECK_FALSE(diskify::evaluate(input, small).failed);

  UvMesh missing = good;
  missing.uv_triangles[2][1] = -1;
  r = diskify::evaluate(input, missing);
  CHECK(r.failed);
  CHECK(r.failure == EvalFailure::missing_uvs);
  CHECK(r.failure_reason.find("triangle 3") != std::string::npos);

  UvMesh empty = good;
  empty.triangles.clear();
  empty.uv_triangles.clear();
  r = diskify::evaluate(input, empty);
  CHECK(r.failed);
  CHECK(r.failure == EvalFailure::no_faces);
  CHECK(r.remeshed);

  UvMesh flat = good;  // no 3D area at all
  for (Vec3& p : flat.points) p = Vec3(p[0], 0, 0);
  CHECK(diskify::evaluate(soup_of(flat), flat).failure == EvalFailure::zero_mesh_area);

  TempDir dir;
  r = diskify::evaluate_obj(input, dir.file("none.obj"));
  CHECK(r.failed);
  CHECK(r.failure == EvalFailure::missing_output);
  check_not_computed(r);
  CHECK(diskify::summary_line(r).rfind("FAILED (missing output", 0) == 0);

  // A corner without vt in a file.
  const std::string novt =
      dir.write("novt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nf 1/1 2/2 3\n");
  Soup tri;
  tri.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.add_face({0, 1, 2});
  r = diskify::evaluate_obj(tri, novt);
  CHECK(r.failure == EvalFailure::missing_uvs);
  CHECK_FALSE(r.remeshed);

  // Inconsistent meshes and options are errors, not results.
  UvMesh broken = good;
  broken.uv_triangles[0][0] = 99;
  CHECK_THROWS_AS(diskify::evaluate(input, broken), diskify::Error);
  diskify::EvaluateOptions o;
  o.overlap_resolution = -1;
  CHECK_THROWS_AS(diskify::evaluate(input, good, o), diskify::Error);
  o.overlap_resolution = 16385;
  CHECK_THROWS_AS(diskify::evaluate(input, good, o), diskify::Error);
  o.overlap_resolution = 0;  // skip the raster
  r = diskify::evaluate(input, good, o);
  CHECK_FALSE(r.failed);
  CHECK(std::isnan(r.overlap));
}

TEST_CASE("metrics: rasterized overlap") {
  // Two unit squares (each two triangles, its own chart) over the 3D squares at x = 0 and
  // x = 5. Second UV square shifted by `shift` in u.
  auto two_squares = [](double shift) {
    std::vector<Vec3> p = square_points(1.0);
    for (const Vec3& q : square_points(1.0)) p.push_back(q + Vec3(5, 0, 0));
    const std::vector<Tri> t{{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
    std::vector<Vec2> uv;
    for (int i = 0; i < 8; ++i)
      uv.emplace_back(p[std::size_t(i)][0] - (i < 4 ? 0.0 : 5.0 - shift), p[std::size_t(i)][1]);
    return uv_mesh(p, t, uv, t);
  };
  // On top of each other: every covered pixel is covered twice.
  CHECK(evaluate(two_squares(0.0)).overlap == 1.0);
  // Shifted by 1/2: union 3/2, common 1/2, overlap = 1/3 (up to a pixel column of 1024).
  const Metrics half = evaluate(two_squares(0.5));
  CHECK(half.overlap == doctest::Approx(1.0 / 3.0).epsilon(0.005));
  CHECK(half.charts == 2);
  CHECK(half.utilization == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(half.bbox_utilization == doctest::Approx(2.0 / 1.5).epsilon(1e-12));
  // Side by side, touching along u = 1: no pixel is covered twice, whatever the resolution.
  for (int resolution : {1, 2, 7, 8, 1024, 4096}) {
    CAPTURE(resolution);
    CHECK(evaluate(two_squares(1.0), resolution).overlap == 0.0);
  }
  CHECK(evaluate(two_squares(1.0)).bbox_utilization == doctest::Approx(1.0).epsilon(1e-12));

  // A fan of 8 triangles around (9/16, 9/16) in [0,1]^2 at resolution 8: pixel centers are at
  // (2i + 1) / 16, so the center vertex is a pixel center and its horizontal, vertical and both
  // diagonal edges pass through pixel centers. The tie rule gives each one exactly one
  // triangle: overlap 0.
  const double c = 9.0 / 16.0;
  std::vector<Vec3> p{{c, c, 0}, {0, 0, 0}, {c, 0, 0}, {1, 0, 0}, {1, c, 0},
                      {1, 1, 0}, {c, 1, 0}, {0, 1, 0}, {0, c, 0}};
  std::vector<Tri> t;
  for (int k = 0; k < 8; ++k) t.push_back({0, 1 + k, 1 + (k + 1) % 8});
  std::vector<Vec2> uv;
  for (const Vec3& q : p) uv.emplace_back(q[0], q[1]);
  const UvMesh fan = uv_mesh(p, t, uv, t);
  for (int resolution : {8, 16, 1024}) {
    CAPTURE(resolution);
    const Metrics r = evaluate(fan, resolution);
    CHECK(r.overlap == 0.0);
    CHECK(r.flipped_faces == 0);
  }
  // Folding it (the center vertex pushed out past the square's corner) makes triangles
  // overlap and flip.
  UvMesh folded = fan;
  folded.uvs[0] = Vec2(1.5, 1.5);
  const Metrics f = evaluate(folded, 64);
  CHECK(f.overlap > 0.1);
  CHECK(f.flipped_faces > 0);
}

TEST_CASE("metrics: charts that are not disks") {
  // A closed tetrahedron in one chart (all vts shared): chi = 2, no boundary.
  const std::vector<Vec3> tet{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<Tri> tet_faces{{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  const Metrics closed =
      evaluate(uv_mesh(tet, tet_faces, {{0, 0}, {1, 0}, {0, 1}, {0.3, 0.3}}, tet_faces));
  CHECK_FALSE(closed.failed);
  CHECK(closed.charts == 1);
  CHECK(closed.disk_charts == 0);

  // An annulus: a cylinder of 4 quads laid out as a ring in UV: chi = 0, two boundary loops.
  std::vector<Vec3> cyl;
  std::vector<Vec2> ring;
  for (int z = 0; z < 2; ++z)
    for (int k = 0; k < 4; ++k) {
      const double a = kPi / 2.0 * k;
      cyl.emplace_back(std::cos(a), std::sin(a), double(z));
      ring.emplace_back((1.0 + z) * std::cos(a), (1.0 + z) * std::sin(a));
    }
  std::vector<Tri> cyl_faces;
  for (int k = 0; k < 4; ++k) {
    const int a = k, b = (k + 1) % 4;
    cyl_faces.push_back({a, b, b + 4});
    cyl_faces.push_back({a, b + 4, a + 4});
  }
  const Metrics annulus = evaluate(uv_mesh(cyl, cyl_faces, ring, cyl_faces));
  CHECK(annulus.charts == 1);
  CHECK(annulus.disk_charts == 0);
  CHECK(annulus.cut_length == 0.0);

  // Three triangles on one UV edge (a fin): chi = 5 - 7 + 3 = 1 and the boundary edges form one
  // connected graph, but the edge is in three triangles.
  const std::vector<Vec3> fin{{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  const std::vector<Tri> fin_faces{{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const Metrics fins = evaluate(
      uv_mesh(fin, fin_faces, {{0, 0}, {1, 0}, {0.5, 1}, {0.5, -1}, {0.5, 0.5}}, fin_faces));
  CHECK(fins.charts == 1);
  CHECK(fins.disk_charts == 0);

  // A strip of four triangles whose last corner is its first vertex: one chart, but the vertex
  // has two fans (not a manifold vertex), chi = 5 - 9 + 4 = 0.
  const std::vector<Vec3> strip{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<Tri> strip_faces{{0, 1, 3}, {1, 4, 3}, {1, 2, 4}, {2, 0, 4}};
  const Metrics pinched =
      evaluate(uv_mesh(strip, strip_faces, {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}}, strip_faces));
  CHECK(pinched.charts == 1);
  CHECK(pinched.disk_charts == 0);

  // The 6-vertex projective plane: every edge in two triangles, chi = 6 - 15 + 10 = 1, but no
  // boundary loop.
  std::vector<Vec3> rp2_points;
  std::vector<Vec2> hexagon;
  for (int k = 0; k < 6; ++k) {
    const double a = kPi / 3.0 * k;
    rp2_points.emplace_back(std::cos(a), std::sin(a), 0.1 * k * k);
    hexagon.emplace_back(std::cos(a), std::sin(a));
  }
  const std::vector<Tri> rp2{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 1},
                             {1, 2, 4}, {2, 3, 5}, {3, 4, 1}, {4, 5, 2}, {5, 1, 3}};
  const Metrics projective = evaluate(uv_mesh(rp2_points, rp2, hexagon, rp2));
  CHECK(projective.charts == 1);
  CHECK(projective.disk_charts == 0);

  // Two triangles that share only a UV vertex are two charts, each a disk.
  const std::vector<Vec3> bow{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}, {2, 2, 0}};
  const std::vector<Tri> bow_faces{{0, 1, 2}, {2, 3, 4}};
  const Metrics bowtie =
      evaluate(uv_mesh(bow, bow_faces, {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, bow_faces));
  CHECK(bowtie.charts == 2);
  CHECK(bowtie.disk_charts == 2);
}

TEST_CASE("metrics: read_uv_obj") {
  TempDir dir;
  const std::string path = dir.write("a.obj",
                                     "# polygons, relative indices, missing vt\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0 0\nvt 1 0\nvt 1 1 0.5\nvt 0.25\n"
                                     "f 1/1/1 2/2/1 3/3/1 4/4/1\n"  // quad: two fan triangles
                                     "f -4/-4 -2/-2 -1/-1\n"        // relative v and vt
                                     "f 1//1 2//1 3//1\n"           // normals only: no vt
                                     "f 1 3/3 4\n"                  // mixed
                                     "f 1/1 2/2\n");                // too small: no triangle
  const UvMesh m = diskify::read_uv_obj(path);
  REQUIRE(m.points.size() == 4);
  REQUIRE(m.uvs.size() == 4);
  CHECK(m.uvs[2] == Vec2(1, 1));     // w dropped
  CHECK(m.uvs[3] == Vec2(0.25, 0));  // v defaults to 0
  CHECK(m.triangles == std::vector<Tri>{{0, 1, 2}, {0, 2, 3}, {0, 2, 3}, {0, 1, 2}, {0, 2, 3}});
  CHECK(m.uv_triangles ==
        std::vector<Tri>{{0, 1, 2}, {0, 2, 3}, {0, 2, 3}, {-1, -1, -1}, {-1, 2, -1}});
  CHECK(m.region == std::vector<int>(5, -1));
  // read_soup on the same file is unchanged by the vt capture.
  const Soup s = diskify::read_soup(path);
  CHECK(s.n_faces() == 5);
  CHECK(s.n_vertices() == 4);

  // Non-finite vt values are read (evaluate reports them); a file without faces is empty.
  const UvMesh n = diskify::read_uv_obj(
      dir.write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt nan 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"));
  CHECK(std::isnan(n.uvs[0][0]));
  CHECK(diskify::read_uv_obj(dir.write("nofaces.obj", "v 0 0 0\nvt 0 0\n")).triangles.empty());

  auto error_of = [&](const std::string& name, const std::string& text) {
    try {
      diskify::read_uv_obj(dir.write(name, text));
    } catch (const diskify::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\n";
  std::string e = error_of("zero.obj", head + "f 1/0 2/1 3/2\n");
  CHECK(e.find("zero.obj") != std::string::npos);
  CHECK(e.find("line 6") != std::string::npos);
  CHECK(e.find("texture index 0") != std::string::npos);
  e = error_of("range.obj", head + "f 1/1 2/2 3/3\n");
  CHECK(e.find("line 6") != std::string::npos);
  CHECK(e.find("texture coordinate 3") != std::string::npos);
  e = error_of("relative.obj", head + "f 1/-1 2/-2 3/-3\n");
  CHECK(e.find("relative texture index -3") != std::string::npos);
  e = error_of("malformed.obj", head + "vt 0 x\n");
  CHECK(e.find("line 6") != std::string::npos);
  CHECK(e.find("malformed texture coordinate") != std::string::npos);
  e = error_of("empty_vt.obj", head + "vt\n");
  CHECK(e.find("line 6") != std::string::npos);
  e = error_of("bad_corner.obj", head + "f 1/a 2/1 3/2\n");
  CHECK(e.find("line 6") != std::string::npos);
  e = error_of("a.ply", head);
  CHECK(e.find("expected .obj") != std::string::npos);
  CHECK_THROWS_AS(diskify::read_uv_obj(dir.file("missing.obj")), diskify::Error);
}

TEST_CASE("metrics: JSON-free summary line") {
  const Metrics r = evaluate(square_fan());
  const std::string line = diskify::summary_line(r);
  CHECK(line.rfind("charts 1 (1 disks) ", 0) == 0);
  CHECK(line.find("v/f preserved") != std::string::npos);
  CHECK(line.find('\n') == std::string::npos);
  UvMesh moved = square_fan();
  moved.points[0][0] = 0.5;
  const std::string remeshed =
      diskify::summary_line(diskify::evaluate(soup_of(square_fan()), moved));
  CHECK(remeshed.find("remeshed (vertex 1") != std::string::npos);
}

TEST_CASE("metrics: Diskify's own output on the bundled mesh") {
  TempDir dir;
  const std::string input = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  const std::string out = dir.file("spot.obj");
  REQUIRE(run(std::string(DISKIFY_SEGMENT_TOOL) + " '" + input + "' -q -o '" + out + "'") == 0);
  const Soup soup = diskify::read_soup(input);
  const UvMesh uv = diskify::read_uv_obj(out);
  const Metrics r = diskify::evaluate(soup, uv);
  INFO(diskify::summary_line(r));
  CHECK_FALSE(r.failed);
  CHECK_FALSE(r.remeshed);
  CHECK(r.charts >= 1);
  CHECK(r.charts == diskify::count_charts(uv));
  CHECK(r.disk_charts == r.charts);
  CHECK(r.flipped_faces == 0);
  CHECK(r.overlap == 0.0);
  CHECK(r.zero_uv_faces == 0);
  CHECK(std::isfinite(r.symmetric_dirichlet));
  CHECK(r.utilization > 0.0);
  CHECK(r.utilization <= 1.0);  // packed into [0,1]^2 without overlap
  CHECK(r.cut_length == diskify::benchmark_cut_length(uv));

  // diskify-eval (built next to diskify-segment) on the same files: exit 0 and JSON, also for
  // a missing UV mesh (a benchmark failure); exit 1 for an unreadable input.
  const std::string eval = DISKIFY_EVAL_TOOL;
  REQUIRE(fs::exists(eval));
  const std::string json = dir.file("spot.json");
  CHECK(run(eval + " '" + input + "' '" + out + "' -q --json '" + json + "'") == 0);
  const std::string text = slurp(json);
  CHECK(text.find("\"failed\": false") != std::string::npos);
  CHECK(text.find("\"disk_charts\": " + std::to_string(r.disk_charts)) != std::string::npos);
  CHECK(run(eval + " '" + input + "' '" + dir.file("none.obj") + "' -q --json '" + json + "'") ==
        0);
  CHECK(slurp(json).find("\"failure\": \"missing output\"") != std::string::npos);
  CHECK(run(eval + " '" + dir.file("none.off") + "' '" + out + "' -q") == 1);
  CHECK(run(eval + " '" + input + "' '" + out + "' --overlap-resolution -3") == 2);
}

TEST_CASE("metrics: Diskify's output on every shared mesh") {
  const std::vector<std::string> files = checks::shared_mesh_files();
  if (files.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping the shared-mesh metrics sweep");
    return;
  }
  TempDir dir;
  int meshes = 0;
  for (const std::string& path : files) {
    CAPTURE(path);
    const std::string input = path;
    const std::string out = dir.file("out.obj");
    REQUIRE(run(std::string(DISKIFY_SEGMENT_TOOL) + " '" + input + "' -q -o '" + out + "'") == 0);
    const Metrics r = diskify::evaluate_obj(diskify::read_soup(input), out);
    INFO(diskify::summary_line(r));
    CHECK_FALSE(r.failed);
    CHECK_FALSE(r.remeshed);
    CHECK(r.charts >= 1);
    CHECK(r.disk_charts == r.charts);
    // Tutte flips nothing; the faces repair reoriented (truck.obj) wind clockwise relative to
    // the file's winding, which the output keeps.
    const diskify::Soup soup = diskify::read_soup(input);
    CHECK(r.flipped_faces == diskify::repair(soup).report.reoriented_faces);
    CHECK(r.overlap == 0.0);
    ++meshes;
  }
  CHECK(meshes >= 20);
}
