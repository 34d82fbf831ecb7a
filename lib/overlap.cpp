/// \file overlap.cpp
/// Injectivity test of every chart's map (see overlap.hpp): triangle signs, angle sums per
/// vertex, and crossings of the chart's boundary edges found through a uniform grid.

#include "diskify/overlap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "detail/regions.hpp"
#include "detail/segments.hpp"
#include "diskify/error.hpp"

namespace diskify {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
/// Shewchuk's error bound for the 2D orientation determinant of exact double inputs:
/// (3 + 16 eps) eps times the sum of the magnitudes of its two products.
constexpr double kOrientBound = 3.3306690738754716e-16;
/// A boundary vertex whose UV angles sum to more than 2 pi minus this is folded (conservative).
constexpr double kAngleSlack = 1e-9;

/// Sign of orient2d(a, b, c): +1 counter-clockwise, -1 clockwise, 0 if rounding could have
/// decided the sign (collinear or nearly so: treated as touching).
int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double left = (b[0] - a[0]) * (c[1] - a[1]);
  const double right = (b[1] - a[1]) * (c[0] - a[0]);
  const double det = left - right;
  const double bound = kOrientBound * (std::abs(left) + std::abs(right));
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return 0;
}

}  // namespace

namespace detail {
namespace {

/// Closed segments p and q share a point (conservatively: rounding counts as touching).
bool touch(const Segment& p, const Segment& q) {
  if (std::max(p.a[0], p.b[0]) < std::min(q.a[0], q.b[0]) ||
      std::max(q.a[0], q.b[0]) < std::min(p.a[0], p.b[0]) ||
      std::max(p.a[1], p.b[1]) < std::min(q.a[1], q.b[1]) ||
      std::max(q.a[1], q.b[1]) < std::min(p.a[1], p.b[1]))
    return false;
  const int o1 = orientation(p.a, p.b, q.a), o2 = orientation(p.a, p.b, q.b);
  if (o1 * o2 > 0) return false;
  const int o3 = orientation(q.a, q.b, p.a), o4 = orientation(q.a, q.b, p.b);
  return o3 * o4 <= 0;
}

}  // namespace

/// Index of the first pair of non-adjacent boundary segments that touch (its first segment),
/// or -1. Segments go into the cells of a uniform grid (about one cell per segment) that their
/// bounding boxes cover; each cell's segments are tested pairwise.
int first_touching_segment(const std::vector<Segment>& segs, std::vector<int>& cell_start,
                           std::vector<int>& cell_items) {
  const std::size_t m = segs.size();
  if (m < 3) return -1;
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  for (const Segment& s : segs)
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min({lo[d], s.a[d], s.b[d]});
      hi[d] = std::max({hi[d], s.a[d], s.b[d]});
    }
  const int side = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(m))), 1, 2048);
  const double w0 = hi[0] - lo[0], w1 = hi[1] - lo[1];
  auto cell = [&](double x, int d) {
    const double w = d == 0 ? w0 : w1;
    if (!(w > 0.0)) return 0;
    return std::clamp(static_cast<int>((x - lo[d]) / w * side), 0, side - 1);
  };
  auto for_cells = [&](const Segment& s, auto&& fn) {
    const int x0 = cell(std::min(s.a[0], s.b[0]), 0), x1 = cell(std::max(s.a[0], s.b[0]), 0);
    const int y0 = cell(std::min(s.a[1], s.b[1]), 1), y1 = cell(std::max(s.a[1], s.b[1]), 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) fn(y * side + x);
  };
  const std::size_t cells = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  cell_start.assign(cells + 1, 0);
  for (const Segment& s : segs) for_cells(s, [&](int c) { ++cell_start[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  cell_items.resize(static_cast<std::size_t>(cell_start[cells]));
  std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < m; ++i)
    for_cells(segs[i], [&](int c) { cell_items[fill[c]++] = static_cast<int>(i); });
  int found = -1;
  for (std::size_t c = 0; c < cells; ++c)
    for (int x = cell_start[c]; x < cell_start[c + 1]; ++x)
      for (int y = x + 1; y < cell_start[c + 1]; ++y) {
        const Segment &p = segs[cell_items[x]], &q = segs[cell_items[y]];
        if (p.va == q.va || p.va == q.vb || p.vb == q.va || p.vb == q.vb) continue;  // adjacent
        if (touch(p, q)) {
          const int i = std::min(cell_items[x], cell_items[y]);
          if (found < 0 || i < found) found = i;
        }
      }
  return found;
}

}  // namespace detail

const char* to_string(OverlapKind kind) {
  switch (kind) {
    case OverlapKind::flip:
      return "flip";
    case OverlapKind::fold:
      return "fold";
    case OverlapKind::boundary:
      return "boundary";
  }
  return "unknown";
}

std::vector<ChartOverlap> find_chart_overlaps(Mesh& mesh, const std::vector<int>* regions) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
  const int k = groups.regions();
  std::vector<int> all;
  if (!regions) {
    all.resize(static_cast<std::size_t>(k));
    for (int r = 0; r < k; ++r) all[r] = r;
  }
  const std::vector<int>& list = regions ? *regions : all;

  std::vector<double> angle(mesh.n_vertices(), 0.0);
  std::vector<int> stamp(mesh.n_vertices(), -1), boundary_stamp(mesh.n_vertices(), -1),
      angle_face(mesh.n_vertices(), -1);
  std::vector<int> touched, cell_start, cell_items;
  std::vector<detail::Segment> segs;
  std::vector<ChartOverlap> out;
  for (int r : list) {
    if (r < 0 || r >= k)
      throw Error(ErrorCode::invalid_option, "find_chart_overlaps: region " + std::to_string(r) +
                                                 " is not in 0.." + std::to_string(k - 1));
    const int* faces = groups.faces.data() + groups.start[r];
    const int nf = groups.start[r + 1] - groups.start[r];
    ChartOverlap found;
    found.region = r;
    touched.clear();
    segs.clear();
    for (int i = 0; i < nf && found.face < 0; ++i) {
      const FaceHandle f(faces[i]);
      const HalfedgeHandle h0 = mesh.halfedge_handle(f);
      const HalfedgeHandle hs[3] = {h0, mesh.next_halfedge_handle(h0),
                                    mesh.prev_halfedge_handle(h0)};
      const Vec2 p0 = uv[hs[0]], p1 = uv[hs[1]], p2 = uv[hs[2]];
      if ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]) < 0.0) {
        found.kind = OverlapKind::flip;
        found.face = faces[i];
        break;
      }
      for (int c = 0; c < 3; ++c) {
        // Corner at to_vertex(hs[c]); its neighbours are the corners before and after it.
        const Vec2 at = uv[hs[c]], before = uv[hs[(c + 2) % 3]], after = uv[hs[(c + 1) % 3]];
        const Vec2 a = after - at, b = before - at;
        const double corner =
            std::atan2(std::abs(a[0] * b[1] - a[1] * b[0]), a[0] * b[0] + a[1] * b[1]);
        const int v = mesh.to_vertex_handle(hs[c]).idx();
        if (stamp[v] != r) {
          stamp[v] = r;
          angle[v] = 0.0;
          angle_face[v] = faces[i];
          touched.push_back(v);
        }
        angle[v] += corner;
        const HalfedgeHandle out_h = hs[(c + 1) % 3];  // from to_vertex(hs[c])
        const FaceHandle g = mesh.opposite_face_handle(out_h);
        if (!g.is_valid() || region[g] != r) {
          const int from = v, to = mesh.to_vertex_handle(out_h).idx();
          boundary_stamp[from] = r;
          boundary_stamp[to] = r;
          segs.push_back({at, after, from, to, faces[i]});
        }
      }
    }
    if (found.face < 0)
      for (int v : touched) {
        const bool on_boundary = boundary_stamp[v] == r;
        if (on_boundary ? angle[v] > kTwoPi - kAngleSlack : angle[v] > 1.5 * kTwoPi) {
          found.kind = OverlapKind::fold;
          found.face = angle_face[v];
          break;
        }
      }
    if (found.face < 0) {
      const int i = detail::first_touching_segment(segs, cell_start, cell_items);
      if (i >= 0) {
        found.kind = OverlapKind::boundary;
        found.face = segs[i].face;
      }
    }
    if (found.face >= 0) out.push_back(found);
  }
  std::sort(out.begin(), out.end(),
            [](const ChartOverlap& a, const ChartOverlap& b) { return a.region < b.region; });
  return out;
}

}  // namespace diskify
