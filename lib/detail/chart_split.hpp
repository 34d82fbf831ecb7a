#pragma once
// Shared by squeeze.cpp and split_charts.cpp: splitting one chart in two disks-to-be along its
// boundary, from a seed face (the most squeezed, most distorted or overlapping one).

#include <cstdint>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/range/iterator_range.hpp>

#include "diskify/dual_graph.hpp"
#include "diskify/mesh.hpp"

namespace diskify::detail {

/// Dijkstra over the dual graph restricted to the faces with in_chart(face), from the
/// `sources` (face, side) at distance 0 (a face listed twice keeps its first side): every face
/// gets the side of its nearest source (ties: the source popped first, by (distance, face)).
class ChartDijkstra {
 public:
  explicit ChartDijkstra(const DualGraph& dual)
      : dual_(dual),
        dist_(boost::num_vertices(dual.graph), 0.0),
        side_(dist_.size(), -1),
        stamp_(dist_.size(), 0) {}

  template <class InChart>
  void run(const std::vector<std::pair<int, int>>& sources, const InChart& in_chart) {
    ++epoch_;
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (const auto& [face, side] : sources) {
      if (stamp_[face] == epoch_) continue;
      stamp_[face] = epoch_;
      dist_[face] = 0.0;
      side_[face] = side;
      queue.emplace(0.0, face);
    }
    while (!queue.empty()) {
      const auto [d, f] = queue.top();
      queue.pop();
      if (d > dist_[f]) continue;
      for (auto edge : boost::make_iterator_range(
               boost::out_edges(static_cast<std::uint32_t>(f), dual_.graph))) {
        const int t = static_cast<int>(boost::target(edge, dual_.graph));
        if (!in_chart(t)) continue;
        const double nd = d + dual_.weight[edge.idx];
        if (stamp_[t] != epoch_ || nd < dist_[t]) {
          stamp_[t] = epoch_;
          dist_[t] = nd;
          side_[t] = side_[f];
          queue.emplace(nd, t);
        }
      }
    }
  }
  bool reached(int f) const { return stamp_[f] == epoch_; }
  double distance(int f) const { return dist_[f]; }
  int side(int f) const { return side_[f]; }

 private:
  const DualGraph& dual_;
  std::vector<double> dist_;
  std::vector<int> side_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
};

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
                          ChartDijkstra& dijkstra, std::vector<int>& labels);

}  // namespace diskify::detail
