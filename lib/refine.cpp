#include "diskify/refine.hpp"

#include <algorithm>
#include <deque>
#include <utility>

#include "diskify/error.hpp"
#include "diskify/topology.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {

int compact_labels(std::vector<int>& labels) {
  int max_label = -1;
  for (int l : labels) max_label = std::max(max_label, l);
  std::vector<int> remap(std::size_t(max_label + 1), -1);
  int next = 0;
  for (int& l : labels) {
    if (l < 0) throw Error(ErrorCode::internal, "compact_labels: unassigned face");
    if (remap[l] < 0) remap[l] = next++;
    l = remap[l];
  }
  return next;
}

void group_by_label(const std::vector<int>& labels, int k, std::vector<int>& offsets,
                    std::vector<int>& order) {
  offsets.assign(std::size_t(k) + 1, 0);
  for (int l : labels) ++offsets[l + 1];
  for (int r = 0; r < k; ++r) offsets[r + 1] += offsets[r];
  order.resize(labels.size());
  std::vector<int> cursor(offsets.begin(), offsets.end() - 1);
  for (std::size_t f = 0; f < labels.size(); ++f) order[cursor[labels[f]]++] = int(f);
}

RefineResult refine_to_disks(const Mesh& mesh, const DualGraph& dual, std::vector<int>& labels,
                             const RefineOptions& options) {
  if (options.samples < 2)
    throw Error(ErrorCode::invalid_option,
                "refine samples must be at least 2 (got " + std::to_string(options.samples) + ")");
  if (labels.size() != mesh.n_faces())
    throw Error(ErrorCode::internal, "refine_to_disks: one label per face expected");
  RefineResult result;
  const int k = compact_labels(labels);
  result.regions_in = std::size_t(k);
  std::vector<int> offsets, order;
  group_by_label(labels, k, offsets, order);

  struct Work {
    std::vector<int> faces;
    std::size_t depth;
  };
  std::deque<Work> queue;
  for (int r = 0; r < k; ++r)
    queue.push_back(
        {std::vector<int>(order.begin() + offsets[r], order.begin() + offsets[r + 1]), 0});

  FaceSetTopology topo(mesh);
  FpsVoronoi voronoi(dual);
  std::vector<int> cell_of;
  int next_label = 0;
  while (!queue.empty()) {
    Work work = std::move(queue.front());
    queue.pop_front();
    result.max_depth = std::max(result.max_depth, work.depth);
    if (topo.is_disk(work.faces)) {  // Algorithm 1, line 5 (chi = 1, connected, with boundary)
      for (int f : work.faces) labels[f] = next_label;
      ++next_label;
      continue;
    }
    // Lines 8-9: Voronoi FPS of the region with k samples, then recurse on each cell.
    const std::uint64_t seed = options.seed ^ (0xD1B54A32D192ED03ull * (result.splits + 1));
    ++result.splits;
    const VoronoiResult vr = voronoi.partition(work.faces, options.samples, seed, cell_of);
    std::vector<std::vector<int>> cells(std::size_t(vr.cells));
    for (std::size_t i = 0; i < work.faces.size(); ++i) cells[cell_of[i]].push_back(work.faces[i]);
    if (vr.cells < 2)
      throw Error(ErrorCode::internal, "refine: a non-disk region could not be split");
    for (auto& c : cells) queue.push_back({std::move(c), work.depth + 1});
  }
  result.regions = std::size_t(compact_labels(labels));
  return result;
}

}  // namespace diskify
