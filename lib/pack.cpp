/// \file pack.cpp
/// The paper's grid packing (section 4.3): one square cell per chart, best of `rotations` angles;
/// and the texel-density-keeping packers (skyline on bounding rectangles, horizon on outlines).

#include "diskify/pack.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "detail/regions.hpp"
#include "detail/threads.hpp"
#include "diskify/error.hpp"

namespace diskify {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;
/// Charts with more distinct UV points than this are searched on their convex hull only.
constexpr std::size_t kHullThreshold = 256;
/// An angle replaces the best one only if it shrinks the extent by more than this (relative):
/// near-ties resolve to the smallest angle whatever the rounding.
constexpr double kTieTolerance = 1e-12;
/// Slack of the final "inside [0,1]^2 / inside its cell" check (rounding only).
constexpr double kBoundsSlack = 1e-12;

using detail::FacesByRegion;
using detail::group_faces_by_region;

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

bool lex_less(const Vec2& a, const Vec2& b) {
  return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
}

/// Andrew's monotone chain on lexicographically sorted, distinct points (>= 3); the hull in
/// counter-clockwise order without collinear points.
void convex_hull(const std::vector<Vec2>& sorted, std::vector<Vec2>& hull) {
  const std::size_t n = sorted.size();
  hull.assign(2 * n, Vec2(0, 0));
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (m >= 2 && cross(hull[m - 2], hull[m - 1], sorted[i]) <= 0.0) --m;
    hull[m++] = sorted[i];
  }
  const std::size_t lower = m + 1;
  for (std::size_t i = n - 1; i-- > 0;) {
    while (m >= lower && cross(hull[m - 2], hull[m - 1], sorted[i]) <= 0.0) --m;
    hull[m++] = sorted[i];
  }
  hull.resize(m - 1);  // the last point repeats the first
}

struct Box {
  double x0, y0, x1, y1;
};

Vec2 rotate(const Vec2& p, double c, double s) {
  return Vec2(c * p[0] - s * p[1], s * p[0] + c * p[1]);
}

Box rotated_box(const std::vector<Vec2>& points, double c, double s) {
  const double inf = std::numeric_limits<double>::infinity();
  Box b{inf, inf, -inf, -inf};
  for (const Vec2& p : points) {
    const Vec2 q = rotate(p, c, s);
    b.x0 = std::min(b.x0, q[0]);
    b.y0 = std::min(b.y0, q[1]);
    b.x1 = std::max(b.x1, q[0]);
    b.y1 = std::max(b.y1, q[1]);
  }
  return b;
}

}  // namespace

PackResult pack_grid(Mesh& mesh, const PackOptions& options) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;

  if (!(options.margin >= 0.0 && options.margin < 0.5))
    throw Error(ErrorCode::invalid_option,
                "pack margin must be in [0, 0.5), got " + std::to_string(options.margin));
  if (options.rotations < 1)
    throw Error(ErrorCode::invalid_option,
                "pack rotations must be >= 1, got " + std::to_string(options.rotations));

  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const FacesByRegion groups = group_faces_by_region(mesh, region);
  const int k = groups.regions();

  PackResult result;
  result.charts = static_cast<std::size_t>(k);
  if (k == 0) return result;
  int p = static_cast<int>(std::sqrt(static_cast<double>(k)));
  while (static_cast<long long>(p) * p < k) ++p;
  while (p > 1 && static_cast<long long>(p - 1) * (p - 1) >= k) --p;
  result.grid_side = p;

  const double cell = 1.0 / p;
  const double target = (1.0 - 2.0 * options.margin) / p;  // side of the chart's scaled bbox
  std::vector<double> cosines(static_cast<std::size_t>(options.rotations));
  std::vector<double> sines(cosines.size());
  for (int i = 0; i < options.rotations; ++i) {
    const double angle = kHalfPi * i / options.rotations;
    cosines[i] = i == 0 ? 1.0 : std::cos(angle);
    sines[i] = i == 0 ? 0.0 : std::sin(angle);
  }

  std::vector<Vec2> points, hull;
  for (int c = 0; c < k; ++c) {
    const int* faces = groups.faces.data() + groups.start[c];
    const int nf = groups.start[c + 1] - groups.start[c];

    points.clear();
    for (int i = 0; i < nf; ++i)
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
        const Vec2 q = uv[h];
        if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
          throw Error(ErrorCode::invalid_input,
                      "chart " + std::to_string(c) + " has a non-finite UV");
        points.push_back(q);
      }
    std::sort(points.begin(), points.end(), lex_less);
    points.erase(std::unique(points.begin(), points.end()), points.end());
    const std::vector<Vec2>* search = &points;
    if (points.size() > kHullThreshold) {
      convex_hull(points, hull);
      search = &hull;
    }

    int best = 0;
    Box best_box = rotated_box(*search, cosines[0], sines[0]);
    double best_extent = std::max(best_box.x1 - best_box.x0, best_box.y1 - best_box.y0);
    for (int i = 1; i < options.rotations; ++i) {
      const Box b = rotated_box(*search, cosines[i], sines[i]);
      const double extent = std::max(b.x1 - b.x0, b.y1 - b.y0);
      if (extent < best_extent * (1.0 - kTieTolerance)) {
        best = i;
        best_box = b;
        best_extent = extent;
      }
    }

    const int col = c % p, row = c / p;
    const Vec2 center((col + 0.5) * cell, (row + 0.5) * cell);
    if (best_extent > 0.0) {
      const double scale = target / best_extent;
      const Vec2 mid(0.5 * (best_box.x0 + best_box.x1), 0.5 * (best_box.y0 + best_box.y1));
      for (int i = 0; i < nf; ++i)
        for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i])))
          uv[h] = center + scale * (rotate(uv[h], cosines[best], sines[best]) - mid);
    } else {
      // All corners share one UV: nothing to scale, the chart is a point at the cell center.
      for (int i = 0; i < nf; ++i)
        for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) uv[h] = center;
    }

    // Not clamped: a corner outside its cell (beyond rounding) is a bug.
    const double lo_x = col * cell - kBoundsSlack, hi_x = (col + 1) * cell + kBoundsSlack;
    const double lo_y = row * cell - kBoundsSlack, hi_y = (row + 1) * cell + kBoundsSlack;
    for (int i = 0; i < nf; ++i)
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
        const Vec2 q = uv[h];
        if (!(q[0] >= lo_x && q[0] <= hi_x && q[1] >= lo_y && q[1] <= hi_y) ||
            !(q[0] >= -kBoundsSlack && q[0] <= 1.0 + kBoundsSlack && q[1] >= -kBoundsSlack &&
              q[1] <= 1.0 + kBoundsSlack))
          throw Error(ErrorCode::internal,
                      "pack: chart " + std::to_string(c) + " has a UV outside its grid cell");
      }
  }

  double area = 0.0;
  for (FaceHandle f : mesh.faces()) {
    const HalfedgeHandle h0 = mesh.halfedge_handle(f);
    const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
    const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
    area += 0.5 * std::abs(cross(uv[h0], uv[h1], uv[h2]));
  }
  result.utilization = area;
  return result;
}

// ------------------------------------------------------------------------------------------------
// skyline and horizon

namespace {

constexpr int kMaxResolution = 32768;
/// Horizon columns at most (the placement search costs columns x chart width per chart).
constexpr int kMaxColumns = 2048;
/// Rasterized outlines grow by this much (in texels) on every side, against rounding.
constexpr double kRasterSlack = 1e-7;
/// The scale search stops once its bracket [fits, does not fit] is this tight (relative).
constexpr double kScaleTolerance = 1e-3;
/// Hard cap on the packings one search tries (the bracket shrinks long before).
constexpr int kMaxAttempts = 80;
/// Further placement orders are tried for at most this many charts: the order matters most for
/// few charts, and a scale that no order packs costs one packing per order (1280 icosphere
/// patches: 2.8 s with four orders, 0.9 s with one).
constexpr int kMaxOrderedCharts = 256;
/// A chart's density from its areas is used only up to this multiple of its density from its
/// edge lengths (the two agree within the map's distortion; far beyond, the map collapsed).
constexpr double kMaxAreaDensityRatio = 1e3;
/// Charts whose longer side is at least this fraction of the side of a square of all charts'
/// area try PackOptions::angles rotations (all 26 shared meshes at 6 angles: utilization 0.576
/// -> 0.611; BENCHMARKS.md, "Rotated long charts").
constexpr double kLongChart = 0.6;
/// The rotated packing tries every placement order up to this many charts, the first above:
/// few charts gain most from the order (spot 0.449 -> 0.510, turbineblade 0.638 -> 0.665), and
/// with more, the extra orders cost more than they gain (cow, 42 charts: pack 0.56 -> 1.05 s
/// for nothing).
constexpr int kRotatedOrderCharts = 16;
/// A UV may leave [0,1] by this much through rounding before it is clamped; more is a bug.
constexpr double kClampSlack = 1e-9;

struct Segment {
  Vec2 a, b;
};

/// A further rotation of a chart's local frame: local points rotated by (c, s), less `origin`,
/// land in [0, w] x [0, h]. Frame 0 is the identity (the minimum-area rectangle itself).
struct Frame {
  double c = 1.0, s = 0.0;
  Vec2 origin{0.0, 0.0};
  double w = 0.0, h = 0.0;
};

/// One chart in its own frame: scaled to the common texel density, rotated to its minimum-area
/// rectangle, that rectangle moved to [0, w] x [0, h].
struct Chart {
  int id = 0;
  const int* faces = nullptr;
  int n_faces = 0;
  double density = 0.0;           ///< chart UV -> density units (3D length)
  double c = 1.0, s = 0.0;        ///< rotation to the minimum-area rectangle
  Vec2 origin{0.0, 0.0};          ///< rectangle corner, subtracted after the rotation
  double w = 0.0, h = 0.0;        ///< rectangle size in density units
  double area = 0.0;              ///< UV area in density units (= 3D area for ordinary charts)
  std::vector<Segment> segments;  ///< distinct UV edges, in the local frame
  std::vector<Frame> frames;      ///< rotations tried: frames[0] is the identity
  std::vector<Vec2> hull;         ///< convex hull of the rasterized corners, in the local frame

  /// Width and height of orientation o = 4 x frame + quarter turns.
  double width(int o) const {
    const Frame& fr = frames[o / 4];
    return o % 2 == 0 ? fr.w : fr.h;
  }
  double height(int o) const {
    const Frame& fr = frames[o / 4];
    return o % 2 == 0 ? fr.h : fr.w;
  }

  Vec2 local(const Vec2& uv) const {
    const Vec2 p = density * uv;
    return Vec2(c * p[0] - s * p[1] - origin[0], s * p[0] + c * p[1] - origin[1]);
  }
};

/// Quarter turns (counter-clockwise) of a point of the [0, w] x [0, h] frame, landing again in
/// the positive quadrant: o = 0, 1, 2, 3 turns by 0, 90, 180, 270 degrees.
Vec2 turn(const Vec2& p, int o, double w, double h) {
  switch (o) {
    case 0:
      return p;
    case 1:
      return Vec2(h - p[1], p[0]);
    case 2:
      return Vec2(w - p[0], h - p[1]);
    default:
      return Vec2(p[1], w - p[0]);
  }
}

/// A local point in frame fr (the identity frame leaves it bit for bit as it is).
Vec2 in_frame(const Frame& fr, const Vec2& p, bool identity) {
  if (identity) return p;
  return Vec2(fr.c * p[0] - fr.s * p[1] - fr.origin[0], fr.s * p[0] + fr.c * p[1] - fr.origin[1]);
}

/// Texel-column coordinates of a local point in orientation o (frame o / 4, turned o % 4
/// quarter turns) at f texels per density unit, offset by the half padding r. Rasterization
/// and the final UVs both go through here, so the two agree bit for bit.
Vec2 to_columns(const Chart& chart, const Vec2& local, int o, double f, double r) {
  const Frame& fr = chart.frames[o / 4];
  const Vec2 q = turn(in_frame(fr, local, o < 4), o % 4, fr.w, fr.h);
  return Vec2(r + f * q[0], r + f * q[1]);
}

/// The rotation (cosine, sine) that takes the minimum-area bounding rectangle of a convex
/// polygon (counter-clockwise, no collinear points) to the axes: rotating calipers, each hull
/// edge direction tried once with the three other calipers advanced monotonically (the
/// optimal rectangle has a side on a hull edge, Freeman & Shapira 1975). Exact ties keep the
/// first edge.
std::pair<double, double> min_area_rotation(const std::vector<Vec2>& hull) {
  const std::size_t n = hull.size();
  auto unit = [](const Vec2& d) {
    const double len = d.norm();
    return len > 0.0 ? Vec2(d[0] / len, d[1] / len) : Vec2(1.0, 0.0);
  };
  if (n < 2) return {1.0, 0.0};
  if (n == 2) {
    const Vec2 e = unit(hull[1] - hull[0]);
    return {e[0], -e[1]};
  }
  auto dot = [](const Vec2& a, const Vec2& b) { return a[0] * b[0] + a[1] * b[1]; };
  auto next = [n](std::size_t i) { return i + 1 == n ? 0 : i + 1; };
  std::size_t right = 0, top = 0, left = 0;
  double best_area = std::numeric_limits<double>::infinity();
  Vec2 best_e(1.0, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e = unit(hull[next(i)] - hull[i]);
    const Vec2 normal(-e[1], e[0]);  // points inside (counter-clockwise hull)
    if (i == 0) {
      for (std::size_t j = 1; j < n; ++j) {
        if (dot(hull[j], e) > dot(hull[right], e)) right = j;
        if (dot(hull[j], normal) > dot(hull[top], normal)) top = j;
        if (dot(hull[j], e) < dot(hull[left], e)) left = j;
      }
    } else {
      for (std::size_t k = 0; k < n && dot(hull[next(right)] - hull[right], e) > 0.0; ++k)
        right = next(right);
      for (std::size_t k = 0; k < n && dot(hull[next(top)] - hull[top], normal) > 0.0; ++k)
        top = next(top);
      for (std::size_t k = 0; k < n && dot(hull[next(left)] - hull[left], e) < 0.0; ++k)
        left = next(left);
    }
    const double width = dot(hull[right] - hull[left], e);
    const double height = dot(hull[top] - hull[i], normal);
    const double area = width * height;
    if (area < best_area * (1.0 - kTieTolerance)) {
      best_area = area;
      best_e = e;
    }
  }
  // (x, y) -> (x e + y e_perp): rotation by minus the angle of e.
  return {best_e[0], -best_e[1]};
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * ((b - a) % (c - a)).norm();
}

/// Builds the chart's frame: density (eq.: UV area = 3D area), minimum-area rotation, segments.
Chart make_chart(Mesh& mesh, const OpenMesh::FProp<int>& region, const OpenMesh::HProp<Vec2>& uv,
                 int id, const int* faces, int n_faces, std::vector<Vec2>& points,
                 std::vector<Vec2>& hull) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  Chart chart;
  chart.id = id;
  chart.faces = faces;
  chart.n_faces = n_faces;

  double area3 = 0.0, area_uv = 0.0, length3 = 0.0, length_uv = 0.0;
  int positive = 0, negative = 0;  // UV triangles turning counter-clockwise / clockwise
  for (int i = 0; i < n_faces; ++i) {
    const FaceHandle f(faces[i]);
    const HalfedgeHandle h0 = mesh.halfedge_handle(f);
    const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
    const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
    const Vec3& p0 = mesh.point(mesh.to_vertex_handle(h0));
    const Vec3& p1 = mesh.point(mesh.to_vertex_handle(h1));
    const Vec3& p2 = mesh.point(mesh.to_vertex_handle(h2));
    const Vec2 q0 = uv[h0], q1 = uv[h1], q2 = uv[h2];
    for (const Vec2& q : {q0, q1, q2})
      if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
        throw Error(ErrorCode::invalid_input,
                    "chart " + std::to_string(id) + " has a non-finite UV");
    const double twice_signed = cross(q0, q1, q2);
    positive += twice_signed > 0.0;
    negative += twice_signed < 0.0;
    area3 += triangle_area(p0, p1, p2);
    area_uv += 0.5 * std::abs(twice_signed);
    length3 += (p1 - p0).norm() + (p2 - p1).norm() + (p0 - p2).norm();
    length_uv += (q1 - q0).norm() + (q2 - q1).norm() + (q0 - q2).norm();
  }
  // A map that collapsed the chart (UV area vanishing next to its UV lengths) would get a density
  // out of all proportion, +inf once the UV area underflows (then NaN UVs: "chart 70 has a UV
  // outside the unit square", arap on an office chair): it is sized by its lengths instead.
  const double by_length = length3 > 0.0 && length_uv > 0.0 ? length3 / length_uv : 0.0;
  const double by_area = area3 > 0.0 && area_uv > 0.0 ? std::sqrt(area3 / area_uv) : 0.0;
  if (by_area > 0.0 && std::isfinite(by_area) &&
      !(std::isfinite(by_length) && by_area > kMaxAreaDensityRatio * by_length))
    chart.density = by_area;
  else if (by_length > 0.0 && std::isfinite(by_length))
    chart.density = by_length;  // a sliver: keep its length instead
  else
    chart.density = 0.0;  // no extent in 3D or in UV: a point
  // Coordinates near the double range: scaled down until every density x UV stays finite.
  double largest = 0.0;
  for (int i = 0; i < n_faces; ++i)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i])))
      largest = std::max({largest, std::abs(uv[h][0]), std::abs(uv[h][1])});
  if (largest > 0.0 && !(chart.density * largest < 0x1p1000)) chart.density = 0x1p1000 / largest;
  chart.area = chart.density * (chart.density * area_uv);  // density^2 alone may overflow

  // An edge is interior to the chart when the face across it is in the chart and agrees on
  // both corner UVs. When every UV triangle turns the same way, the union of the triangles is
  // bounded by the other (outline) edges: a point on an interior edge, or a vertex all of whose
  // edges are interior, has triangles all around it. So only outline edges are rasterized and
  // only their ends enter the convex hull; with flipped or degenerate UV triangles, all are.
  const bool outline_only = positive == n_faces || negative == n_faces;
  auto interior = [&](HalfedgeHandle h) {
    const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
    const FaceHandle g = mesh.face_handle(o);
    return g.is_valid() && region[g] == id && uv[o] == uv[mesh.prev_halfedge_handle(h)] &&
           uv[mesh.prev_halfedge_handle(o)] == uv[h];
  };
  std::vector<std::pair<HalfedgeHandle, HalfedgeHandle>> kept;  // (from corner, to corner)
  kept.reserve(static_cast<std::size_t>(outline_only ? n_faces : 3 * n_faces));
  for (int i = 0; i < n_faces; ++i)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
      if (interior(h)) {
        // Twice in the chart: rasterize it once (from the smaller halfedge), or not at all.
        if (outline_only || mesh.opposite_halfedge_handle(h).idx() < h.idx()) continue;
      }
      kept.emplace_back(mesh.prev_halfedge_handle(h), h);
    }

  points.clear();
  for (const auto& [from, to] : kept) {
    points.push_back(chart.density * uv[from]);
    points.push_back(chart.density * uv[to]);
  }
  std::sort(points.begin(), points.end(), lex_less);
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() >= 3) {
    convex_hull(points, hull);
  } else {
    hull = points;
  }
  std::tie(chart.c, chart.s) = min_area_rotation(hull);

  // Rectangle corner from every corner's rotated UV, so that the local frame contains all of
  // them exactly: local() then gives 0 <= x <= w and 0 <= y <= h.
  const double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, y0 = inf;
  for (int i = 0; i < n_faces; ++i)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
      const Vec2 p = chart.density * uv[h];
      x0 = std::min(x0, chart.c * p[0] - chart.s * p[1]);
      y0 = std::min(y0, chart.s * p[0] + chart.c * p[1]);
    }
  chart.origin = Vec2(x0, y0);
  for (int i = 0; i < n_faces; ++i)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
      const Vec2 q = chart.local(uv[h]);
      chart.w = std::max(chart.w, q[0]);
      chart.h = std::max(chart.h, q[1]);
    }
  chart.segments.reserve(kept.size());
  for (const auto& [from, to] : kept)
    chart.segments.push_back(Segment{chart.local(uv[from]), chart.local(uv[to])});
  chart.frames.resize(1);
  chart.frames[0].w = chart.w;
  chart.frames[0].h = chart.h;
  chart.hull.reserve(hull.size());
  for (const Vec2& p : hull)
    chart.hull.emplace_back(chart.c * p[0] - chart.s * p[1] - chart.origin[0],
                            chart.s * p[0] + chart.c * p[1] - chart.origin[1]);
  return chart;
}

/// Adds the frames turned by j x 90 / angles degrees (j = 1 .. angles - 1) from the minimum-area
/// rectangle; each frame's box from the chart's convex hull (every corner lies in it, up to
/// rounding, which the final clamp to [0,1]^2 absorbs).
void add_frames(Chart& chart, int angles) {
  const double inf = std::numeric_limits<double>::infinity();
  chart.frames.resize(static_cast<std::size_t>(angles));
  for (int j = 1; j < angles; ++j) {
    Frame& fr = chart.frames[static_cast<std::size_t>(j)];
    const double a = 1.5707963267948966 * j / angles;  // pi / 2
    fr.c = std::cos(a);
    fr.s = std::sin(a);
    double fx = inf, fy = inf;
    for (const Vec2& p : chart.hull) {
      const Vec2 q = in_frame(fr, p, false);
      fx = std::min(fx, q[0]);
      fy = std::min(fy, q[1]);
    }
    fr.origin = Vec2(fx, fy);
    for (const Vec2& p : chart.hull) {
      const Vec2 q = in_frame(fr, p, false);
      fr.w = std::max(fr.w, q[0]);
      fr.h = std::max(fr.h, q[1]);
    }
  }
}

/// A chart's padded footprint in one orientation, per texel column: it occupies
/// [y + bottom[i], y + top[i]] of column x + i when placed at (x, y). Empty columns have
/// bottom = +inf, top = -inf.
struct Profile {
  int columns = 0;
  std::vector<double> bottom, top;
  double height = 0.0;  ///< max of top
  double shift = 0.0;   ///< added to to_columns()'s y to get the profile's frame
};

/// Rasterizes the chart's edges into per-column extents (every point of a triangle clipped to a
/// column strip lies between that strip's lowest and highest edge point), then grows them by
/// the half padding r in x and y (a max-norm dilation, rounded out to whole columns).
/// `rectangle` uses the padded bounding rectangle instead (skyline).
void make_profile(const Chart& chart, int o, double f, double r, bool rectangle, Profile& p,
                  std::vector<double>& lo, std::vector<double>& hi) {
  const double wo = chart.width(o);
  const double ho = chart.height(o);
  const double inf = std::numeric_limits<double>::infinity();
  const int n = std::max(1, static_cast<int>(std::ceil(f * wo + 2.0 * r)));
  p.columns = n;
  p.bottom.assign(static_cast<std::size_t>(n), inf);
  p.top.assign(static_cast<std::size_t>(n), -inf);
  if (rectangle) {
    std::fill(p.bottom.begin(), p.bottom.end(), 0.0);
    std::fill(p.top.begin(), p.top.end(), f * ho + 2.0 * r + 2.0 * kRasterSlack);
    p.height = p.top[0];
    p.shift = kRasterSlack;
    return;
  }
  lo.assign(static_cast<std::size_t>(n), inf);
  hi.assign(static_cast<std::size_t>(n), -inf);
  auto column = [n](double x) { return std::clamp(static_cast<int>(std::floor(x)), 0, n - 1); };
  auto mark = [&](int col, double y0, double y1) {
    lo[col] = std::min(lo[col], std::min(y0, y1));
    hi[col] = std::max(hi[col], std::max(y0, y1));
  };
  for (const Segment& seg : chart.segments) {
    Vec2 a = to_columns(chart, seg.a, o, f, r), b = to_columns(chart, seg.b, o, f, r);
    if (b[0] < a[0]) std::swap(a, b);
    const int c0 = column(a[0]), c1 = column(b[0]);
    if (c0 == c1) {
      mark(c0, a[1], b[1]);
      continue;
    }
    const double slope = (b[1] - a[1]) / (b[0] - a[0]);  // b[0] > a[0]: different columns
    for (int c = c0; c <= c1; ++c) {
      const double xa = std::max(a[0], static_cast<double>(c));
      const double xb = std::min(b[0], static_cast<double>(c + 1));
      mark(c, a[1] + slope * (xa - a[0]), a[1] + slope * (xb - a[0]));
    }
  }
  const int reach = static_cast<int>(std::ceil(r));
  double y_min = inf;
  for (int c = 0; c < n; ++c) {
    double b = inf, t = -inf;
    for (int d = std::max(0, c - reach); d <= std::min(n - 1, c + reach); ++d) {
      b = std::min(b, lo[d]);
      t = std::max(t, hi[d]);
    }
    p.bottom[c] = b - r - kRasterSlack;
    p.top[c] = t + r + kRasterSlack;
    y_min = std::min(y_min, p.bottom[c]);
  }
  // A chart has at least one corner, so some column is not empty.
  p.height = -inf;
  for (int c = 0; c < n; ++c) {
    p.bottom[c] -= y_min;
    p.top[c] -= y_min;
    p.height = std::max(p.height, p.top[c]);
  }
  p.shift = -y_min;
}

struct Placement {
  int x = 0;       ///< first texel column
  double y = 0.0;  ///< bottom of the profile, in texels
  int orientation = 0;
  double shift = 0.0;  ///< the profile's shift
};

/// Packs the charts (in a given order) at f texels per density unit into a W x W square of
/// texel columns, each chart at its lowest-top position over the orientations tried (ties:
/// smaller x, then the earlier orientation). False as soon as one chart does not fit.
class Packer {
 public:
  /// `holes`: outlines may drop into the holes under earlier footprints (horizon); otherwise
  /// every footprint rests on the ones below (skyline, and horizon above hole_charts charts).
  /// `hole_budget`: once the hole search has visited this many column intervals since
  /// reset_visits() (the packings of one scale share it), the remaining charts rest on the ones
  /// below. `max_frames`: the most frames any chart has.
  Packer(const std::vector<Chart>& charts, int columns, double r, int orientations, bool rectangles,
         bool holes, double hole_budget, std::size_t max_frames)
      : charts_(charts),
        columns_(columns),
        r_(r),
        orientations_(rectangles ? std::min(orientations, 2) : orientations),
        rectangles_(rectangles),
        search_holes_(holes && !rectangles),
        hole_budget_(hole_budget),
        dead_(2.0 * r + kRasterSlack),
        profiles_(4 * max_frames) {}

  /// `frames`: each chart tries at most this many of its frames.
  bool run(double f, const std::vector<int>& order, std::size_t frames,
           std::vector<Placement>& placements) {
    placements.assign(charts_.size(), Placement{});
    holes_ = search_holes_;
    if (!holes_)
      horizon_.assign(static_cast<std::size_t>(columns_), 0.0);
    else
      occupied_.assign(static_cast<std::size_t>(columns_), {});
    widest_gap_.assign(static_cast<std::size_t>(columns_), 0.0);
    const double limit = static_cast<double>(columns_);
    for (int index : order) {
      const Chart& chart = charts_[index];
      double best_top = limit;
      int best_x = -1, best_o = -1;
      double best_y = 0.0;
      const int n_orientations = 4 * static_cast<int>(std::min(frames, chart.frames.size()));
      for (int o = 0; o < n_orientations; ++o) {
        if (o % 4 >= orientations_) continue;
        // Wider than the square (make_profile's column count would exceed columns_): skipped
        // before the profile is made, since at a scale far too large that count would not even
        // fit an int.
        const double wo = chart.width(o);
        if (!(f * wo + 2.0 * r_ <= limit)) continue;
        Profile& p = profiles_[o];
        make_profile(chart, o, f, r_, rectangles_, p, lo_, hi_);
        if (p.columns > columns_ || !(p.height < best_top)) continue;
        int hint = 0;  // the horizon column that ruled the last position out
        for (int x = 0; x + p.columns <= columns_; ++x) {
          if (!(p.height < best_top)) break;  // y >= 0: nothing left can end lower
          const double y =
              holes_ ? in_free_space(p, x, best_top, hint) : on_horizon(p, x, best_top, hint);
          if (!(y + p.height < best_top)) continue;
          best_top = y + p.height;
          best_x = x;
          best_y = y;
          best_o = o;
        }
      }
      if (best_x < 0) return false;
      const Profile& p = profiles_[best_o];  // one slot per orientation: still intact
      for (int i = 0; i < p.columns; ++i) {
        if (!holes_) {
          double& h = horizon_[best_x + i];
          if (p.bottom[i] <= p.top[i]) h = std::max(h, best_y + p.top[i]);
        } else if (p.bottom[i] <= p.top[i]) {
          Intervals& column = occupied_[best_x + i];
          occupy(column, best_y + p.bottom[i], best_y + p.top[i], dead_);
          double widest = column.front().first;  // the hole under the lowest interval
          for (std::size_t j = 1; j < column.size(); ++j)
            widest = std::max(widest, column[j].first - column[j - 1].second);
          widest_gap_[best_x + i] = widest;
        }
      }
      placements[index] = Placement{best_x, best_y, best_o, p.shift};
      if (holes_ && static_cast<double>(visits_) > hole_budget_) {
        // Over the budget: from here on every outline rests on the columns' tops.
        horizon_.resize(occupied_.size());
        for (std::size_t c = 0; c < occupied_.size(); ++c)
          horizon_[c] = occupied_[c].empty() ? 0.0 : occupied_[c].back().second;
        holes_ = false;
      }
    }
    return true;
  }
  /// Starts a new hole budget (per scale: its orders share one).
  void reset_visits() { visits_ = 0; }

 private:
  using Intervals = std::vector<std::pair<double, double>>;  ///< sorted, disjoint [lo, hi]

  /// skyline: the lowest y at which the profile, at column x, rests on the horizon (everything
  /// under the horizon counts as full); +inf once it cannot end below best_top.
  double on_horizon(const Profile& p, int x, double best_top, int& hint) const {
    const double inf = std::numeric_limits<double>::infinity();
    const double* h = horizon_.data() + x;
    const double* bottom = p.bottom.data();
    // A peak of the horizon usually stays under the chart as it slides: test it first.
    if (hint >= x && hint < x + p.columns && h[hint - x] - bottom[hint - x] + p.height >= best_top)
      return inf;
    double y = 0.0;
    for (int i = 0; i < p.columns; ++i) {
      const double need = h[i] - bottom[i];
      if (need > y) {
        y = need;
        if (y + p.height >= best_top) {
          hint = x + i;
          return inf;
        }
      }
    }
    return y;
  }

  /// horizon: the lowest y at which the profile, at column x, overlaps no placed footprint, so
  /// small charts also drop into the holes left under and between earlier ones; +inf once it
  /// cannot end below best_top. A conflict lifts y to the column's first gap above y that holds
  /// the footprint, and the columns are rescanned (from the one that lifted last) until a whole
  /// pass is clear.
  double in_free_space(const Profile& p, int x, double best_top, int& hint) const {
    const double inf = std::numeric_limits<double>::infinity();
    const int n = p.columns;
    double y = 0.0;
    int i = std::clamp(hint - x, 0, n - 1);
    for (int clear = 0; clear < n; i = i + 1 == n ? 0 : i + 1) {
      const double b = p.bottom[i], t = p.top[i];
      if (!(b <= t)) {
        ++clear;
        continue;
      }
      const Intervals& column = occupied_[x + i];
      ++visits_;
      const double before = y;
      if (t - b > widest_gap_[x + i]) {
        // No hole of this column holds the footprint: it goes above the column's top.
        if (!column.empty()) y = std::max(y, column.back().second - b);
      } else {
        // The first interval ending above the footprint's bottom (ends are sorted too), then up
        // through the intervals to the first gap that holds the footprint.
        auto it = std::upper_bound(
            column.begin(), column.end(), y + b,
            [](double value, const std::pair<double, double>& iv) { return value < iv.second; });
        for (; it != column.end() && it->first < y + t; ++it) {
          y = std::max(y, it->second - b);
          ++visits_;
        }
      }
      if (y > before) {
        // (Lifting to an interval's end can round to no lift at all: that column then just
        // touches the interval, which is allowed, and counts as clear.)
        clear = 1;
        if (y + p.height >= best_top) {
          hint = x + i;
          return inf;
        }
      } else {
        ++clear;
      }
    }
    return y;
  }

  /// Adds [lo, hi] to a column, merging it with the intervals it overlaps or touches, and with
  /// those it leaves a hole of less than `dead` to (and with the bottom, likewise): no footprint
  /// fits in such a hole, and a column of fewer intervals is searched faster.
  static void occupy(Intervals& column, double lo, double hi, double dead) {
    if (lo < dead) lo = 0.0;
    auto first = std::lower_bound(column.begin(), column.end(), lo,
                                  [dead](const std::pair<double, double>& iv, double value) {
                                    return iv.second + dead <= value;
                                  });
    auto last = first;
    while (last != column.end() && last->first < hi + dead) {
      lo = std::min(lo, last->first);
      hi = std::max(hi, last->second);
      ++last;
    }
    first = column.erase(first, last);
    column.insert(first, {lo, hi});
  }

 private:
  const std::vector<Chart>& charts_;
  int columns_;
  double r_;
  int orientations_;
  bool rectangles_;
  bool search_holes_;   ///< each packing starts searching the holes (horizon up to hole_charts)
  bool holes_ = false;  ///< this packing still searches them
  double hole_budget_;
  mutable std::size_t visits_ = 0;  ///< column intervals the hole search visited this scale
  std::vector<double> horizon_, lo_, hi_;
  std::vector<Intervals> occupied_;
  std::vector<double> widest_gap_;  ///< per column: the tallest hole under its top
  /// Holes lower than this are filled: every footprint column is taller (the padding 2r, and
  /// make_profile's slack on both sides).
  double dead_;
  std::vector<Profile> profiles_;  ///< one per orientation
};

}  // namespace

const char* to_string(PackMethod method) {
  switch (method) {
    case PackMethod::grid:
      return "grid";
    case PackMethod::skyline:
      return "skyline";
    case PackMethod::horizon:
      return "horizon";
  }
  return "unknown";
}

PackMethod parse_pack_method(const std::string& name) {
  for (PackMethod m : {PackMethod::grid, PackMethod::skyline, PackMethod::horizon})
    if (name == to_string(m)) return m;
  throw Error(ErrorCode::invalid_option,
              "unknown pack method '" + name + "' (expected grid, skyline or horizon)");
}

namespace {

/// pack(), and with at_least > 0 (skyline / horizon) pack_at_least(): false, with the UVs
/// untouched, when no order packs that scale.
bool pack_charts(Mesh& mesh, const PackOptions& options, double at_least, PackResult& out) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;

  if (options.method == PackMethod::grid) {
    out = pack_grid(mesh, options);
    out.method = PackMethod::grid;
    return true;
  }
  if (options.method != PackMethod::skyline && options.method != PackMethod::horizon)
    throw Error(ErrorCode::invalid_option, "unknown pack method");
  if (options.resolution < 1 || options.resolution > kMaxResolution)
    throw Error(ErrorCode::invalid_option, "pack resolution must be in 1.." +
                                               std::to_string(kMaxResolution) + " texels, got " +
                                               std::to_string(options.resolution));
  if (!(options.padding >= 0.0 && options.padding < options.resolution))
    throw Error(ErrorCode::invalid_option, "pack padding must be in [0, resolution) texels, got " +
                                               std::to_string(options.padding));
  if (options.orientations != 1 && options.orientations != 2 && options.orientations != 4)
    throw Error(ErrorCode::invalid_option,
                "pack orientations must be 1, 2 or 4, got " + std::to_string(options.orientations));
  if (options.angles < 1 || options.angles > 90)
    throw Error(ErrorCode::invalid_option,
                "pack angles must be in 1..90, got " + std::to_string(options.angles));
  if (options.threads < 0)
    throw Error(ErrorCode::invalid_option,
                "pack threads must be >= 0, got " + std::to_string(options.threads));
  if (options.hole_charts < 0)
    throw Error(ErrorCode::invalid_option,
                "pack hole_charts must be >= 0, got " + std::to_string(options.hole_charts));
  if (!(options.hole_work >= 0.0))
    throw Error(ErrorCode::invalid_option,
                "pack hole_work must be >= 0, got " + std::to_string(options.hole_work));

  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const FacesByRegion groups = group_faces_by_region(mesh, region);
  const int k = groups.regions();

  PackResult result;
  result.method = options.method;
  result.charts = static_cast<std::size_t>(k);
  if (k == 0) {
    out = result;
    return true;
  }

  std::vector<Chart> charts;
  charts.reserve(static_cast<std::size_t>(k));
  {
    std::vector<Vec2> points, hull;
    for (int c = 0; c < k; ++c)
      charts.push_back(make_chart(mesh, region, uv, c, groups.faces.data() + groups.start[c],
                                  groups.start[c + 1] - groups.start[c], points, hull));
  }

  // Placement orders, largest first by one key each (ties: rectangle area, then longer side,
  // then chart id): rectangle area, longer side, shorter side, chart area. A greedy packing
  // depends on its order, and which order packs tightest depends on the charts' mix of sizes
  // and shapes; a scale fits when one of them packs. Orders equal to an earlier one are dropped,
  // and above kMaxOrderedCharts charts only the first is used.
  std::vector<std::vector<int>> orders;
  {
    std::vector<int> base(static_cast<std::size_t>(k));
    std::iota(base.begin(), base.end(), 0);
    std::sort(base.begin(), base.end(), [&](int a, int b) {
      const Chart &x = charts[a], &y = charts[b];
      const double ax = x.w * x.h, ay = y.w * y.h;
      if (ax != ay) return ax > ay;
      const double sx = std::max(x.w, x.h), sy = std::max(y.w, y.h);
      if (sx != sy) return sx > sy;
      return a < b;
    });
    orders.push_back(base);
    double (*const keys[])(const Chart&) = {[](const Chart& c) { return std::max(c.w, c.h); },
                                            [](const Chart& c) { return std::min(c.w, c.h); },
                                            [](const Chart& c) { return c.area; }};
    if (k <= kMaxOrderedCharts)
      for (auto key : keys) {
        std::vector<int> order = base;  // stable: ties keep the base order
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return key(charts[a]) > key(charts[b]); });
        if (std::find(orders.begin(), orders.end(), order) == orders.end()) orders.push_back(order);
      }
  }

  // Scale bounds: the charts' area cannot exceed the square's, and the largest chart's shorter
  // side must fit between the paddings.
  // The packers work on texel columns; above kMaxColumns a column spans several texels (the
  // outlines are rounded out to whole columns, so the padding still holds).
  const int columns = std::min(options.resolution, kMaxColumns);
  const double r = 0.5 * options.padding * columns / options.resolution;
  double total_area = 0.0;
  for (const Chart& c : charts) total_area += c.area;
  // Further rotations only for the charts long enough next to the atlas to set its scale.
  std::size_t max_frames = 1;
  for (Chart& c : charts) {
    if (std::max(c.w, c.h) >= kLongChart * std::sqrt(total_area)) add_frames(c, options.angles);
    max_frames = std::max(max_frames, c.frames.size());
  }
  double widest = 0.0, longest = 0.0;
  for (const Chart& c : charts) {
    double narrowest = std::min(c.w, c.h);  // over the frames the chart may be placed in
    for (const Frame& fr : c.frames) narrowest = std::min(narrowest, std::min(fr.w, fr.h));
    widest = std::max(widest, narrowest);
    longest = std::max(longest, std::max(c.w, c.h));
  }
  const double free_side = 1.0 - 2.0 * r / columns;
  double upper = std::numeric_limits<double>::infinity();
  if (total_area > 0.0) upper = 1.0 / std::sqrt(total_area);
  if (widest > 0.0) upper = std::min(upper, free_side / widest);
  if (!std::isfinite(upper)) upper = longest > 0.0 ? free_side / longest : 1.0;

  // A scale fits when one of the orders packs. The search below is sequential; with two
  // threads, each packing runs next to the one the search will likely try next (a
  // speculation: it is used only if that scale is the next one asked for), so the same scales
  // are tried and the result is the same for every thread count.
  const int threads = detail::thread_count(options.threads, 2);
  std::vector<Packer> packers(
      static_cast<std::size_t>(threads),
      Packer(charts, columns, r, options.orientations, options.method == PackMethod::skyline,
             k <= options.hole_charts,
             options.hole_work * static_cast<double>(columns) * static_cast<double>(columns),
             max_frames));
  struct Trial {
    double scale = -1.0;  ///< < 0: none
    bool fit = false;
    std::vector<Placement> placements;
  };
  auto evaluate = [&](Packer& packer, Trial& t, double scale) {
    t.scale = scale;
    t.fit = false;
    packer.reset_visits();
    for (const std::vector<int>& order : orders)
      if (packer.run(scale * columns, order, 1, t.placements)) {
        t.fit = true;
        return;
      }
    // Then the long charts' further rotations: a superset of choices, but a greedy packing may
    // end worse with it, so it never replaces a fit. In every order up to kRotatedOrderCharts
    // charts, else in the first only.
    if (max_frames > 1)
      for (std::size_t i = 0; i < (k <= kRotatedOrderCharts ? orders.size() : 1); ++i)
        if (packer.run(scale * columns, orders[i], max_frames, t.placements)) {
          t.fit = true;
          return;
        }
  };
  Trial now, ahead;  // ahead: the speculative packing, for the next fits() call
  std::vector<Placement> best;
  double best_scale = 0.0;
  // Whether `scale` fits; `next` is the scale the search will likely try next (< 0: none):
  // while nothing fits, the next smaller one; in the bisection, the one above if this fits.
  auto fits = [&](double scale, double next) {
    ++result.attempts;
    if (ahead.scale == scale) {
      std::swap(now, ahead);
      ahead.scale = -1.0;
    } else if (threads > 1 && next > 0.0) {
      std::exception_ptr error[2];  // the current scale's first, as one thread would throw it
#pragma omp parallel for num_threads(2) schedule(static, 1)
      for (int i = 0; i < 2; ++i) {
        try {
          evaluate(packers[i], i == 0 ? now : ahead, i == 0 ? scale : next);
        } catch (...) {
          error[i] = std::current_exception();
        }
      }
      for (const std::exception_ptr& e : error)
        if (e) std::rethrow_exception(e);
    } else {
      evaluate(packers[0], now, scale);
      ahead.scale = -1.0;
    }
    if (now.fit) {
      best.swap(now.placements);
      best_scale = scale;
    }
    return now.fit;
  };
  // Bisection of a bracket [lo fits, hi does not] down to kScaleTolerance.
  auto bisect = [&](double lo, double hi) {
    while (hi > lo * (1.0 + kScaleTolerance) && result.attempts < kMaxAttempts) {
      const double mid = std::sqrt(lo * hi);
      const bool last =
          !(hi > mid * (1.0 + kScaleTolerance)) || result.attempts + 1 >= kMaxAttempts;
      if (fits(mid, last ? -1.0 : std::sqrt(mid * hi)))
        lo = mid;
      else
        hi = mid;
    }
  };
  if (at_least > 0.0) {
    // The required scale first: if it does not fit, nothing is written. Then the largest
    // scale the search finds above it.
    const bool above = at_least < upper;
    if (!fits(at_least, above ? upper : -1.0)) return false;
    if (above && !fits(upper, -1.0)) bisect(at_least, upper);
  } else if (!fits(upper, 0.9 * upper)) {
    double hi = upper, lo = 0.9 * upper;
    while (!fits(lo, lo * 0.7)) {
      hi = lo;
      lo *= 0.7;
      if (result.attempts >= kMaxAttempts / 2)
        throw Error(ErrorCode::invalid_option,
                    "pack: " + std::to_string(k) + " charts do not fit a " +
                        std::to_string(options.resolution) + " x " +
                        std::to_string(options.resolution) + " texel square with " +
                        std::to_string(options.padding) +
                        " texels of padding; lower the padding or raise the resolution");
    }
    bisect(lo, hi);
  }
  result.scale = best_scale;

  const double f = best_scale * columns;
  const double inv = 1.0 / columns;
  for (const Chart& chart : charts) {
    const Placement& p = best[chart.id];
    for (int i = 0; i < chart.n_faces; ++i)
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(chart.faces[i]))) {
        const Vec2 q = to_columns(chart, chart.local(uv[h]), p.orientation, f, r);
        Vec2 t((p.x + q[0]) * inv, (p.y + q[1] + p.shift) * inv);
        for (int d = 0; d < 2; ++d) {
          if (!(t[d] >= -kClampSlack && t[d] <= 1.0 + kClampSlack))
            throw Error(ErrorCode::internal, "pack: chart " + std::to_string(chart.id) +
                                                 " has a UV outside the unit square");
          t[d] = std::clamp(t[d], 0.0, 1.0);
        }
        uv[h] = t;
      }
  }

  double area = 0.0;
  for (FaceHandle f_h : mesh.faces()) {
    const HalfedgeHandle h0 = mesh.halfedge_handle(f_h);
    const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
    const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
    area += 0.5 * std::abs(cross(uv[h0], uv[h1], uv[h2]));
  }
  result.utilization = area;
  out = result;
  return true;
}

}  // namespace

PackResult pack(Mesh& mesh, const PackOptions& options) {
  PackResult result;
  pack_charts(mesh, options, 0.0, result);
  return result;
}

bool pack_at_least(Mesh& mesh, const PackOptions& options, double scale, PackResult& result) {
  if (options.method == PackMethod::grid)
    throw Error(ErrorCode::invalid_option, "pack_at_least: the grid packing has no common scale");
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw Error(ErrorCode::invalid_option, "pack_at_least: the scale must be positive and finite");
  return pack_charts(mesh, options, scale, result);
}

}  // namespace diskify
