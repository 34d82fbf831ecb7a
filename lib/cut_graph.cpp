#include "diskify/cut_graph.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/kruskal_min_spanning_tree.hpp>
#include <cmath>
#include <iterator>
#include <numeric>
#include <tuple>
#include <utility>

#include "diskify/error.hpp"
#include "diskify/merge.hpp"
#include "diskify/topology.hpp"

namespace diskify {

const char* to_string(BoundaryWeight weight) {
  switch (weight) {
    case BoundaryWeight::length:
      return "length";
    case BoundaryWeight::sharpness:
      return "sharpness";
  }
  return "?";
}

BoundaryWeight parse_boundary_weight(const std::string& name) {
  if (name == "length") return BoundaryWeight::length;
  if (name == "sharpness") return BoundaryWeight::sharpness;
  throw Error(ErrorCode::invalid_option,
              "unknown boundary weight '" + name + "' (expected length or sharpness)");
}

namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

/// Removes dangling branches of the cut: repeatedly drops a cut edge whose endpoint has cut
/// degree 1 and lies inside the mesh, in components where `prunable` is set. A closed component
/// keeps at least two cut edges (a sphere must still be opened, and a two-edge slit keeps a
/// boundary of four vertices).
std::size_t prune_cut(const Mesh& mesh, std::vector<char>& cut, const std::vector<int>& component,
                      std::vector<std::size_t>& component_cut_edges,
                      const std::vector<char>& component_closed,
                      const std::vector<char>& prunable) {
  std::vector<int> degree(mesh.n_vertices(), 0);
  for (auto e : mesh.edges())
    if (cut[e.idx()]) {
      const auto h = mesh.halfedge_handle(e, 0);
      ++degree[mesh.from_vertex_handle(h).idx()];
      ++degree[mesh.to_vertex_handle(h).idx()];
    }
  std::vector<int> leaves;
  for (auto v : mesh.vertices())
    if (degree[v.idx()] == 1 && !mesh.is_boundary(v)) leaves.push_back(v.idx());
  std::size_t pruned = 0;
  while (!leaves.empty()) {
    const auto v = OpenMesh::VertexHandle(leaves.back());
    leaves.pop_back();
    if (degree[v.idx()] != 1) continue;
    for (auto h : mesh.voh_range(v)) {
      const auto e = mesh.edge_handle(h);
      if (!cut[e.idx()]) continue;
      const int c = component[mesh.face_handle(h).is_valid() ? mesh.face_handle(h).idx()
                                                             : mesh.opposite_face_handle(h).idx()];
      if (!prunable[c] || (component_closed[c] && component_cut_edges[c] <= 2)) break;
      cut[e.idx()] = 0;
      --component_cut_edges[c];
      ++pruned;
      degree[v.idx()] = 0;
      const auto w = mesh.to_vertex_handle(h);
      if (--degree[w.idx()] == 1 && !mesh.is_boundary(w)) leaves.push_back(w.idx());
      break;
    }
  }
  return pruned;
}

}  // namespace

std::vector<char> short_boundary_components(const Mesh& mesh, const std::vector<int>& component,
                                            std::size_t components, double min_roundness) {
  std::vector<double> perimeter(components, 0.0), area(components, 0.0);
  for (auto f : mesh.faces()) area[component[f.idx()]] += mesh.calc_face_area(f);
  for (auto h : mesh.halfedges())
    if (mesh.is_boundary(h))
      perimeter[component[mesh.opposite_face_handle(h).idx()]] += mesh.calc_edge_length(h);
  std::vector<char> result(components, 0);
  for (std::size_t c = 0; c < components; ++c)
    result[c] = min_roundness > 0.0 && perimeter[c] < min_roundness * std::sqrt(area[c]);
  return result;
}

CutGraphResult compute_cut_graph(const Mesh& mesh, const std::vector<int>& labels,
                                 const CutGraphOptions& options,
                                 const ComponentTopology* components) {
  if (labels.size() != mesh.n_faces())
    throw Error(ErrorCode::internal, "compute_cut_graph: one label per face expected");
  CutGraphResult result;
  int k = 0;
  for (int l : labels) k = std::max(k, l + 1);
  result.regions = std::size_t(k);

  // Lines 2-10: every mesh edge between two regions, sorted by region pair.
  struct BoundaryEdge {
    int a, b, edge;
  };
  std::vector<BoundaryEdge> boundary;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const int ra = labels[mesh.face_handle(h).idx()];
    const int rb = labels[mesh.opposite_face_handle(h).idx()];
    if (ra != rb) boundary.push_back({std::min(ra, rb), std::max(ra, rb), e.idx()});
  }
  std::sort(boundary.begin(), boundary.end(), [](const BoundaryEdge& x, const BoundaryEdge& y) {
    return std::tie(x.a, x.b, x.edge) < std::tie(y.a, y.b, y.edge);
  });
  // Within one pair, edges sharing a vertex belong to one component (a segment by Lemma 1;
  // single-point contacts have no edge and never appear).
  std::vector<int> vertex_owner(mesh.n_vertices(), -1);  // edge slot last seen at the vertex
  std::vector<int> parent(boundary.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t begin = 0; begin < boundary.size();) {
    std::size_t end = begin;
    while (end < boundary.size() && boundary[end].a == boundary[begin].a &&
           boundary[end].b == boundary[begin].b)
      ++end;
    for (std::size_t i = begin; i < end; ++i) {
      const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(boundary[i].edge), 0);
      for (auto v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)}) {
        int& owner = vertex_owner[v.idx()];
        if (owner >= int(begin) && owner < int(end))
          parent[find_root(parent, int(i))] = find_root(parent, owner);
        owner = int(i);
      }
    }
    std::vector<std::pair<int, int>> roots;  // (root, slot)
    for (std::size_t i = begin; i < end; ++i) roots.emplace_back(find_root(parent, int(i)), int(i));
    std::sort(roots.begin(), roots.end());
    for (std::size_t i = 0; i < roots.size();) {
      BoundarySegment s;
      s.region_a = boundary[begin].a;
      s.region_b = boundary[begin].b;
      std::size_t j = i;
      for (; j < roots.size() && roots[j].first == roots[i].first; ++j)
        s.edges.push_back(boundary[roots[j].second].edge);
      std::sort(s.edges.begin(), s.edges.end());
      for (int e : s.edges) s.length += mesh.calc_edge_length(OpenMesh::EdgeHandle(e));
      result.segments.push_back(std::move(s));
      i = j;
    }
    begin = end;
  }
  // Segment order: by (region pair, lowest edge), so ids do not depend on the union-find.
  std::sort(result.segments.begin(), result.segments.end(),
            [](const BoundarySegment& x, const BoundarySegment& y) {
              return std::tie(x.region_a, x.region_b, x.edges[0]) <
                     std::tie(y.region_a, y.region_b, y.edges[0]);
            });

  // Weights (appendix B.2).
  if (options.weight == BoundaryWeight::length) {
    double longest = 0.0;
    for (auto& s : result.segments) longest = std::max(longest, s.length);
    for (auto& s : result.segments) s.weight = longest - s.length;
  } else {
    const std::vector<double> sharp = vertex_sharpness(mesh);
    std::vector<int> seen(mesh.n_vertices(), -1);
    for (std::size_t i = 0; i < result.segments.size(); ++i) {
      auto& s = result.segments[i];
      for (int e : s.edges) {
        const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
        for (auto v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)})
          if (seen[v.idx()] != int(i)) {
            seen[v.idx()] = int(i);
            s.weight += sharp[v.idx()];  // eq. (7)
          }
      }
    }
  }

  // Line 11: minimum spanning tree (a forest over several components) with Kruskal. Weights are
  // (w, segment id) pairs so that ties break by id on every platform.
  using Weight = std::pair<double, int>;
  using Graph = boost::adjacency_list<
      boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
      boost::property<boost::edge_weight_t, Weight, boost::property<boost::edge_index_t, int>>>;
  Graph g(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < result.segments.size(); ++i) {
    const auto& s = result.segments[i];
    boost::add_edge(std::size_t(s.region_a), std::size_t(s.region_b),
                    Graph::edge_property_type(Weight(s.weight, int(i)),
                                              boost::property<boost::edge_index_t, int>(int(i))),
                    g);
  }
  std::vector<Graph::edge_descriptor> tree;
  boost::kruskal_minimum_spanning_tree(g, std::back_inserter(tree));
  const auto index = boost::get(boost::edge_index, g);
  for (const auto& e : tree) result.segments[std::size_t(index[e])].in_tree = true;

  // Lines 12-16: the cut is the union of the segments outside the tree.
  std::vector<char> cut(mesh.n_edges(), 0);
  for (auto& s : result.segments) {
    if (s.in_tree) {
      ++result.tree_segments;
      continue;
    }
    ++result.cut_segments;
    for (int e : s.edges) cut[e] = 1;
  }
  if (options.prune) {
    ComponentTopology computed;
    if (!components) computed = component_topology(mesh);
    const ComponentTopology& ct = components ? *components : computed;
    std::vector<std::size_t> component_cut(ct.components.size(), 0);
    std::vector<char> closed(ct.components.size(), 0), prunable(ct.components.size(), 1);
    const std::vector<char> short_boundary = short_boundary_components(
        mesh, ct.face_component, ct.components.size(), options.min_roundness);
    for (std::size_t c = 0; c < ct.components.size(); ++c) {
      closed[c] = ct.components[c].boundary_edges == 0;
      // A closed genus-0 component is opened by a tree-shaped cut, which pruning would shrink
      // to a two-edge slit: a disk whose tiny boundary makes any Tutte or harmonic map squeeze
      // almost every triangle to nothing. Its cut stays as the spanning tree leaves it; so does
      // that of a component with a short boundary.
      prunable[c] = !(closed[c] && ct.genus(c) == 0) && !short_boundary[c];
    }
    for (auto e : mesh.edges())
      if (cut[e.idx()])
        ++component_cut[ct.face_component[mesh.face_handle(mesh.halfedge_handle(e, 0)).idx()]];
    result.pruned_edges = prune_cut(mesh, cut, ct.face_component, component_cut, closed, prunable);
  }
  for (auto e : mesh.edges())
    if (cut[e.idx()]) {
      result.cut_edges.push_back(e.idx());
      result.cut_length += mesh.calc_edge_length(e);
    }
  return result;
}

}  // namespace diskify
