#include "diskify/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

namespace diskify {

namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

double triangle_area(const UvMesh& m, const std::array<int, 3>& t) {
  const Vec3 a = m.points[t[0]], b = m.points[t[1]], c = m.points[t[2]];
  return 0.5 * ((b - a) % (c - a)).norm();
}

}  // namespace

double benchmark_cut_length(const UvMesh& m) {
  double area = 0.0;
  for (const auto& t : m.triangles) area += triangle_area(m, t);
  if (!(area > 0.0)) return 0.0;
  std::unordered_map<std::uint64_t, int> edges3d, edges_uv;
  edges3d.reserve(3 * m.triangles.size());
  edges_uv.reserve(3 * m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ++edges3d[edge_key(m.triangles[i][k], m.triangles[i][(k + 1) % 3])];
      ++edges_uv[edge_key(m.uv_triangles[i][k], m.uv_triangles[i][(k + 1) % 3])];
    }
  double length = 0.0;
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[i][k], b = m.triangles[i][(k + 1) % 3];
      if (edges_uv[edge_key(m.uv_triangles[i][k], m.uv_triangles[i][(k + 1) % 3])] != 1) continue;
      if (edges3d[edge_key(a, b)] == 1) continue;  // a boundary of the input itself
      length += (m.points[a] - m.points[b]).norm();
    }
  return 0.5 * length / std::sqrt(area);
}

std::size_t count_charts(const UvMesh& m) {
  const std::size_t n = m.triangles.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t(0));
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> valid(n, 0);
  std::unordered_map<std::uint64_t, std::size_t> first;
  first.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = m.uv_triangles[i];
    valid[i] = t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    if (!valid[i]) continue;
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = first.emplace(edge_key(t[k], t[(k + 1) % 3]), i);
      if (!inserted) parent[find(i)] = find(it->second);
    }
  }
  std::size_t charts = 0;
  for (std::size_t i = 0; i < n; ++i) charts += valid[i] && find(i) == i ? 1 : 0;
  return charts;
}

}  // namespace diskify
