#pragma once
/// \file chart.hpp
/// Private to lib/parameterize/: one disk region in local numbering (Chart), the constants the
/// methods share, and the per-triangle geometry they all use.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/mesh.hpp"

namespace diskify::param {

inline constexpr double kTwoPi = 6.28318530717958647692;
inline constexpr double kPi = 0.5 * kTwoPi;
/// Ellipse and rounded boundaries: the longest axis at most this many times the shortest.
inline constexpr double kMaxEllipseAspect = 8.0;
/// Ellipse and rounded boundaries: chords per half curve in its arc-length table.
inline constexpr int kEllipseSamples = 512;
/// Rounded boundary: the curve x^4 + y^4 + e (x^2 + y^2) = 1 + e before its stretch. e = 0 is
/// the superellipse, whose curvature vanishes at the four axis points (there, three boundary
/// points are collinear to fourth order); e > 0 keeps the curvature >= 0.048 (half-width 1;
/// the unit circle has 1) while the curve still fills 91.8% of its bounding square (the
/// superellipse 92.7%, the ellipse pi / 4 = 78.5%).
inline constexpr double kRoundedEpsilon = 0.1;
/// Boundary edges shorter than this fraction of the loop's mean edge length are lengthened to it.
inline constexpr double kBoundaryEdgeFloor = 1e-3;
/// A UV triangle is degenerate when |signed area| <= kDegenerateRelArea * A, A = the sum of
/// |signed area| over the chart's UV triangles (about pi for a Tutte chart). With UVs of size ~1
/// the rounding error of a corner is ~1e-16, so such an area is at the level of rounding noise.
/// Flipped (signed area < 0) and degenerate are counted independently: a triangle can be both.
inline constexpr double kDegenerateRelArea = 1e-14;
/// Mean-value weights: edge lengths are floored at this fraction of the chart's mean edge length.
inline constexpr double kMvcEdgeFloor = 1e-12;
/// Mean-value weights: tan(angle / 2) is clamped to [kMvcTanMin, kMvcTanMax], so every weight is
/// positive (a zero angle, from a zero-length edge, would drop an edge) and finite (an angle of
/// pi, at a vertex on the segment between two neighbours). Non-degenerate angles are unchanged.
inline constexpr double kMvcTanMin = 1e-12;
inline constexpr double kMvcTanMax = 1e12;
/// Cotangents, LSCM and ARAP: a triangle's doubled area is floored at this fraction of its longest
/// edge squared (an angle of ~1e-12 rad). With one floored area per triangle the three floored
/// cotangents still satisfy cot a cot b + cot b cot c + cot c cot a >= 0, so the triangle's
/// stiffness stays positive semi-definite and no division is by zero.
inline constexpr double kDoubledAreaFloor = 1e-12;
/// ARAP: a global step that inverts a triangle is halved at most this many times.
inline constexpr int kArapMaxHalvings = 10;

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;
using UvMatrix = Eigen::Matrix<double, Eigen::Dynamic, 2>;

[[noreturn]] inline void not_a_disk(int region, const std::string& why) {
  throw Error(ErrorCode::topology,
              "region " + std::to_string(region) + " is not a disk (" + why + ")");
}

inline double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/// The doubled area used for weights: floored at kDoubledAreaFloor x the longest edge squared
/// and at the smallest normal double, so it is > 0 whenever it is finite.
inline double floored_doubled_area(double doubled_area, double longest_squared) {
  return std::max(
      {doubled_area, kDoubledAreaFloor * longest_squared, std::numeric_limits<double>::min()});
}

/// One region in local numbering: the boundary loop is 0..nb-1 (the region lies to its left, so
/// it runs counter-clockwise around the chart), interior vertices are nb..n-1.
struct Chart {
  int region = 0;
  int nb = 0;
  std::vector<Vec3> points;                   ///< 3D position per local vertex
  std::vector<std::array<int, 3>> triangles;  ///< per region face: local corners, halfedge order
  std::vector<double> boundary_length;        ///< 3D length of boundary edge i -> i + 1 (mod nb)
  int n() const { return static_cast<int>(points.size()); }
};

/// Corners of a triangle in an isometric 2D frame: p0 at the origin, p1 on the +x axis, p2 at
/// y >= 0, so (x0, x1, x2) is counter-clockwise (or degenerate). Also gives the doubled area
/// (>= 0) and the longest edge squared.
inline void isometric_frame(const Vec3& p0, const Vec3& p1, const Vec3& p2, std::array<Vec2, 3>& x,
                            double& doubled_area, double& longest_squared) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const double l1 = e1.norm();
  doubled_area = OpenMesh::cross(e1, e2).norm();
  longest_squared = std::max({e1.sqrnorm(), e2.sqrnorm(), (p2 - p1).sqrnorm()});
  x[0] = Vec2(0, 0);
  if (l1 > 0) {
    x[1] = Vec2(l1, 0);
    x[2] = Vec2(OpenMesh::dot(e1, e2) / l1, doubled_area / l1);
  } else {
    x[1] = Vec2(0, 0);
    x[2] = Vec2(e2.norm(), 0);
  }
}

/// tan(angle / 2) for the angle between a and b (lengths la, lb), without trigonometric calls:
/// sin / (1 + cos) for an acute angle, (1 - cos) / sin for an obtuse one, so neither cancels.
/// 0 if a or b has length 0; +inf for an angle of exactly pi.
inline double tan_half_angle(const Vec3& a, const Vec3& b, double la, double lb) {
  const double ll = la * lb, dot = OpenMesh::dot(a, b), sine = OpenMesh::cross(a, b).norm();
  if (!(ll > 0.0)) return 0.0;
  return dot >= 0.0 ? sine / (ll + dot) : (ll - dot) / sine;
}

/// Cotangents of the corner angles of triangle (p0, p1, p2), from one floored doubled area.
inline std::array<double, 3> cotangents(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3* p[3] = {&p0, &p1, &p2};
  std::array<double, 3> dots{};
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = *p[(k + 1) % 3] - *p[k], b = *p[(k + 2) % 3] - *p[k];
    dots[k] = OpenMesh::dot(a, b);
    longest = std::max(longest, a.sqrnorm());
  }
  const double area = floored_doubled_area(OpenMesh::cross(p1 - p0, p2 - p0).norm(), longest);
  return {dots[0] / area, dots[1] / area, dots[2] / area};
}

}  // namespace diskify::param
