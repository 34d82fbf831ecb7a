#pragma once
// Shared by squeeze.cpp (the slits of diskify-cut's squeezed disks) and cone_cuts.cpp (the
// branches to the cones): the shortest edge path from a vertex to the first vertex that ends it.

#include <cstdint>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify::detail {

/// Dijkstra over the mesh's edges (3D lengths) from one vertex, stopped at the first vertex
/// popped for which is_end(v) holds (ties by (distance, vertex index)). The scratch is reused
/// from call to call (stamped, never cleared), and grows with the mesh.
class EdgePathSearch {
 public:
  /// The path's edges from its end back to `start`, and its length; empty (length 0) when no
  /// end is reachable or `start` is an end itself. Every vertex of the path but its end is one
  /// for which is_end is false.
  template <class IsEnd>
  std::vector<OpenMesh::EdgeHandle> run(const Mesh& mesh, OpenMesh::VertexHandle start,
                                        const IsEnd& is_end, double& length) {
    const std::size_t n = mesh.n_vertices();
    if (dist_.size() < n) {
      dist_.resize(n, 0.0);
      pred_.resize(n, -1);
      stamp_.resize(n, 0);
    }
    ++epoch_;
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    stamp_[start.idx()] = epoch_;
    dist_[start.idx()] = 0.0;
    pred_[start.idx()] = -1;
    queue.emplace(0.0, start.idx());
    OpenMesh::VertexHandle end;
    while (!queue.empty()) {
      const auto [d, vi] = queue.top();
      queue.pop();
      if (d > dist_[vi]) continue;
      const OpenMesh::VertexHandle v(vi);
      if (is_end(v)) {
        end = v;
        break;
      }
      for (OpenMesh::HalfedgeHandle h : mesh.voh_range(v)) {
        const OpenMesh::VertexHandle w = mesh.to_vertex_handle(h);
        const double nd = d + mesh.calc_edge_length(h);
        if (stamp_[w.idx()] != epoch_ || nd < dist_[w.idx()]) {
          stamp_[w.idx()] = epoch_;
          dist_[w.idx()] = nd;
          pred_[w.idx()] = mesh.edge_handle(h).idx();
          queue.emplace(nd, w.idx());
        }
      }
    }
    std::vector<OpenMesh::EdgeHandle> path;
    length = 0.0;
    if (!end.is_valid() || end == start) return path;
    length = dist_[end.idx()];
    for (OpenMesh::VertexHandle v = end; v != start;) {
      const OpenMesh::EdgeHandle e(pred_[v.idx()]);
      path.push_back(e);
      const OpenMesh::HalfedgeHandle h = mesh.halfedge_handle(e, 0);
      v = mesh.to_vertex_handle(h) == v ? mesh.from_vertex_handle(h) : mesh.to_vertex_handle(h);
    }
    return path;
  }

 private:
  std::vector<double> dist_;
  std::vector<int> pred_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
};

}  // namespace diskify::detail
