#include "diskify/voronoi.hpp"

#include <boost/range/iterator_range.hpp>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace diskify {

std::uint64_t SplitMix64::below(std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do x = next();
  while (x >= limit);
  return x % n;
}

FpsVoronoi::FpsVoronoi(const DualGraph& dual)
    : dual_(dual),
      dist_(boost::num_vertices(dual.graph), 0.0),
      cell_(boost::num_vertices(dual.graph), -1),
      mark_(boost::num_vertices(dual.graph), 0) {}

VoronoiResult FpsVoronoi::partition(const std::vector<int>& faces, int samples, std::uint64_t seed,
                                    std::vector<int>& cell_of, int first_face) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  VoronoiResult result;
  cell_of.assign(faces.size(), -1);
  if (faces.empty()) return result;
  if (++epoch_ == 0) {
    std::fill(mark_.begin(), mark_.end(), 0u);
    epoch_ = 1;
  }
  const std::uint32_t e = epoch_;
  for (int f : faces) {
    mark_[f] = e;
    dist_[f] = inf;
    cell_[f] = -1;
  }
  const auto& g = dual_.graph;

  // Far queue: (distance, -face) max-heap of every distance ever assigned; an entry is stale
  // once the face's distance dropped below it. Near queue: Dijkstra's min-heap.
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry> far;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> near;
  std::size_t unreached_cursor = 0;  // faces[0..cursor) are known to be reached

  SplitMix64 rng(seed);
  for (int s = 0;; ++s) {
    int pick = -1;
    if (s == 0) {
      pick = first_face >= 0 && static_cast<std::size_t>(first_face) < mark_.size() &&
                     mark_[first_face] == e
                 ? first_face
                 : faces[rng.below(faces.size())];
    } else {
      while (unreached_cursor < faces.size() && dist_[faces[unreached_cursor]] < inf)
        ++unreached_cursor;
      if (unreached_cursor < faces.size()) {
        pick = faces[unreached_cursor];  // an unreached component: infinitely far
      } else {
        if (s >= samples) break;
        while (!far.empty()) {
          const auto [d, neg_f] = far.top();
          const int f = -neg_f;
          // Valid (not stale) and not already a sample (samples sit at distance 0, but zero
          // weights can put other faces there too).
          if (d == dist_[f] && result.samples[cell_[f]] != f) break;
          far.pop();
        }
        if (far.empty()) break;  // every face is a sample
        pick = -far.top().second;
        far.pop();
      }
    }
    // Grow the new cell: Dijkstra from `pick`, expanding only where it gets strictly closer.
    const int cell = int(result.samples.size());
    result.samples.push_back(pick);
    dist_[pick] = 0.0;
    cell_[pick] = cell;
    near.emplace(0.0, pick);
    while (!near.empty()) {
      const auto [d, f] = near.top();
      near.pop();
      if (d > dist_[f]) continue;  // stale
      for (auto edge : boost::make_iterator_range(boost::out_edges(std::uint32_t(f), g))) {
        const int t = int(boost::target(edge, g));
        if (mark_[t] != e) continue;  // outside the face set
        const double nd = d + dual_.weight[edge.idx];
        if (nd < dist_[t]) {
          dist_[t] = nd;
          cell_[t] = cell;
          near.emplace(nd, t);
          far.emplace(nd, -t);
          ++result.relaxations;
        }
      }
    }
  }
  result.cells = int(result.samples.size());
  for (std::size_t i = 0; i < faces.size(); ++i) cell_of[i] = cell_[faces[i]];
  return result;
}

}  // namespace diskify
