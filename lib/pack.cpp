/// \file pack.cpp
/// The paper's grid packing (section 4.3): one square cell per chart, best of `rotations` angles.

#include "diskify/pack.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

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

/// Faces of region r are faces[start[r] .. start[r + 1]).
struct FacesByRegion {
  std::vector<int> start;
  std::vector<int> faces;
  int regions() const { return static_cast<int>(start.size()) - 1; }
};

/// Counting sort of the faces by region id. Ids must be 0..k-1 with every id used.
FacesByRegion group_faces_by_region(const Mesh& mesh, const OpenMesh::FProp<int>& region) {
  const int nf = static_cast<int>(mesh.n_faces());
  int max_id = -1;
  for (int f = 0; f < nf; ++f) {
    const int r = region[OpenMesh::FaceHandle(f)];
    if (r < 0)
      throw Error(ErrorCode::invalid_input,
                  "face " + std::to_string(f) + " has no region (id " + std::to_string(r) + ")");
    if (r >= nf)
      throw Error(ErrorCode::invalid_input, "region id " + std::to_string(r) + " of face " +
                                                std::to_string(f) +
                                                " is not below the face count " +
                                                std::to_string(nf) + " (ids must be 0..k-1)");
    if (r > max_id) max_id = r;
  }
  FacesByRegion g;
  g.start.assign(static_cast<std::size_t>(max_id) + 2, 0);
  for (int f = 0; f < nf; ++f) ++g.start[region[OpenMesh::FaceHandle(f)] + 1];
  for (int r = 0; r <= max_id; ++r) {
    if (g.start[r + 1] == 0)
      throw Error(ErrorCode::invalid_input, "region id " + std::to_string(r) +
                                                " has no faces (ids must be 0..k-1, all used)");
    g.start[r + 1] += g.start[r];
  }
  g.faces.resize(static_cast<std::size_t>(nf));
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int f = 0; f < nf; ++f) g.faces[fill[region[OpenMesh::FaceHandle(f)]]++] = f;
  return g;
}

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

}  // namespace diskify
