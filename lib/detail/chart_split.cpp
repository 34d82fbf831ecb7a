// Splitting one chart in two along its boundary (see chart_split.hpp).

#include "detail/chart_split.hpp"

#include <cstddef>

namespace diskify::detail {

/// Splits chart r in two along its boundary: the boundary loop is cut into two arcs of equal
/// length at the boundary point nearest (in the dual graph) to the chart's most squeezed face
/// and at the point opposite, and every face goes to the arc it is nearer to. Each side is
/// connected and reaches the boundary, so both are disks unless they touch at a vertex (refine
/// repairs that), and the line between them starts at the boundary next to the squeezed part
/// and runs into it, lengthwise through a protrusion. Faces of the second side get
/// `new_label` in `labels`. Returns false (labels untouched) when the chart cannot be split
/// so (fewer than two boundary edges, or one side empty).
bool split_along_boundary(Mesh& mesh, const OpenMesh::FProp<int>& region, int r,
                          const std::vector<int>& faces, int worst, int new_label,
                          ChartDijkstra& dijkstra, std::vector<int>& labels) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  auto in_chart = [&](int f) { return region[FaceHandle(f)] == r; };
  auto inside = [&](HalfedgeHandle h) {
    const FaceHandle g = mesh.face_handle(h);
    return g.is_valid() && region[g] == r;
  };
  // The boundary loop through the chart's halfedges whose opposite is outside it.
  std::vector<std::pair<int, int>> sources;
  sources.emplace_back(worst, 0);
  dijkstra.run(sources, in_chart);
  HalfedgeHandle start;  // the lowest-index boundary halfedge of a reached face
  for (int f : faces) {
    if (!dijkstra.reached(f)) continue;
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f)))
      if (!inside(mesh.opposite_halfedge_handle(h)) && (!start.is_valid() || h.idx() < start.idx()))
        start = h;
  }
  if (!start.is_valid()) return false;
  std::vector<HalfedgeHandle> loop;
  const std::size_t limit = mesh.n_halfedges();
  HalfedgeHandle h = start;
  do {
    loop.push_back(h);
    HalfedgeHandle next = mesh.next_halfedge_handle(h);
    std::size_t steps = 0;
    while (inside(mesh.opposite_halfedge_handle(next)) && ++steps <= limit)
      next = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(next));
    h = next;
  } while (h != start && loop.size() <= limit);
  if (h != start || loop.size() < 2) return false;

  // The loop position nearest to the squeezed face, then arc lengths from there.
  std::size_t p = 0;
  for (std::size_t i = 1; i < loop.size(); ++i)
    if (dijkstra.distance(mesh.face_handle(loop[i]).idx()) <
        dijkstra.distance(mesh.face_handle(loop[p]).idx()))
      p = i;
  double total = 0.0;
  for (HalfedgeHandle b : loop) total += mesh.calc_edge_length(b);
  sources.clear();
  double along = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const HalfedgeHandle b = loop[(p + i) % loop.size()];
    const double length = mesh.calc_edge_length(b);
    sources.emplace_back(mesh.face_handle(b).idx(), along + 0.5 * length < 0.5 * total ? 0 : 1);
    along += length;
  }
  dijkstra.run(sources, in_chart);
  std::size_t second = 0;
  for (int f : faces) {
    if (!dijkstra.reached(f)) return false;
    second += dijkstra.side(f) == 1;
  }
  if (second == 0 || second == faces.size()) return false;
  for (int f : faces)
    if (dijkstra.side(f) == 1) labels[f] = new_label;
  return true;
}

}  // namespace diskify::detail
