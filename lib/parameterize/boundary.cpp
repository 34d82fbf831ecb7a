/// \file boundary.cpp
/// The fixed boundaries of tutte, mvc and harmonic: circle, square, and the ellipse and rounded
/// curves fitted to the chart's length and width.

#include "methods.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace diskify::param {

/// Arc length of every boundary vertex from vertex 0 (arc[nb] = total): boundary edges shorter
/// than kBoundaryEdgeFloor x the mean are lengthened to it; a loop of length 0 gets unit edges.
void boundary_arcs(const Chart& c, std::vector<double>& arc) {
  const std::size_t nb = c.boundary_length.size();
  double total = 0.0;
  for (double l : c.boundary_length) total += l;
  if (!std::isfinite(total))
    throw Error(ErrorCode::solver, "region " + std::to_string(c.region) +
                                       ": non-finite boundary length (bad coordinates)");
  const double floor = total > 0.0 ? kBoundaryEdgeFloor * total / static_cast<double>(nb) : 0.0;
  arc.resize(nb + 1);
  arc[0] = 0.0;
  for (std::size_t i = 0; i < nb; ++i) {
    const double l = total > 0.0 ? std::max(c.boundary_length[i], floor) : 1.0;
    arc[i + 1] = arc[i] + l;
  }
}

namespace {

/// Point at perimeter parameter s in [0, 4] of [0,1]^2, counter-clockwise from (0,0); the
/// coordinate that is constant along a side is exactly 0 or 1.
Vec2 square_point(double s) {
  const int side = std::min(3, std::max(0, static_cast<int>(std::floor(s))));
  const double f = s - side;
  switch (side) {
    case 0:
      return Vec2(f, 0.0);
    case 1:
      return Vec2(1.0, f);
    case 2:
      return Vec2(1.0 - f, 1.0);
    default:
      return Vec2(0.0, 1.0 - f);
  }
}

/// Shortest edge-path lengths over the chart's edges from the `sources` (Dijkstra), into
/// ws.distance, with each vertex's predecessor in ws.predecessor (-1 at sources and unreached).
void edge_path_distances(const Chart& c, const std::vector<int>& sources, Workspace& ws) {
  const int n = c.n();
  if (ws.adjacency_start.size() != static_cast<std::size_t>(n) + 1 ||
      ws.adjacency_chart != c.region) {
    // Both directions of every triangle edge (an interior edge twice: harmless for Dijkstra).
    ws.adjacency_chart = c.region;
    ws.adjacency_start.assign(static_cast<std::size_t>(n) + 1, 0);
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) ws.adjacency_start[t[k] + 1] += 2;
    for (int v = 0; v < n; ++v) ws.adjacency_start[v + 1] += ws.adjacency_start[v];
    ws.adjacency.resize(static_cast<std::size_t>(ws.adjacency_start[n]));
    ws.var.assign(ws.adjacency_start.begin(), ws.adjacency_start.end() - 1);
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        ws.adjacency[ws.var[a]++] = b;
        ws.adjacency[ws.var[b]++] = a;
      }
  }
  ws.distance.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  ws.predecessor.assign(static_cast<std::size_t>(n), -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int s : sources) {
    ws.distance[s] = 0.0;
    queue.emplace(0.0, s);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > ws.distance[v]) continue;
    for (int e = ws.adjacency_start[v]; e < ws.adjacency_start[v + 1]; ++e) {
      const int w = ws.adjacency[e];
      const double nd = d + (c.points[w] - c.points[v]).norm();
      if (nd < ws.distance[w]) {
        ws.distance[w] = nd;
        ws.predecessor[w] = v;
        queue.emplace(nd, w);
      }
    }
  }
}

/// The vertex (boundary vertices only if `boundary_only`) farthest from the last sources of
/// edge_path_distances (ties: the first); -1 if none is reached at a positive distance.
int farthest_vertex(const Chart& c, const Workspace& ws, bool boundary_only) {
  int best = -1;
  const int end = boundary_only ? c.nb : c.n();
  for (int i = 0; i < end; ++i)
    if (std::isfinite(ws.distance[i]) && ws.distance[i] > 0.0 &&
        (best < 0 || ws.distance[i] > ws.distance[best]))
      best = i;
  return best;
}

/// Point at polar angle t of the rounded boundary's unit curve x^4 + y^4 + e (x^2 + y^2) = 1 + e
/// (e = kRoundedEpsilon): on the ray, u = r^2 solves g u^2 + e u = 1 + e with g = cos^4 + sin^4
/// in [1/2, 1], a quadratic with one positive root (written without cancellation).
Vec2 rounded_point(double t) {
  const double ct = std::cos(t), st = std::sin(t);
  const double g = ct * ct * ct * ct + st * st * st * st;
  const double e = kRoundedEpsilon;
  const double u = 2.0 * (1.0 + e) / (e + std::sqrt(e * e + 4.0 * g * (1.0 + e)));
  const double r = std::sqrt(u);
  return Vec2(r * ct, r * st);
}

/// Ellipse and rounded boundaries. The chart's length d: the longest of the edge paths between
/// boundary vertices that two sweeps find (from boundary vertex 0 to the farthest boundary
/// vertex A, from A to the farthest B); its width w: the largest edge-path distance of any
/// vertex from that A-B path. Aspect a / b = (d / 2) / w, clamped to [1, kMaxEllipseAspect]
/// (both are edge-path lengths, so the zigzag of mesh paths cancels out: a round disk gets ~1,
/// a 6:1 strip ~6). The curve, x in [-1, 1] and y in [-b, b]: the ellipse x^2 + (y / b)^2 = 1,
/// or the rounded curve (rounded_point) with y scaled by b. A goes to (1, 0) and B to (-1, 0);
/// the two boundary arcs between them go onto the two halves of the curve by arc length (each
/// its own). Both curves are strictly convex (positive curvature everywhere, which a stretch
/// keeps): no three boundary points are collinear, so no triangle collapses. Returns false (the
/// caller uses the circle) when the chart has no extent.
bool place_oval(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  const int nb = c.nb;
  if (nb < 3) return false;
  std::vector<int>& sources = ws.sources;
  sources.assign(1, 0);
  edge_path_distances(c, sources, ws);
  const int a_end = farthest_vertex(c, ws, true);
  if (a_end < 0) return false;
  sources.assign(1, a_end);
  edge_path_distances(c, sources, ws);
  const int b_end = farthest_vertex(c, ws, true);
  if (b_end < 0 || b_end == a_end) return false;
  const double length = ws.distance[b_end];
  sources.clear();
  for (int v = b_end; v >= 0; v = ws.predecessor[v]) sources.push_back(v);
  edge_path_distances(c, sources, ws);
  const int wide = farthest_vertex(c, ws, false);
  const double width = wide < 0 ? 0.0 : ws.distance[wide];
  if (!(length > 0.0) || !std::isfinite(length)) return false;
  const double aspect =
      width > 0.0 ? std::clamp(0.5 * length / width, 1.0, kMaxEllipseAspect) : kMaxEllipseAspect;
  const double b = 1.0 / aspect;
  const bool rounded = shape == BoundaryShape::rounded;
  auto curve = [&](double t) {  // t in [0, pi]: the upper half, from (1, 0) to (-1, 0)
    const Vec2 p = rounded ? rounded_point(t) : Vec2(std::cos(t), std::sin(t));
    return Vec2(p[0], b * p[1]);
  };

  // Chord lengths of the upper half, angle 0 .. pi, at kEllipseSamples steps.
  std::vector<double>& table = ws.distance;  // free again
  table.assign(static_cast<std::size_t>(kEllipseSamples) + 1, 0.0);
  const double step = kPi / kEllipseSamples;
  Vec2 previous = curve(0.0);
  for (int j = 1; j <= kEllipseSamples; ++j) {
    const Vec2 next = curve(j * step);
    table[j] = table[j - 1] + (next - previous).norm();
    previous = next;
  }
  auto half_point = [&](double fraction) {  // fraction of the half's length, in [0, 1]
    const double target = fraction * table[kEllipseSamples];
    const auto it = std::upper_bound(table.begin() + 1, table.end(), target);
    const int j = std::min(kEllipseSamples, static_cast<int>(it - table.begin()));
    const double span = table[j] - table[j - 1];
    const double w = span > 0.0 ? std::clamp((target - table[j - 1]) / span, 0.0, 1.0) : 0.0;
    return curve((j - 1 + w) * step);
  };

  boundary_arcs(c, ws.arc);
  const std::vector<double>& arc = ws.arc;
  const double total = arc[nb];
  auto along = [&](int i) {  // arc length from A, forward along the loop
    const double d = arc[i] - arc[a_end];
    return d >= 0.0 ? d : d + total;
  };
  const double upper = along(b_end);
  for (int i = 0; i < nb; ++i) {
    const double t = along(i);
    uv[i] = i == a_end   ? Vec2(1.0, 0.0)
            : t <= upper ? half_point(t / upper)
                         : -half_point((t - upper) / (total - upper));
  }
  return true;
}

}  // namespace

/// Writes uv[0..nb) for the boundary loop: on the unit circle by arc length, or on the perimeter
/// of [0,1]^2 with corners at the boundary vertices closest to the arc-length quarters (the first
/// boundary vertex at (0,0); with 3 boundary vertices, 3 corners) and arc length in between.
void place_boundary(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  const int nb = c.nb;
  boundary_arcs(c, ws.arc);
  const std::vector<double>& arc = ws.arc;
  const double total = arc[nb];
  if ((shape == BoundaryShape::ellipse || shape == BoundaryShape::rounded) &&
      place_oval(c, shape, ws, uv))
    return;
  if (shape != BoundaryShape::square) {
    for (int i = 0; i < nb; ++i) {
      const double angle = kTwoPi * (arc[i] / total);
      uv[i] = Vec2(std::cos(angle), std::sin(angle));
    }
    return;
  }
  // Square: corner q (0 <= q < m) is boundary vertex corner[q], at perimeter parameter q.
  const int m = std::min(nb, 4);
  int corner[5] = {0, 0, 0, 0, nb};
  for (int q = 1; q < m; ++q) {
    const double target = 0.25 * q * total;
    const int lo = corner[q - 1] + 1, hi = nb - (m - q);  // keep room for the later corners
    int best = lo;
    for (int i = lo + 1; i <= hi; ++i)
      if (std::abs(arc[i] - target) < std::abs(arc[best] - target)) best = i;
    corner[q] = best;
  }
  corner[m] = nb;
  for (int q = 0; q < m; ++q) {
    const double s0 = q, s1 = q + 1 < m ? q + 1 : 4;
    const double a0 = arc[corner[q]], a1 = arc[corner[q + 1]];
    uv[corner[q]] = square_point(s0);
    for (int i = corner[q] + 1; i < corner[q + 1]; ++i)
      uv[i] = square_point(s0 + (s1 - s0) * (arc[i] - a0) / (a1 - a0));
  }
}

}  // namespace diskify::param
